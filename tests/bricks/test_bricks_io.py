"""Design files: YAML / LDraw / BrickGPT / StableLego loading, validation errors, export round trips."""

from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings, strategies as st

from brickcraft.bricks import Brick, DesignError, Structure
from brickcraft.bricks.io import export_ldraw, load_design, parse_design_text, save_design

ROOT = Path(__file__).resolve().parents[2]
DATA = ROOT / "tests" / "reasoning" / "data"


@pytest.mark.parametrize("name,n", [("pyramid", 6), ("stairs", 10), ("house", 10), ("castle", 11)])
def test_paper_designs_load(name, n):
    s = load_design(ROOT / "designs" / f"{name}.yaml")
    assert s.name == name and len(s) == n
    assert s.ids == tuple(f"b{i}" for i in range(1, n + 1))
    assert all(b.type.name == "duplo_2x2" and b.pos[1] == 0 for b in s)


def _yaml(bricks: str, baseplate: str = "[24, 24]") -> str:
    return f"name: t\nbaseplate: {baseplate}\nbricks:\n{bricks}"


@pytest.mark.parametrize("bricks,needles", [
    ("  - {id: a, type: duplo_2x2, pos: [0, 0, 0]}\n  - {id: b, type: duplo_2x2, pos: [1, 0, 0]}\n",
     ["a and b overlap"]),
    ("  - {id: a, type: duplo_2x2, pos: [23, 0, 0]}\n", ["brick a", "off the 24x24 baseplate"]),
    ("  - {id: a, type: duplo_3x3, pos: [0, 0, 0]}\n", ["brick a", "unknown brick type 'duplo_3x3'"]),
    ("  - {id: a, type: duplo_2x2, pos: [0.5, 0, 0]}\n", ["brick a", "pos must be three integers"]),
    ("  - {id: a, type: duplo_2x2, pos: [0, 0, 0], rot: 7}\n", ["brick a", "rot must be an integer 0..3"]),
    ("  - {id: a, type: duplo_2x2, pos: [0, 0, 0]}\n  - {id: f, type: duplo_2x2, pos: [6, 0, 1]}\n",
     ["floating", "f"]),
    ("  - {id: a, type: duplo_2x2, pos: [0, 0, 0]}\n  - {id: a, type: duplo_2x2, pos: [4, 0, 0]}\n",
     ["duplicate id 'a'"]),
])
def test_validation_errors_name_bricks(bricks, needles):
    with pytest.raises(DesignError) as ei:
        parse_design_text(_yaml(bricks), ".yaml", source="t.yaml")
    msg = str(ei.value)
    assert msg.startswith("t.yaml: ")
    for n in needles:
        assert n in msg


def test_all_problems_reported_at_once():
    bricks = ("  - {id: a, type: nope, pos: [0, 0, 0]}\n  - {id: b, type: duplo_2x2, pos: [30, 0, 0]}\n"
              "  - {id: c, type: duplo_2x2, pos: [0, 0, -1]}\n")
    with pytest.raises(DesignError) as ei:
        parse_design_text(_yaml(bricks), ".yaml")
    assert len(ei.value.problems) == 3


def _mixed() -> Structure:
    return Structure((
        Brick.make("b1", "duplo_2x4", (2, 3, 0), 1, "red"),
        Brick.make("b2", "duplo_2x2", (2, 4, 1), 0, "blue"),
        Brick.make("b3", "duplo_2x4", (3, 5, 2), 2, "azure"),
        Brick.make("b4", "duplo_2x2", (4, 3, 0), 3, "ldraw_70"),
    ), (16, 12), "mixed")


def test_ldraw_round_trip(tmp_path):
    s = _mixed()
    p = export_ldraw(s, tmp_path / "m.ldr")
    back = load_design(p)
    assert back == s


def test_ldraw_plain_file_and_mpd_submodel(tmp_path):
    # a plain file without brickcraft comments: ids b1.., colours by code; a sub-model shifted by 2 studs
    text = ("0 FILE main.ldr\n1 4 40 -48 40 1 0 0 0 1 0 0 0 1 3437.dat\n"
            "1 16 80 0 0 1 0 0 0 1 0 0 0 1 sub.ldr\n0 FILE sub.ldr\n"
            "1 14 40 -48 40 1 0 0 0 1 0 0 0 1 3437.dat\n")
    s = parse_design_text(text, ".mpd")
    assert [(b.id, b.pos, b.color) for b in s] == [("b1", (0, 0, 0), "red"), ("b2", (2, 0, 0), "yellow")]
    with pytest.raises(DesignError, match="off the 40-LDU stud grid"):
        parse_design_text("1 4 50 -48 40 1 0 0 0 1 0 0 0 1 3437.dat\n", ".ldr")
    with pytest.raises(DesignError, match="unknown part"):
        parse_design_text("1 4 40 -48 40 1 0 0 0 1 0 0 0 1 9999.dat\n", ".ldr")


def test_brickgpt_and_stablelego_formats(tmp_path):
    s = parse_design_text("# family: duplo\n4x2 (0,0,0)\n2x2 (1,0,1)\n2x4 (4,0,0)\n", ".txt")
    assert [(b.type.name, b.rot, b.footprint) for b in s] == [
        ("duplo_2x4", 0, (4, 2)), ("duplo_2x2", 0, (2, 2)), ("duplo_2x4", 1, (2, 4))]
    save_design(s, tmp_path / "s.txt")
    assert [(b.type, b.pos, b.footprint) for b in load_design(tmp_path / "s.txt")] == \
        [(b.type, b.pos, b.footprint) for b in s]
    st20 = load_design(DATA / "stair_20.json")
    assert len(st20) == 20 and st20["1"].type.name == "system_2x4" and st20["1"].footprint == (4, 2)
    assert st20["20"].pos == (38, 21, 19)
    save_design(st20, tmp_path / "st.json")
    assert [(b.pos, b.footprint) for b in load_design(tmp_path / "st.json")] == [(b.pos, b.footprint) for b in st20]


def test_yaml_save_round_trip(tmp_path):
    s = _mixed()
    assert load_design(save_design(s, tmp_path / "m.yaml")) == s


def test_unknown_extension_and_missing_file(tmp_path):
    with pytest.raises(DesignError, match="unknown design extension"):
        parse_design_text("", ".obj")
    with pytest.raises(DesignError, match="cannot read"):
        load_design(tmp_path / "missing.yaml")


@settings(max_examples=120, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.sampled_from([".yaml", ".ldr", ".mpd", ".txt", ".json"]),
       st.one_of(st.text(max_size=300),
                 st.lists(st.sampled_from(["1 ", "4 ", "-48 ", "40 ", "0 ", "1.5 ", "3437.dat", "\n", "0 FILE a\n",
                                           "{", "}", "[", "]", '"x": ', "bricks:", "- {id: a", "type: duplo_2x2",
                                           "pos: [0, 0, 0]", ",", "2x2 (", "0,0,0)", "nan ", "1e308 ", ": "]),
                          max_size=60).map("".join)))
def test_parsers_never_crash_on_junk(ext, text):
    try:
        s = parse_design_text(text, ext)
    except DesignError:
        return
    assert isinstance(s, Structure) and len(s) > 0
