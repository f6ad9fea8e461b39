"""The post-condition's depth check: a brick the silhouette cannot see (stacked where the structure already covers
the image) is judged by the heights the RGB-D camera measures."""

import numpy as np
import pytest

from brickcraft.bricks.model import Brick, Structure
from brickcraft.bricks.library import BRICK_TYPES
from brickcraft.perception.depth_check import added_height_check, height_map_m, observed_height_m
from brickcraft.perception.segmentation import segment_oracle
from brickcraft.perception.verification import VerifyConfig, check_postcondition, check_precondition
from brickcraft.sim.camera import nominal_workspace_camera
from brickcraft.sim.geometry import NOMINAL_OFFSET_STUDS


def _blind_step():
    """A yellow 2x2 on the near half of a yellow 2x4 turned along y (a committed tier-1 design): from the
    table-side camera the 2x2's faces fall on pixels the 2x4 already covered."""
    lower = Brick("b1", BRICK_TYPES["duplo_2x4"], (0, 0, 0), 1, "yellow")
    upper = Brick("b2", BRICK_TYPES["duplo_2x2"], (0, 0, 1), 0, "yellow")
    return Structure([lower]), Structure([lower, upper])


def _scene(scenes, rng, structure, offset, cam):
    sc = scenes.sample(rng, structure=structure, offset_studs=offset, camera=cam, hand="away")
    return sc, segment_oracle(sc.seg, sc.body_of.values(), [sc.robot_body], [])


@pytest.fixture
def blind(scenes, renderer):
    rng = np.random.default_rng(21)
    before, after = _blind_step()
    vr = renderer.render_step(before, "b1", after, "b2")
    offset = (NOMINAL_OFFSET_STUDS[0] + 1, NOMINAL_OFFSET_STUDS[1] - 1)
    cam = nominal_workspace_camera().jittered(rng, 5.0, 2.0)
    sc0, m0 = _scene(scenes, rng, before, offset, cam)
    pre, g = check_precondition(vr, m0)
    assert pre.ok and g.ok, pre.reason
    return vr, g, (sc0, m0), _scene(scenes, rng, after, offset, cam)


def test_reference_heights_are_the_rendered_world_heights(renderer):
    before, after = _blind_step()
    vr = renderer.render_step(before, "b1", after, "b2")
    top = vr.height_after[vr.mask_tgt_after]
    # a duplo 2x2 on one layer: its top face at two layers (2 x 19.2 mm) above the plate top, studs above that
    assert np.percentile(top, 95) == pytest.approx(np.nanmax(vr.height_str) + 0.0192, abs=0.003)
    cam = nominal_workspace_camera(4, 4)
    assert np.isnan(height_map_m(np.full((4, 4), cam.far_m, np.float32), cam)).all()  # nothing hit


def test_the_silhouette_cannot_see_the_stacked_brick_and_depth_can(blind):
    vr, g, (sc0, m0), (sc1, m1) = blind
    nodepth = check_postcondition(vr, m1, g, VerifyConfig(post_depth="off"))
    c = check_postcondition(vr, m1, g, depth_m=sc1.depth_m)
    assert c.details["silhouette_blind"] and c.details["added_px"] < 0.5 * c.details["target_px"]
    assert c.ok, c.reason
    ok, det = added_height_check(vr, m1, observed_height_m(sc1.depth_m), g.warp)
    assert ok and det["depth_added_frac"] > 0.7, det
    # the brick missing: the before-state observed after the step
    gone = check_postcondition(vr, m0, g, depth_m=sc0.depth_m)
    assert not gone.ok and "depth" in gone.reason, gone.reason
    ok, det = added_height_check(vr, m0, observed_height_m(sc0.depth_m), g.warp)
    assert ok is False and det["depth_added_frac"] < 0.2, det
    # without depth the silhouette alone rejects the placed brick (the false reject this check removes)
    assert not nodepth.ok and "added-brick IoU" in nodepth.reason, nodepth.reason


def test_depth_only_overturns_the_rejections_the_silhouette_cannot_make(blind):
    vr, g, _, (sc1, m1) = blind
    h = observed_height_m(sc1.depth_m)
    # a structure-wide failure stays a failure whatever depth says
    extra = m1.structure.copy()
    extra[:10, :30] = True
    bad = type(m1)(extra, m1.gripper, m1.target)
    c = check_postcondition(vr, bad, g, depth_m=sc1.depth_m)
    assert not c.ok and "unexpected structure px" in c.reason
    # a uniform error of the camera's height scale is absorbed by the offset of the structure below
    ok, det = added_height_check(vr, m1, h + 0.012, g.warp)
    assert ok and det["depth_offset_from"] == "structure", det


def test_bad_depth_mode_is_refused():
    with pytest.raises(ValueError, match="post_depth must be one of off, fallback"):
        VerifyConfig(post_depth="sometimes")


@pytest.mark.parametrize("design,n", [("castle", 7), ("pyramid", 3)])
def test_depth_tells_a_brick_one_stud_off_along_y(scenes, renderer, design, n):
    """One stud along y (the camera's depth direction) is 1-2 px of silhouette but ~15 mm of depth."""
    from brickcraft.perception.depth_check import rank_depth
    from brickcraft.perception.scenes import design_structure

    rng = np.random.default_rng(5)
    full = design_structure(design)
    before, after, tgt = full.subset(full.ids[:n]), full.subset(full.ids[:n + 1]), full.bricks[n]
    vr = renderer.render_step(before, before.bricks[-1].id, after, tgt.id)
    offset, cam = NOMINAL_OFFSET_STUDS, nominal_workspace_camera().jittered(rng, 3.0, 1.0)
    sc0, m0 = _scene(scenes, rng, before, offset, cam)
    pre, g = check_precondition(vr, m0)
    assert pre.ok, pre.reason
    sc1, m1 = _scene(scenes, rng, after, offset, cam)
    ok, det = rank_depth(vr, m1, sc1.depth_m, g.warp)
    assert ok, det
    for dy in (1, -1):
        off = before.with_brick(tgt.moved((tgt.pos[0], tgt.pos[1] + dy, tgt.pos[2])))
        scw, mw = _scene(scenes, rng, off, offset, cam)
        ok, det = rank_depth(vr, mw, scw.depth_m, g.warp)
        assert ok is False and det["depth_rank_best"] == f"y{dy:+d}", det
        assert not check_postcondition(vr, mw, g, depth_m=scw.depth_m).ok


@pytest.mark.parametrize("frac,limit,overturned", [(0.41, 0.5, True), (0.41, 0.3, False), (0.2, 0.3, True)])
def test_an_overturn_needs_a_clear_enough_depth_verdict(monkeypatch, frac, limit, overturned):
    from brickcraft.perception import verification as v

    monkeypatch.setattr(v, "rank_placement", lambda *a, **k: (False, {"rank_best": "y+1", "rank_best_score": 0.6,
                                                                       "rank_designed": 0.5}))
    monkeypatch.setattr(v, "rank_depth", lambda *a, **k: (True, {"depth_rank_best": "y+1",
                                                                  "depth_rank_best_frac": frac}))
    ref = type("Ref", (), {"depth_after": np.zeros((2, 2))})()
    ok, det, reason = v.rank_with_depth(ref, None, np.eye(2, 3), VerifyConfig(depth_overturn_max_frac=limit),
                                        depth_m=np.zeros((2, 2)))
    assert ok is overturned and bool(det.get("rank_overturned_by_depth")) is overturned
    assert (reason == "") is overturned and (overturned or "y+1 fits better" in reason)
    with pytest.raises(ValueError, match="depth_overturn_max_frac must be in"):
        VerifyConfig(depth_overturn_max_frac=1.5)
