"""WorkBenchMark task files: the example loads through load_design, formats are told apart by content, and
every bad block is a DesignError naming the block."""

from pathlib import Path

import pytest

from brickcraft.bricks import DesignError, Structure
from brickcraft.bricks.io import load_design, parse_design_text
from brickcraft.bricks.workbench import (
    WB_LAYER_M,
    WorkbenchTask,
    is_workbench_doc,
    load_workbench_task,
    parse_workbench,
    parse_workbench_text,
)

ROOT = Path(__file__).resolve().parents[2]
EXAMPLE = ROOT / "designs" / "workbench" / "example_task.yaml"
P = 0.016  # stud pitch (m)
H = WB_LAYER_M


def _block(name="a", type="brick_2x2", color="red", pos=(0.016, 0.016, H / 2), rotation=(0, 0, 0)) -> str:
    """One block in YAML flow style; a field left None is left out, a list is written element by element."""
    fields = {"name": name, "type": type, "color": color, "pos": pos, "rotation": rotation}
    shown = {k: "[" + ", ".join(map(str, v)) + "]" if isinstance(v, (list, tuple)) else v for k, v in fields.items()}
    return "{" + ", ".join(f"{k}: {v}" for k, v in shown.items() if v is not None) + "}"


def _task(*blocks: str, initial: tuple[str, ...] = ()) -> str:
    text = "blocks:\n" + "".join(f"  - {b}\n" for b in blocks)
    if initial:
        text += "initial_blocks:\n" + "".join(f"  - {b}\n" for b in initial)
    return text


# --------------------------------------------------------------------------------------------------- the example
def test_example_loads_via_load_design():
    s = load_design(EXAMPLE)
    assert isinstance(s, Structure) and s.name == "workbench_example" and s.baseplate == (24, 24)
    got = [(b.id, b.type.name, b.pos, b.rot, b.color) for b in s]
    assert got == [
        ("base", "duplo_2x4", (0, 1, 0), 0, "red"),
        ("left", "duplo_2x2", (0, 1, 1), 0, "blue"),
        ("right", "duplo_2x2", (2, 1, 1), 0, "green"),
        ("bridge", "duplo_2x4", (1, 0, 2), 1, "yellow"),
        ("top", "duplo_2x2", (1, 1, 3), 0, "red"),
    ]
    # starts at stud (0, 0), layer 0, like our designs
    assert min(b.pos[0] for b in s) == 0 and min(b.pos[1] for b in s) == 0 and min(b.pos[2] for b in s) == 0


def test_example_initial_blocks_are_returned():
    task = load_workbench_task(EXAMPLE)
    assert isinstance(task, WorkbenchTask)
    assert task.structure == load_design(EXAMPLE)
    assert task.initial_blocks is not None and len(task.initial_blocks) == 5
    assert task.initial_blocks[0] == {"type": "duplo_2x4", "color": "red", "x_m": 0.35, "y_m": -0.30,
                                      "yaw_deg": 0.0}
    assert [(d["type"], d["color"], d["yaw_deg"]) for d in task.initial_blocks[1:]] == [
        ("duplo_2x2", "blue", 30.0), ("duplo_2x2", "green", 0.0), ("duplo_2x4", "yellow", 90.0),
        ("duplo_2x2", "red", 45.0)]
    for d in task.initial_blocks:
        assert set(d) == {"type", "color", "x_m", "y_m", "yaw_deg"}


def test_no_initial_blocks_gives_none():
    task = parse_workbench_text(_task(_block()))
    assert task.initial_blocks is None and len(task.structure) == 1


# --------------------------------------------------------------------------------------------------- mapping
def test_centre_to_min_corner_shift_and_rotation():
    # a 2x4 at yaw 90 (footprint 2 along x, 4 along y) centred at (12, -6) studs: cells x 11..12, y -8..-5,
    # layer 5; a 2x2 on it (yaw 270: the same cells as 0) at x 11..12, y -8..-7, layer 6; a 2x4 at yaw 180
    # (as at 0: 4 along x) beside the first, x 13..16, y -8..-7, layer 5; small noise within the tolerances.
    # Shifted by (-11, 8, -5).
    blocks = (_block("long", "brick_4x2", "green", (12 * P, -6 * P, 5.5 * H + 0.002), (0.3, -0.4, 90.4)),
              _block("sq", "brick_2x2", "yellow", (12 * P + 0.0015, -7 * P, 6.5 * H - 0.0025), (0, 360, 270)),
              _block("flat", "brick_4x2", "blue", (15 * P, -7 * P, 5.5 * H), (0, 0, 180)))
    s = parse_workbench_text(_task(*blocks)).structure
    got = {b.id: (b.type.name, b.pos, b.rot) for b in s}
    assert got == {"long": ("duplo_2x4", (0, 0, 0), 1), "sq": ("duplo_2x2", (0, 0, 1), 0),
                   "flat": ("duplo_2x4", (2, 0, 0), 0)}


def test_yaw_270_is_rot_1_and_2x2_yaw_90_is_rot_0():
    s = parse_workbench_text(_task(_block("l", "brick_4x2", pos=(0.016, 0.032, H / 2), rotation=(0, 0, 270)),
                                   _block("q", "brick_2x2", pos=(3 * P, P, H / 2), rotation=(0, 0, -90)))).structure
    assert [(b.id, b.pos, b.rot, b.footprint) for b in s] == [("l", (0, 0, 0), 1, (2, 4)),
                                                               ("q", (2, 0, 0), 0, (2, 2))]


def test_layers_map_by_index_not_by_height():
    # ten layers of 19.1 mm: 10 * 0.1 mm short of our 19.2 mm layers, still layer 10
    blocks = [_block(f"b{k}", pos=(0.016, 0.016, (k + 0.5) * H)) for k in range(11)]
    s = parse_workbench_text(_task(*blocks)).structure
    assert [b.pos[2] for b in s] == list(range(11))


def test_large_design_gets_a_larger_baseplate():
    blocks = [_block(f"b{i}", "brick_4x2", pos=(0.032 + 4 * P * i, 0.016, H / 2)) for i in range(8)]
    s = parse_workbench_text(_task(*blocks)).structure
    assert s.baseplate == (32, 24)


# --------------------------------------------------------------------------------------------------- detection
def test_detected_by_content_under_a_yml_name(tmp_path):
    p = tmp_path / "task.yml"
    p.write_text(EXAMPLE.read_text())
    assert load_design(p) == load_design(EXAMPLE)
    assert parse_design_text(EXAMPLE.read_text(), ".yml") == load_design(EXAMPLE)


def test_our_bricks_format_is_still_ours(tmp_path):
    p = tmp_path / "ours.yaml"
    p.write_text("name: ours\nbricks:\n  - {id: b1, type: duplo_2x2, pos: [0, 0, 0]}\n")
    s = load_design(p)
    assert s.name == "ours" and [(b.id, b.pos) for b in s] == [("b1", (0, 0, 0))]
    # both keys: our format, which does not know `blocks`
    p.write_text("bricks:\n  - {id: b1, type: duplo_2x2, pos: [0, 0, 0]}\nblocks: []\n")
    with pytest.raises(DesignError, match="unknown top-level keys \\['blocks'\\]"):
        load_design(p)
    # the other formats are untouched: `blocks` in a .txt file is still BrickGPT text (and junk)
    with pytest.raises(DesignError, match="expected 'HxW"):
        parse_design_text(_task(_block()), ".txt")


def test_is_workbench_doc():
    assert is_workbench_doc({"blocks": []})
    assert not is_workbench_doc({"bricks": [], "blocks": []})
    assert not is_workbench_doc({"bricks": []})
    assert not is_workbench_doc([{"blocks": []}])


def test_task_name_defaults_to_the_file_stem(tmp_path):
    p = tmp_path / "my_task.yaml"
    p.write_text(_task(_block()))
    assert load_design(p).name == "my_task"


# --------------------------------------------------------------------------------------------------- refusals
@pytest.mark.parametrize("block,needles", [
    (_block("offx", pos=(0.016 + 0.005, 0.016, H / 2)), ["pos x = 0.021 m", "off the 16 mm stud lattice"]),
    (_block("offy", pos=(0.016, 0.016 - 0.0025, H / 2)), ["pos y = 0.0135 m", "stud lattice"]),
    (_block("offz", pos=(0.016, 0.016, H / 2 + 0.004)), ["pos z = 0.01355 m", "layers"]),
    (_block("half", "brick_4x2", pos=(0.024, 0.016, H / 2)), ["pos x = 0.024 m", "8.00 mm from it"]),
    (_block("kind", "brick_3x3"), ["unknown type 'brick_3x3'"]),
    (_block("ours", "duplo_2x2"), ["unknown type 'duplo_2x2'"]),
    (_block("col", color="purple"), ["unknown color 'purple'"]),
    (_block("col2", color="[1, 0, 0]"), ["unknown color [1, 0, 0]"]),
    (_block("extra")[:-1] + ", mass: 0.01}", ["unknown keys ['mass']"]),
    (_block("nopos", pos=None), ["missing pos"]),
    (_block("norot", rotation=None), ["missing rotation"]),
    (_block("notype", type=None, color=None), ["missing type, color"]),
    (_block("strpos", pos=("a", 0, 0)), ["pos must be three numbers"]),
    (_block("boolpos", pos=(True, 0, 0)), ["pos must be three numbers"]),
    (_block("nanpos", pos=(".nan", 0, 0)), ["pos must be three numbers"]),
    (_block("twopos", pos=(0.016, 0.016)), ["pos must be three numbers"]),
    (_block("mappos", pos="{x: 0.016}"), ["pos must be three numbers"]),
    (_block("hugepos", pos=(1e300, 0, 0)), ["pos must be three numbers"]),
    (_block("strrot", rotation=(0, 0, "ninety")), ["rotation must be three numbers"]),
    (_block("roll", rotation=(1.0, 0, 0)), ["rotation roll = 1 deg", "upright"]),
    (_block("pitch", rotation=(0, 180, 0)), ["rotation pitch = 180 deg", "upright"]),
    (_block("yaw", rotation=(0, 0, 45)), ["rotation yaw = 45 deg", "not a multiple of 90"]),
    (_block("yaw2", rotation=(0, 0, 90.6)), ["rotation yaw = 90.6 deg"]),
])
def test_bad_block_is_refused_naming_it(block, needles):
    name = block.split("name: ", 1)[1].split(",", 1)[0]
    with pytest.raises(DesignError) as ei:
        parse_design_text(_task(block), ".yaml", source="t.yaml")
    msg = str(ei.value)
    assert msg.startswith("t.yaml: ") and f"block '{name}'" in msg
    for n in needles:
        assert n in msg, msg


def test_within_tolerance_is_accepted():
    b = _block("ok", pos=(0.016 + 0.0019, 0.016 - 0.0019, H / 2 + 0.0029), rotation=(0.49, -0.49, 89.51))
    s = parse_workbench_text(_task(b)).structure
    assert [(x.id, x.pos, x.rot) for x in s] == [("ok", (0, 0, 0), 0)]


def test_bad_name_is_refused():
    with pytest.raises(DesignError, match=r"block #1: name must be a non-empty string"):
        parse_design_text(_task(_block(name="[x]")), ".yaml")
    with pytest.raises(DesignError, match=r"block #1: missing name"):
        parse_design_text(_task(_block(name=None)), ".yaml")


def test_names_are_taken_as_written():
    s = parse_design_text(_task(_block(name="0012")), ".yaml")
    assert s.ids == ("0012",)


def test_bad_initial_block_is_refused_naming_it():
    with pytest.raises(DesignError, match=r"initial block 'p1': unknown color 'white'"):
        parse_design_text(_task(_block(), initial=(_block("p1", color="white"),)), ".yaml")
    with pytest.raises(DesignError, match=r"initial block 'p2': rotation roll = 90 deg"):
        parse_design_text(_task(_block(), initial=(_block("p2", rotation=(90, 0, 0)),)), ".yaml")
    # any yaw and off-lattice positions are fine in the pick area
    p3 = _block("p3", pos=(0.4011, -0.3, 0.01), rotation=(0, 0, 33))
    task = parse_workbench_text(_task(_block(), initial=(p3,)))
    assert task.initial_blocks == [{"type": "duplo_2x2", "color": "red", "x_m": 0.4011, "y_m": -0.3, "yaw_deg": 33}]


def test_usual_structure_checks_name_the_blocks():
    # overlap, duplicate name, floating block: build_structure's messages, with the names
    with pytest.raises(DesignError, match="bricks a and b overlap"):
        parse_design_text(_task(_block("a"), _block("b", pos=(0.032, 0.016, H / 2))), ".yaml")
    with pytest.raises(DesignError, match="duplicate id 'a'"):
        parse_design_text(_task(_block("a"), _block("a", pos=(0.08, 0.016, H / 2))), ".yaml")
    with pytest.raises(DesignError, match="floating bricks.*: f"):
        parse_design_text(_task(_block("a"), _block("f", pos=(10 * P, P, 1.5 * H))), ".yaml")


@pytest.mark.parametrize("text,needle", [
    ("blocks: []\n", "blocks is empty"),
    ("blocks: {a: 1}\n", "blocks must be a list"),
    ("blocks:\n  - 3\n", "block #1: expected a mapping"),
    (_task(_block()) + "goal: tower\n", "unknown top-level keys ['goal']"),
    ("name: [x]\n" + _task(_block()), "name must be a string"),
    (_task(_block()) + "initial_blocks: 7\n", "initial_blocks must be a list"),
    ("blocks: &a []\n", "anchor &a is not allowed"),
    ("blocks:\n  - !!python/object/apply:os.system [echo hi]\n", "not valid YAML"),
])
def test_bad_task_documents(text, needle):
    with pytest.raises(DesignError) as ei:
        parse_design_text(text, ".yaml", source="t.yaml")
    assert needle in str(ei.value)


def test_spread_beyond_the_largest_baseplate_is_refused():
    text = _task(_block("a"), _block("far", pos=(20.0, 0.016, H / 2)))
    with pytest.raises(DesignError, match="at most 1024 studs"):
        parse_design_text(text, ".yaml")


def test_parse_workbench_refuses_our_format():
    with pytest.raises(DesignError, match="WorkBenchMark task"):
        parse_workbench({"bricks": []}, "x.yaml")


def test_load_workbench_task_missing_file(tmp_path):
    with pytest.raises(DesignError, match="cannot read"):
        load_workbench_task(tmp_path / "nope.yaml")


def test_fuzzed_task_files_load_or_raise_design_error():
    import random

    from text_fuzz import mutate

    rng = random.Random(5)
    seed = EXAMPLE.read_text()
    snippets = ["&a ", "*a", "!!python/name:os.system", "\x00", "1e999", "9" * 40, "-", ".nan", "[", "]", "{",
                "}", ":", "\n", "bricks:", "blocks:", "rotation: [0, 0, 45]", "pos: [1, 2]", "type: brick_3x3"]
    loaded = 0
    for _ in range(300):
        text = mutate(rng, seed, snippets, max_edits=3)
        try:
            s = parse_design_text(text, ".yaml", source="fuzz.yaml")
        except DesignError:
            continue
        assert isinstance(s, Structure) and len(s) > 0
        loaded += 1
    assert 0 < loaded < 300
