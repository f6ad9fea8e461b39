"""The wrist-refined servo control (issue 15): anchors of the close look, and one staging trial end to end."""

from __future__ import annotations

import numpy as np

from brickcraft.bricks.model import Brick
from brickcraft.skills.wrist_servo import WristServoPolicy, exposed_anchors


def test_a_covered_reference_is_found_through_the_brick_on_top():
    ref = Brick.make("r", "duplo_2x2", (2, 0, 0), color="yellow")
    on_top = Brick.make("t", "duplo_2x2", (2, 0, 1), color="azure")
    side = Brick.make("s", "duplo_2x4", (4, 0, 0), color="red")
    anchors = exposed_anchors([ref, on_top, side], ref)
    ids = [a.ids for a in anchors]
    assert ("r",) not in ids and ids[0] == ("t",)  # covered: the brick above it, at no x/y offset
    assert np.allclose(anchors[0].offset_m, 0.0) and anchors[0].color == "azure"
    off = {a.ids: a.offset_m for a in anchors}[("s",)]
    assert np.allclose(off, [(4 + 2) * 0.016 - (2 + 1) * 0.016, 0.0])  # the 2x4's centre 3 studs along x
    assert exposed_anchors([ref, side], ref)[0].ids == ("r",)  # an uncovered reference is its own anchor


def test_a_row_of_one_colour_is_one_anchor_with_its_outline():
    row = [Brick.make(f"y{i}", "duplo_2x2", (2 * i, 0, 0), color="yellow") for i in range(3)]
    (a,) = exposed_anchors(row, row[0])
    assert a.ids == ("y0", "y1", "y2") and np.allclose(a.size_m, (0.096, 0.032))
    assert np.allclose(a.offset_m, [0.032, 0.0])  # the row's centre two studs from the first brick's
    # an L of one colour has no rectangular outline: left out
    ell = row[:2] + [Brick.make("y3", "duplo_2x2", (0, 2, 0), color="yellow")]
    assert exposed_anchors(ell, ell[0]) == []


def test_the_wrist_servo_places_a_brick_from_a_staging_start():
    from brickcraft.execution.jobs import SimConfig, skill_trial_specs, trial_world
    from brickcraft.reasoning.evalset import load_eval_case

    case = load_eval_case("designs/eval/stack_seen_00.yaml")
    (spec,) = skill_trial_specs([case], SimConfig(), 1, 1, start="staging")
    pol = WristServoPolicy()
    with trial_world(spec) as w:
        r = spec.run_in(w, pol)
    assert r.success, r.failure
    assert pol.refined and r.privileged == 0
