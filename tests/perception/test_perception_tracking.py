import cv2
import numpy as np

from brickcraft.perception.tracking import FlowTracker, ResegTracker, TrackConfig, associate, make_tracker
from brickcraft.perception.types import EntityMasks, iou


def _frame(cx: int, cy: int, rng_seed: int = 0):
    """A textured background with a textured 14x14 'gripper' square centred at (cx, cy)."""
    rng = np.random.default_rng(rng_seed)
    bg = cv2.GaussianBlur(rng.integers(0, 255, (96, 96, 3)).astype(np.uint8), (0, 0), 2)
    tex = np.random.default_rng(99).integers(0, 255, (14, 14, 3)).astype(np.uint8)
    img = bg.copy()
    img[cy - 7:cy + 7, cx - 7:cx + 7] = tex
    m = np.zeros((96, 96), bool)
    m[cy - 7:cy + 7, cx - 7:cx + 7] = True
    return img, m


def _seg_from(mask):
    z = np.zeros_like(mask)
    return EntityMasks(z, mask, z)


def test_associate_keeps_continuing_blob_and_drops_far_noise():
    prev = np.zeros((40, 40), bool)
    prev[10:16, 10:16] = True
    new = np.zeros_like(prev)
    new[11:17, 12:18] = True  # moved a little, overlaps
    new[30:33, 30:33] = True  # spurious blob far away
    out = associate(new, prev, max_jump_px=8, min_area_px=2)
    assert out[12, 14] and not out[31, 31]
    # no overlap: nearest blob within the jump is kept, a far one is not
    new2 = np.zeros_like(prev)
    new2[20:26, 10:16] = True
    assert associate(new2, prev, 12, 2).any()
    assert not associate(new2, prev, 5, 2, reacquire=False).any()
    assert associate(new2, prev, 5, 2, reacquire=True).any()


def test_flow_tracker_follows_a_moving_gripper():
    img0, m0 = _frame(30, 40)
    ref = np.zeros_like(m0)
    ref[60:70, 20:40] = True
    tr = FlowTracker(segmenter=None, cfg=TrackConfig(reseed_every=0))
    tr.reset(img0, ref, _seg_from(m0))
    for k in range(1, 6):
        img, m = _frame(30 + 2 * k, 40 + k)
        out = tr.update(img)
    assert iou(out.gripper, m) > 0.7
    assert np.array_equal(out.reference, ref)


def test_reseg_tracker_reference_loses_occluded_pixels():
    img0, m0 = _frame(30, 40)
    ref = np.zeros_like(m0)
    ref[35:45, 20:45] = True  # partly under the gripper square

    def segmenter(rgb):
        # the "segmenter" finds the square by its texture position (ground truth of this synthetic scene)
        return _seg_from(m_current[0])

    m_current = [m0]
    tr = ResegTracker(segmenter)
    out = tr.reset(img0, ref)
    assert not (out.reference & m0).any()
    assert (out.reference | m0).sum() == (ref | m0).sum()
    img1, m1 = _frame(50, 40)
    m_current[0] = m1
    out = tr.update(img1)
    assert np.array_equal(out.gripper, m1)
    assert not (out.reference & m1).any()


def test_oracle_tracker_needs_seg_and_make_tracker_names():
    import pytest

    tr = make_tracker("oracle", structure_ids=[1], gripper_ids=[2], target_ids=[3], ref_id=1)
    seg = np.full((8, 8), -1, np.int32)
    seg[:2] = 1
    seg[4:6] = 2
    tr.reset(np.zeros((8, 8, 3), np.uint8), seg == 1)
    out = tr.update(np.zeros((8, 8, 3), np.uint8), seg)
    assert out.reference[:2].all() and out.gripper[4:6].all()
    with pytest.raises(ValueError):
        tr.update(np.zeros((8, 8, 3), np.uint8))
    with pytest.raises(ValueError, match="unknown tracker"):
        make_tracker("sam9")
