"""The pick area of issue #16: seeded layouts, layout files (and their refusals), the live area in a world."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from brickcraft.sim.pick_area import (LayoutError, LayoutItem, PickAreaConfig, draw_layout, footprint_gap_m,
                                      graspable, read_layout, setup_pick_area, write_layout)

CASTLE = [("duplo_2x2", c) for c in ["dark_grey", "light_grey", "dark_grey", "blue", "blue", "blue", "red", "red",
                                     "red", "yellow"]]


def test_a_drawn_layout_is_seeded_spaced_inside_the_area_and_graspable():
    cfg = PickAreaConfig()
    a, b = draw_layout(CASTLE, 7, cfg), draw_layout(CASTLE, 7, cfg)
    assert a == b and a != draw_layout(CASTLE, 8, cfg)
    assert len(a) == len(CASTLE) + cfg.spares
    assert {(t, c) for t, c in CASTLE} <= {(i.type, i.color) for i in a}
    assert len({i.color for i in a}) >= 4
    x0, x1, y0, y1 = cfg.bounds_m()
    for k, it in enumerate(a):
        c = it.corners_m()
        assert c[:, 0].min() >= x0 and c[:, 0].max() <= x1 and c[:, 1].min() >= y0 and c[:, 1].max() <= y1
        others = [o for o in a if o is not it]
        assert min(footprint_gap_m(it, o) for o in others) >= cfg.min_gap_m - 1e-9
        assert graspable(it, others, cfg.grasp_clearance_m, cfg.grasp_grow_m)
    # some bricks lie close: nearer than the fingers need on that side
    assert min(footprint_gap_m(x, y) for i, x in enumerate(a) for y in a[i + 1:]) < 0.02


def test_spares_bring_a_one_colour_plan_to_four_colours():
    items = draw_layout([("duplo_2x2", "red")] * 4, 0, PickAreaConfig(spares=3))
    assert len({i.color for i in items}) == 4


def test_too_many_bricks_are_refused_naming_the_fix():
    with pytest.raises(LayoutError, match="do not fit"):
        draw_layout([("duplo_2x4", "red")] * 40, 0)


def test_graspable_sees_a_neighbour_blocking_the_only_closing_axis():
    brick = LayoutItem("duplo_2x4", "red", 0.45, -0.30, 0.0)  # closes along y (its width)
    beside_y = LayoutItem("duplo_2x4", "blue", 0.45, -0.30 + 0.016 + 0.016 + 0.009, 0.0)  # 9 mm gap along y
    beside_x = LayoutItem("duplo_2x2", "blue", 0.45 + 0.032 + 0.016 + 0.009, -0.30, 0.0)  # 9 mm gap along x
    assert not graspable(brick, [beside_y], 0.008, 0.003)
    assert graspable(brick, [beside_x], 0.008, 0.003)
    square = LayoutItem("duplo_2x2", "red", 0.45, -0.30, 0.0)  # a square brick turns the grasp instead
    assert graspable(square, [LayoutItem("duplo_2x2", "blue", 0.45, -0.30 + 0.041, 0.0)], 0.008, 0.003)


def test_a_layout_file_round_trips(tmp_path):
    items = draw_layout(CASTLE[:4], 3)
    write_layout(tmp_path / "l.json", items)
    back = read_layout(tmp_path / "l.json")
    assert [(i.type, i.color) for i in back] == [(i.type, i.color) for i in items]
    assert all(abs(a.x_m - b.x_m) < 1e-6 and abs(a.yaw_rad - b.yaw_rad) < 1e-6 for a, b in zip(items, back))
    (tmp_path / "l.yaml").write_text("bricks:\n  - {type: duplo_2x2, color: red, x_m: 0.40, y_m: -0.30, yaw_deg: 30}\n")
    (it,) = read_layout(tmp_path / "l.yaml")
    assert it.color == "red" and math.isclose(it.yaw_rad, math.radians(30))


@pytest.mark.parametrize("content, match", [
    ([{"type": "duplo_9x9", "color": "red", "x_m": 0.4, "y_m": -0.3}], "unknown or non-Duplo brick type"),
    ([{"type": "duplo_2x2", "color": "mauve", "x_m": 0.4, "y_m": -0.3}], "unknown colour"),
    ([{"type": "duplo_2x2", "color": "red", "x_m": 0.9, "y_m": -0.3}], "leaves the pick area"),
    ([{"type": "duplo_2x2", "color": "red", "x_m": 0.4, "y_m": -0.3},
      {"type": "duplo_2x2", "color": "red", "x_m": 0.41, "y_m": -0.3}], "overlap"),
    ([{"type": "duplo_2x2", "color": "red", "x_m": 0.4}], "missing y_m"),
    ([{"type": "duplo_2x2", "color": "red", "x_m": 0.4, "y_m": -0.3, "z_m": 0}], "unknown key"),
    ([{"type": "duplo_2x2", "color": "red", "x_m": "left", "y_m": -0.3}], "must be numbers"),
    ([], "non-empty list"),
])
def test_bad_layout_files_are_refused_naming_the_item(tmp_path, content, match):
    path = tmp_path / "bad.json"
    path.write_text(json.dumps(content))
    with pytest.raises(LayoutError, match=match):
        read_layout(path)


def test_unreadable_layout_files_are_refused(tmp_path):
    with pytest.raises(LayoutError, match="no such file"):
        read_layout(tmp_path / "none.json")
    (tmp_path / "l.txt").write_text("[]")
    with pytest.raises(LayoutError, match="unknown format"):
        read_layout(tmp_path / "l.txt")
    (tmp_path / "l.yaml").write_text("- !!python/object/apply:os.system ['echo hi']\n")
    with pytest.raises(LayoutError, match="cannot parse"):  # data only: no tag is ever constructed
        read_layout(tmp_path / "l.yaml")


def test_the_area_in_a_world_lies_flat_where_drawn_and_has_its_camera(world):
    items = draw_layout(CASTLE[:5], 1)
    world.add_distractor("box", (0.47, -0.32, 0.01), 0.02, (1, 0, 0, 1))
    world.add_distractor("box", (0.45, 0.28, 0.01), 0.02, (1, 0, 0, 1))
    area = setup_pick_area(world, items, seed=1)
    assert world.pick_area is area and len(world.distractors) == 1  # the one inside the area is gone
    for bid, it in zip(area.ids, items):
        pos, q = world.brick_pose(bid)
        assert np.hypot(pos[0] - it.x_m, pos[1] - it.y_m) < 1e-3
        assert abs(pos[2] - 0.0096) < 1e-3
    f = world.render("pick")
    assert f.rgb.shape == (128, 128, 3)
    assert world.sensing.pick_camera != area.nominal_camera  # jittered per trial


def test_a_design_too_large_for_the_area_gets_fewer_spares_then_more_room():
    from brickcraft.sim.pick_area import fit_layout

    many = [("duplo_2x4", "red")] * 11
    items, area = fit_layout(many, 0, PickAreaConfig(spares=3))
    assert len(items) >= 11
    x0, x1, y0, y1 = area.bounds_m()
    assert all(x0 <= c[0] <= x1 and y0 <= c[1] <= y1 for it in items for c in it.corners_m())
    with pytest.raises(LayoutError, match="do not fit even"):
        fit_layout([("duplo_2x4", "red")] * 60, 0, PickAreaConfig(), grow_steps=1)
