"""Design files as an adversary writes them: alias bombs, duplicate keys, BOMs, odd colours, huge files,
ids that YAML or LDraw would change; save -> load keeps everything; random mutations end in DesignError."""

import json
import os
import random
import tracemalloc
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings, strategies as st
from text_fuzz import mutate

from brickcraft.bricks import Brick, DesignError, Structure, build_structure
from brickcraft.bricks.colors import COLORS
from brickcraft.bricks.io import MAX_BRICKS, load_design, parse_design_text, save_design

ROOT = Path(__file__).resolve().parents[2]
DATA = ROOT / "tests" / "reasoning" / "data"
BRICK = "{id: b1, type: duplo_2x2, pos: [0, 0, 0]}"


def _laughs_design() -> str:
    names = "abcdefghi"
    lines = ["name: bomb", "meta:", '  a: &a ["lol","lol","lol","lol","lol","lol","lol","lol","lol"]']
    for p, c in zip(names, names[1:]):
        lines.append(f"  {c}: &{c} [" + ",".join([f"*{p}"] * 9) + "]")
    lines += ["bricks:", "  - {id: b1, type: duplo_2x2, pos: *i}"]
    return "\n".join(lines) + "\n"


# ------------------------------------------------------------------------------------------------- hostile input
def test_billion_laughs_refused_in_bounded_memory(tmp_path):
    p = tmp_path / "bomb.yaml"
    p.write_text(_laughs_design())
    assert p.stat().st_size < 700
    tracemalloc.start()
    try:
        with pytest.raises(DesignError, match=r"bomb.yaml: line 3: YAML anchor &a is not allowed"):
            load_design(p)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert peak < 20_000_000


@pytest.mark.parametrize("text,needle", [
    (f"name: d\nbricks:\n  - {BRICK}\nbricks:\n  - {{id: c, type: duplo_2x2, pos: [4, 0, 0]}}\n",
     "d.yaml: line 4: duplicate key 'bricks' (first at line 2)"),
    ("name: d\nbricks:\n  - id: a\n    type: duplo_2x2\n    pos: [0, 0, 0]\n    pos: [0, 0, 1]\n",
     "d.yaml: line 6: duplicate key 'pos' (first at line 5)"),
])
def test_duplicate_yaml_keys_are_errors(tmp_path, text, needle):
    (tmp_path / "d.yaml").write_text(text)
    with pytest.raises(DesignError) as ei:
        load_design(tmp_path / "d.yaml")
    assert str(ei.value).endswith(needle)


def test_duplicate_stablelego_key_is_an_error(tmp_path):
    rec = '{"x": %d, "y": 0, "z": 0, "brick_id": 2, "ori": 0}'
    (tmp_path / "d.json").write_text("{" + ",\n".join(f'"{k}": {rec % x}' for k, x in
                                                      [("1", 0), ("2", 4), ("1", 8)]) + "}\n")
    with pytest.raises(DesignError, match=r"d.json: line 3: duplicate key '1' \(first at line 1\)"):
        load_design(tmp_path / "d.json")


@pytest.mark.parametrize("ext,text,n", [
    (".ldr", "1 4 40 -48 40 1 0 0 0 1 0 0 0 1 3437.dat\n1 14 120 -48 40 1 0 0 0 1 0 0 0 1 3437.dat\n", 2),
    (".yaml", f"name: t\nbricks:\n  - {BRICK}\n", 1),
    (".json", '{"1": {"x": 0, "y": 0, "z": 0, "brick_id": 2, "ori": 0}}', 1),
    (".txt", "2x2 (0,0,0)\n2x2 (2,0,0)\n", 2),
])
def test_utf8_bom_loads_every_brick(tmp_path, ext, text, n):
    p = tmp_path / f"bom{ext}"
    p.write_bytes(b"\xef\xbb\xbf" + text.encode())
    assert len(load_design(p)) == n
    assert len(parse_design_text("\ufeff" + text, ext)) == n


def test_ldraw_colour_codes_map_or_fail_naming_line_and_colour():
    line = "1 {} {} -48 40 1 0 0 0 1 0 0 0 1 3437.dat\n"
    s = parse_design_text(line.format(4, 40) + line.format(70, 120) + line.format("0x2FF8000", 200)
                          + line.format(16, 280), ".ldr")
    # table colours by name, other codes as ldraw_<code>, direct colours in decimal, 16 = the type's colour
    assert [b.color for b in s] == ["red", "ldraw_70", f"ldraw_{0x2FF8000}", "yellow"]
    for code in ("4.5", "-7", "0x4000000", "red"):
        with pytest.raises(DesignError, match=rf"line 2: colour '{code}' is not an LDraw colour code"):
            parse_design_text(line.format(4, 40) + line.format(code, 120), ".ldr", source="c.ldr")


def test_direct_colour_written_back_as_hex(tmp_path):
    s = Structure((Brick.make("a", "duplo_2x2", (0, 0, 0), 0, f"ldraw_{0x2FF8000}"),), (24, 24), "c")
    p = save_design(s, tmp_path / "c.ldr")
    assert " 0x2FF8000 " in p.read_text() and load_design(p) == s


@pytest.mark.parametrize("color,needle", [
    ("chartreuse", "brick a: unknown colour 'chartreuse'"),
    ("gren", "did you mean green"),
    ("ldraw_4", "colour 'ldraw_4' is LDraw code 4: write 'red'"),
    ("ldraw_16", "is not a brick colour code"),
    ("ldraw_007", "write ldraw_<code> with a decimal LDraw code"),
])
def test_yaml_colour_outside_the_vocabulary_is_an_error(color, needle):
    with pytest.raises(DesignError, match=needle):
        parse_design_text(f"bricks:\n  - {{id: a, type: duplo_2x2, pos: [0, 0, 0], color: {color}}}\n", ".yaml")


def _stablelego(n: int) -> str:
    # 2x4 system bricks, 512 to a layer of the 64x64 plate, layers stacked straight up
    doc = {str(i + 1): {"x": 4 * (i % 512 % 16), "y": 2 * (i % 512 // 16), "z": i // 512, "brick_id": 2, "ori": 1}
           for i in range(n)}
    return json.dumps(doc, indent=4)


def test_brick_limit_refused_early_in_every_format():
    with pytest.raises(DesignError, match=f"{MAX_BRICKS + 1} bricks: a design holds at most {MAX_BRICKS}"):
        parse_design_text(_stablelego(MAX_BRICKS + 1), ".json")
    n = MAX_BRICKS + 1
    cases = {
        ".yaml": "bricks:\n" + "".join(f"  - {{id: b{i}, type: duplo_2x2, pos: [{2 * (i % 400)}, "
                                       f"{2 * (i // 400)}, 0]}}\n" for i in range(2 * n)),
        ".ldr": "1 4 40 -48 40 1 0 0 0 1 0 0 0 1 3437.dat\n" * n,
        ".txt": "2x2 (0,0,0)\n" * n,
    }
    for ext, text in cases.items():
        with pytest.raises(DesignError, match=f"at most {MAX_BRICKS}|more than {MAX_BRICKS} bricks"):
            parse_design_text(text, ext)
    with pytest.raises(DesignError, match=f"at most {MAX_BRICKS}"):
        build_structure([{"id": "a", "type": "duplo_2x2", "pos": [0, 0, 0]}] * n)


def test_large_design_under_the_limit_loads_in_linear_time(monkeypatch):
    # the baseplate connectivity check compared each brick with its whole neighbouring layer (quadratic: 9 s here);
    # counted, not timed: brick-to-brick comparisons of the check stay within two per occupied cell
    from brickcraft.bricks import geometry

    calls = [0]
    real = geometry.same_family

    def counted(a, b):
        calls[0] += 1
        return real(a, b)

    monkeypatch.setattr(geometry, "same_family", counted)
    s = parse_design_text(_stablelego(MAX_BRICKS), ".json")
    cells = sum(len(b.cells) for b in s)
    assert len(s) == MAX_BRICKS and 0 < calls[0] <= 2 * cells


def test_ldraw_submodels_that_multiply_without_bricks_are_bounded():
    # each sub-model calls the next one ten times: 10^8 references and not one brick
    files = [f"0 FILE m{k}.ldr\n" + f"1 16 0 0 0 1 0 0 0 1 0 0 0 1 m{k + 1}.ldr\n" * 10 for k in range(8)]
    text = "".join(files) + "0 FILE m8.ldr\n0 empty\n"
    # the refusal names the expansion bound: the reader stopped at its line budget instead of walking 10^8 lines
    with pytest.raises(DesignError, match="sub-models expand to more than"):
        parse_design_text(text, ".mpd")


def test_ldraw_name_cannot_inject_lines(tmp_path):
    s = Structure((Brick.make("a", "duplo_2x2", (0, 0, 0)),), (24, 24), "x\n1 4 200 -48 40 1 0 0 0 1 0 0 0 1 3437.dat")
    back = load_design(save_design(s, tmp_path / "n.ldr"))
    assert back == s and len(back) == 1


# ------------------------------------------------------------------------------------------------- round trip
ODD_IDS = ["castle: v2", "0012", "yes", "no", "brick 1", "null", "~", "1e3", "0x1F", ".inf", "true", "-", "- a",
           "#x", "&a", "*a", "!tag", "%x", "@x", "`x", "'q'", '"q"', "a,b", "[x]", "{x}", "x: y", "żółw", "城堡",
           "🧱", " pad ", "a\nb", "tab\there", "a\u2028b", "x\x85y", "back\\slash", "\ufeffbom", "0 !BRICKCRAFT id x"]


@pytest.mark.parametrize("ext", [".yaml", ".ldr", ".json"])
def test_odd_ids_survive_save_and_load(tmp_path, ext):
    if ext == ".json":  # StableLego: system bricks on its fixed 64x64 plate; the name is the file's
        bricks = tuple(Brick.make(bid, "system_2x4", (8 * (i % 8), 4 * (i // 8), 0), 1) for i, bid in
                       enumerate(ODD_IDS))
        s = Structure(bricks, (64, 64), "odd")
    else:
        bricks = tuple(Brick.make(bid, "duplo_2x2", (8 * i, 0, 0), 0, "blue") for i, bid in enumerate(ODD_IDS))
        s = Structure(bricks, (320, 64), "castle: v2")
    assert load_design(save_design(s, tmp_path / f"odd{ext}")) == s


def test_hand_written_yaml_ids_are_taken_as_written():
    s = parse_design_text("name: 0012\nbricks:\n  - {id: 0012, type: duplo_2x2, pos: [0, 0, 0]}\n"
                          "  - {id: yes, type: duplo_2x2, pos: [2, 0, 0]}\n"
                          "  - {id: null, type: duplo_2x2, pos: [4, 0, 0]}\n", ".yaml")
    assert s.name == "0012" and s.ids == ("0012", "yes", "null")


def test_weight_brick_keeps_its_type_in_ldraw(tmp_path):
    s = Structure((Brick.make("w", "system_2x2_weight", (0, 0, 0)),), (24, 24), "w")
    assert load_design(save_design(s, tmp_path / "w.ldr")) == s


def test_save_refuses_what_would_not_load_back_and_writes_nothing(tmp_path):
    # an id that is only whitespace cannot be loaded; BrickGPT text has no ids or colours
    s = Structure((Brick.make("  ", "duplo_2x2", (0, 0, 0)),), (24, 24), "w")
    with pytest.raises(DesignError, match="would not load back: brick #1: id must be a non-empty string"):
        save_design(s, tmp_path / "w.yaml")
    s = Structure((Brick.make("base", "duplo_2x2", (0, 0, 0), 0, "blue"),), (20, 20), "w")
    with pytest.raises(DesignError) as ei:
        save_design(s, tmp_path / "w.txt")
    assert "brick 'base': id 'base' would load back from .txt as 'b1'" in str(ei.value)
    assert "color 'blue' would load back from .txt as 'yellow'" in str(ei.value)
    assert list(tmp_path.iterdir()) == []
    assert [b.pos for b in load_design(save_design(s, tmp_path / "w.txt", lossy=True))] == [(0, 0, 0)]
    with pytest.raises(DesignError, match="has no StableLego brick_id"):
        save_design(s, tmp_path / "w.json")


def test_saved_files_get_the_usual_permissions(tmp_path):
    umask = os.umask(0)
    os.umask(umask)
    s = load_design(ROOT / "designs" / "castle.yaml")
    for ext in (".yaml", ".ldr"):
        p = save_design(s, tmp_path / f"c{ext}")
        assert p.stat().st_mode & 0o777 == 0o666 & ~umask
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".")]


_ID = st.one_of(st.sampled_from(ODD_IDS), st.text(min_size=1, max_size=10)).filter(lambda t: t.strip() != "")
_COLOR = st.one_of(st.sampled_from(sorted(COLORS)), st.sampled_from(["ldraw_70", "ldraw_511", f"ldraw_{0x2123456}"]))
_FAMILY_TYPES = {"duplo": ["duplo_2x2", "duplo_2x4"],
                 "system": ["system_1x1", "system_1x2", "system_2x2", "system_2x4", "system_1x8", "system_2x6",
                            "system_2x2_weight"]}


@st.composite
def structures(draw) -> Structure:
    """Columns 10 studs apart (nothing touches across columns), each a stack of one family with every brick on
    the same min corner, so that each brick holds the one below whatever the types and turns."""
    ids = draw(st.lists(_ID, min_size=1, max_size=8, unique=True))
    bricks: list[Brick] = []
    col = layer = y0 = 0
    family = "duplo"
    for bid in ids:
        if not bricks or draw(st.booleans()):
            col, layer = col + (1 if bricks else 0), 0
            family, y0 = draw(st.sampled_from(sorted(_FAMILY_TYPES))), draw(st.integers(0, 2))
        bricks.append(Brick.make(bid, draw(st.sampled_from(_FAMILY_TYPES[family])), (10 * col, y0, layer),
                                 draw(st.integers(0, 3)), draw(_COLOR)))
        layer += 1
    return Structure(tuple(bricks), (10 * (col + 1), draw(st.integers(12, 40))), draw(_ID))


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
@given(structures(), st.sampled_from([".yaml", ".ldr"]))
def test_save_load_round_trip_property(tmp_path_factory, s, ext):
    p = save_design(s, tmp_path_factory.mktemp("rt") / f"d{ext}")
    assert load_design(p) == s


_STABLELEGO = ["system_2x4", "system_2x6", "system_1x8", "system_1x4", "system_1x6", "system_1x2", "system_1x1",
               "system_2x2", "system_2x2_weight"]


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
@given(st.lists(st.tuples(_ID, st.sampled_from(_STABLELEGO), st.integers(0, 1)), min_size=1,
                max_size=8, unique_by=lambda r: r[0]))
def test_stablelego_round_trip_keeps_ids_property(tmp_path_factory, rows):
    # StableLego holds ids, types, positions and quarter turns 0 / 1 (0 for square bricks), no colours
    bricks = []
    for i, (bid, tname, rot) in enumerate(rows):
        b = Brick.make(bid, tname, (8 * (i % 8), 8 * (i // 8), 0), rot)
        bricks.append(b.moved(rot=0) if b.type.length == b.type.width else b)
    s = Structure(tuple(bricks), (64, 64), "d")
    assert load_design(save_design(s, tmp_path_factory.mktemp("rt") / "d.json")) == s


# ------------------------------------------------------------------------------------------------- fuzz
_SNIPPETS = ["&a ", "*a", "<<: ", "!!python/object/apply:os.system [ls]", "\ufeff", "\x00", "\u2028", "1e999",
             "9" * 30, "-1", "0x2FF0000", "{", "}", "[", "]", '"', ":", "- ", "\n", "\t", "bricks:", "pos:",
             "0 FILE a.ldr\n", "1 16 0 0 0 1 0 0 0 1 0 0 0 1 a.ldr\n", "0 !BRICKCRAFT id \"", "NaN", "é"]


def test_fuzzed_design_files_load_or_raise_design_error(tmp_path):
    castle = load_design(ROOT / "designs" / "castle.yaml")
    seeds = {".yaml": (ROOT / "designs" / "castle.yaml").read_text(),
             ".ldr": save_design(castle, tmp_path / "c.ldr").read_text(),
             ".txt": "# family: duplo\n" + "".join(f"2x2 ({b.pos[0]},{b.pos[1]},{b.pos[2]})\n" for b in castle),
             ".json": (DATA / "stair_20.json").read_text()}
    rng = random.Random(13)
    loaded = 0
    for k in range(300):
        ext = list(seeds)[k % 4]
        text = mutate(rng, seeds[ext], _SNIPPETS)
        try:
            s = parse_design_text(text, ext, source=f"fuzz{ext}")
        except DesignError:
            continue
        assert isinstance(s, Structure) and len(s) > 0
        loaded += 1
    assert 0 < loaded < 300


def test_bad_design_inside_a_run_exits_2(tmp_path):
    """A design error raised by a stage during ``brickcraft run`` is bad input (exit 2), not a crash (exit 1)."""
    import subprocess
    import sys

    bad = tmp_path / "dup.yaml"
    bad.write_text("name: x\nbricks:\n  - {id: a, type: duplo_2x2, pos: [0, 0, 0], rot: 0, color: red}\n"
                   "bricks:\n  - {id: b, type: duplo_2x2, pos: [2, 0, 0], rot: 0, color: red}\n")
    repo = Path(__file__).resolve().parents[2]
    r = subprocess.run([sys.executable, "-m", "brickcraft.cli", "run", "recipes/plan.yaml", f"design={bad}",
                        f"hydra.run.dir={tmp_path / 'run'}", "cache=false"], cwd=repo, capture_output=True,
                       text=True, timeout=120)
    assert r.returncode == 2, r.stderr
    assert "duplicate key 'bricks'" in r.stderr
