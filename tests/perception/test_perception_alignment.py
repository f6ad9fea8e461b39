import cv2
import numpy as np

from brickcraft.perception.alignment import AlignConfig, align_reference, warp_mask
from brickcraft.perception.types import iou


def _structure(shape=(96, 96)):
    """An L-ish structure of three 'bricks'; the reference is the top one."""
    m = np.zeros(shape, bool)
    m[50:62, 20:60] = True
    m[38:50, 20:34] = True
    ref = np.zeros(shape, bool)
    ref[38:50, 20:34] = True
    return m | ref, ref


def test_ecc_recovers_affine_motion():
    r, ref = _structure()
    w_true = np.array([[1.03, 0.02, 9.0], [-0.01, 0.98, -6.0]], np.float32)
    o = warp_mask(r, w_true, r.shape)
    true_ref = warp_mask(ref, w_true, r.shape)
    g = align_reference(r, ref, o)
    assert g.ok, g.reason
    assert iou(g.mask_ref, true_ref) > 0.9
    assert g.score > 0.9


def test_ecc_ignores_occluded_pixels():
    r, ref = _structure()
    w_true = np.array([[1, 0, -7.0], [0, 1, 4.0]], np.float32)
    o = warp_mask(r, w_true, r.shape)
    occ = np.zeros_like(o)
    occ[40:70, 45:60] = True  # the gripper covers the right end
    g = align_reference(r, ref, o & ~occ, ignore=occ)
    assert g.ok, g.reason
    assert iou(g.mask_ref, warp_mask(ref, w_true, r.shape)) > 0.85


def test_empty_masks_are_reported_not_raised():
    r, ref = _structure()
    z = np.zeros_like(r)
    g = align_reference(r, ref, z)
    assert not g.ok and "empty observed" in g.reason
    g = align_reference(z, z, r)
    assert not g.ok and "empty rendered" in g.reason
    assert g.warp.shape == (2, 3) and g.warp.dtype == np.float32


def test_non_overlapping_masks_are_reported():
    r, ref = _structure()
    o = np.zeros_like(r)
    o[2:12, 70:90] = True
    g = align_reference(r, ref, o, cfg=AlignConfig(init="identity"))
    assert not g.ok and "do not overlap" in g.reason
    # the fallback is the centroid translation, so the mask is at least placed near the observation
    assert g.mask_ref.shape == r.shape


def test_ecc_non_convergence_gives_fallback(monkeypatch):
    import brickcraft.perception.alignment as al

    def boom(*a, **k):
        raise cv2.error("(-7:Iterations do not converge) NaN encountered.")

    monkeypatch.setattr(al.cv2, "findTransformECCWithMask", boom)
    r, ref = _structure()
    o = warp_mask(r, np.array([[1, 0, 5], [0, 1, 3]], np.float32), r.shape)
    g = al.align_reference(r, ref, o)
    assert not g.ok and "did not converge" in g.reason
    assert np.allclose(g.warp[:, :2], np.eye(2)) and np.allclose(g.warp[:, 2], (5, 3), atol=0.5)


def test_alignment_on_rendered_scenes(scenes, renderer):
    """Rendered nominal reference vs. world scenes at random placements and camera jitter (oracle masks)."""
    from brickcraft.perception.scenes import random_structure

    rng = np.random.default_rng(7)
    ious, oks = [], []
    for _ in range(8):
        st, nxt = random_structure(rng, scenes.cfg)
        sc = scenes.sample(rng, structure=st, target=nxt, hand="away")
        ref = st.bricks[int(rng.integers(len(st)))]
        vr = renderer.render_step(st, ref.id)
        g = align_reference(vr.mask_str, vr.mask_ref, sc.labels == 1)
        oks.append(g.ok)
        ious.append(iou(g.mask_ref, sc.seg == sc.body_of[ref.id]))
    assert all(oks)
    assert np.median(ious) >= 0.8, ious


def test_a_distractor_blob_is_pruned_after_a_failed_alignment():
    """A blob labelled structure away from the structure (a distractor, a stretch of table) drags ECC off; the
    retry without it grounds. A true part of the structure is never dropped (dropping it lowers the IoU)."""
    r, ref = _structure()
    w_true = np.array([[1, 0, 6.0], [0, 1, -3.0]], np.float32)
    o = warp_mask(r, w_true, r.shape)
    distractor = np.zeros_like(o)
    distractor[10:30, 70:92] = True  # 440 px, as large as the structure's biggest part
    g0 = align_reference(r, ref, o | distractor, cfg=AlignConfig(prune_blobs=0))
    assert not g0.ok
    g = align_reference(r, ref, o | distractor)
    assert g.ok, g.reason
    assert iou(g.mask_ref, warp_mask(ref, w_true, r.shape)) > 0.9
    # one wrong blob and nothing else: still a reported failure, never an exception
    other = np.zeros_like(o)
    other[5:15, 5:90] = True
    bad = align_reference(r, ref, other)
    assert not bad.ok and bad.reason
