import numpy as np
import pytest

from brickcraft.perception.scenes import design_structure
from brickcraft.perception.segmentation import segment_oracle
from brickcraft.perception.types import iou
from brickcraft.perception.verification import check_oracle, check_postcondition, check_precondition
from brickcraft.sim.camera import nominal_workspace_camera
from brickcraft.sim.geometry import NOMINAL_OFFSET_STUDS


def test_reference_render_matches_the_world(scenes, renderer, rng):
    st = design_structure("castle", 9)
    vr = renderer.render_step(st, "b5", design_structure("castle", 10))
    sc = scenes.sample(rng, structure=st, offset_studs=NOMINAL_OFFSET_STUDS, camera=nominal_workspace_camera(),
                       hand="away")
    assert iou(vr.mask_str, sc.labels == 1) > 0.95
    assert iou(vr.mask_ref, sc.seg == sc.body_of["b5"]) > 0.85
    assert vr.mask_ref.any() and not (vr.mask_ref & ~vr.mask_str).any()
    assert vr.mask_tgt_after.any() and (vr.mask_str_after.sum() > vr.mask_str.sum())


def _observe(scenes, rng, placed, offset, cam):
    sc = scenes.sample(rng, structure=placed, offset_studs=offset, camera=cam, hand="away")
    return segment_oracle(sc.seg, sc.body_of.values(), [sc.robot_body], [])


@pytest.mark.parametrize("design,n", [("castle", 8), ("pyramid", 4)])
def test_postcondition_accepts_right_and_rejects_wrong_placement(scenes, renderer, design, n):
    rng = np.random.default_rng(11)
    full = design_structure(design)
    before = full.subset(full.ids[:n])
    after = full.subset(full.ids[:n + 1])
    tgt = full.bricks[n]
    vr = renderer.render_step(before, before.bricks[-1].id, after, tgt.id)
    offset = (NOMINAL_OFFSET_STUDS[0] + 2, NOMINAL_OFFSET_STUDS[1] - 1)
    cam = nominal_workspace_camera().jittered(rng, 5.0, 2.0)
    obs_before = _observe(scenes, rng, before, offset, cam)
    pre, g = check_precondition(vr, obs_before)
    assert pre.ok and g.ok, pre.reason
    right = _observe(scenes, rng, after, offset, cam)
    assert check_postcondition(vr, right, g).ok
    for dx in (1, -2):
        wrong_brick = tgt.moved((tgt.pos[0] + dx, tgt.pos[1], tgt.pos[2]))
        wrong = _observe(scenes, rng, before.with_brick(wrong_brick), offset, cam)
        c = check_postcondition(vr, wrong, g)
        assert not c.ok, (dx, c)
    missing = check_postcondition(vr, obs_before, g)
    assert not missing.ok and "added-brick" in missing.reason
    assert set(vr.alt_after) == {"x+1", "x-1", "y+1", "y-1", "x+2", "x-2"}


@pytest.mark.parametrize("design,n", [("castle", 7), ("house", 5), ("pyramid", 3)])
def test_ranking_rejects_one_stud_off_along_y(scenes, renderer, design, n):
    """One stud off along y (the camera's depth direction) moves the brick 1-2 px: the IoU checks alone
    (``post_rank: false``) accept it in these scenes; the ranking check sees that the y-shifted render fits
    better, and still accepts the right placement."""
    from brickcraft.perception.pipeline import visual_postcondition
    from brickcraft.perception.verification import VerifyConfig, rank_placement

    rng = np.random.default_rng(5)
    full = design_structure(design)
    before, after, tgt = full.subset(full.ids[:n]), full.subset(full.ids[:n + 1]), full.bricks[n]
    vr = renderer.render_step(before, before.bricks[-1].id, after, tgt.id)
    offset, cam = NOMINAL_OFFSET_STUDS, nominal_workspace_camera().jittered(rng, 3.0, 1.0)
    pre, g = check_precondition(vr, _observe(scenes, rng, before, offset, cam))
    assert pre.ok, pre.reason
    right = _observe(scenes, rng, after, offset, cam)
    assert visual_postcondition(vr, right, g, VerifyConfig(), "either").ok
    ok, det = rank_placement(vr, right, g.warp)
    assert ok, det
    off = before.with_brick(tgt.moved((tgt.pos[0], tgt.pos[1] + 1, tgt.pos[2])))
    wrong = _observe(scenes, rng, off, offset, cam)
    assert visual_postcondition(vr, wrong, g, VerifyConfig(post_rank=False), "either").ok  # the old gap
    new = visual_postcondition(vr, wrong, g, VerifyConfig(), "either")
    assert not new.ok and "fits better" in new.reason, new
    assert not check_postcondition(vr, wrong, g).ok  # the step warp's check ranks too

def test_precondition_rejects_a_different_structure(scenes, renderer):
    rng = np.random.default_rng(3)
    vr = renderer.render_step(design_structure("castle", 8), "b0")
    other = design_structure("stairs", 4)
    obs = _observe(scenes, rng, other, NOMINAL_OFFSET_STUDS, nominal_workspace_camera())
    pre, _ = check_precondition(vr, obs)
    assert not pre.ok


def test_oracle_verification():
    st = design_structure("pyramid", 3)
    engaged = {b.id: (b.pos, b.rot) for b in st}
    assert check_oracle(engaged, st).ok
    engaged["b1"] = ((3, 0, 0), 0)
    c = check_oracle(engaged, st)
    assert not c.ok and "misplaced b1" in c.reason
    c = check_oracle({"b0": ((0, 0, 0), 1)}, st.subset(["b0"]))
    assert c.ok  # a 2x2 turned a quarter is the same placement
    c = check_oracle({}, st)
    assert not c.ok and "missing" in c.reason


def test_pre_iou_threshold_scales_with_the_structure_size():
    from brickcraft.perception.verification import VerifyConfig, pre_iou_threshold

    cfg = VerifyConfig()
    one = np.zeros((96, 96), bool)
    one[40:49, 40:50] = True  # about one brick at 96 px
    big = np.zeros((96, 96), bool)
    big[20:50, 20:60] = True  # a castle-sized blob
    t_one, t_big = pre_iou_threshold(one, cfg), pre_iou_threshold(big, cfg)
    assert cfg.pre_iou_floor <= t_one < t_big == cfg.pre_iou
    # a two-pixel misfit of the single brick passes the scaled threshold, not the fixed one
    shifted = np.roll(one, 2, axis=1)
    assert cfg.pre_iou > iou(one, shifted) >= t_one
    assert pre_iou_threshold(one, VerifyConfig(pre_iou_boundary=0.0)) == cfg.pre_iou
    tiny = np.zeros((96, 96), bool)
    tiny[5:7, 5:7] = True
    assert pre_iou_threshold(tiny, cfg) == cfg.pre_iou_floor
