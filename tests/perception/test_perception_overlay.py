import numpy as np
import pytest

from brickcraft.perception.overlay import dim_weights, make_overlay, overlay_bbox, overlay_dim, overlay_none
from brickcraft.perception.types import EntityMasks


def _scene():
    rng = np.random.default_rng(0)
    rgb = rng.integers(40, 256, size=(96, 96, 3), dtype=np.uint8)
    mask = np.zeros((96, 96), dtype=bool)
    mask[40:56, 30:50] = True
    return rgb, mask


def test_dim_attenuates_75_percent_far_outside_and_nothing_inside():
    rgb, mask = _scene()
    out = overlay_dim(rgb, mask).rgb.astype(float)
    far = np.zeros_like(mask)
    far[:20, :] = True  # >= 20 px from the mask
    ratio = out[far] / rgb[far].astype(float)
    assert np.allclose(ratio, 0.25, atol=0.5 / 40)
    assert np.array_equal(out[mask], rgb[mask].astype(float))


def test_dim_ramp_is_monotone_and_10_px_wide():
    mask = np.zeros((64, 64), dtype=bool)
    mask[:, :20] = True  # last mask column 19: distance along a row = column - 19
    w = dim_weights(mask, floor=0.25, ramp_px=10)
    row = w[32]
    assert np.all(row[:20] == 1.0)
    ramp = row[19:30]  # distance 0 (last mask column) .. 10 px
    assert np.all(np.diff(ramp) < 0), "the ramp must fall strictly over its 10 px"
    assert np.isclose(row[29], 0.25) and np.all(row[29:] == pytest.approx(0.25))
    assert 0.25 < row[24] < 1.0


def test_dim_with_entity_masks_keeps_reference_gripper_target():
    rgb, mask = _scene()
    z = np.zeros_like(mask)
    grip = z.copy()
    grip[5:10, 80:90] = True
    m = EntityMasks(structure=mask, gripper=grip, target=z, reference=mask)
    sm = overlay_dim(rgb, m)
    assert np.array_equal(sm.highlight, mask | grip)
    assert np.array_equal(sm.rgb[grip], rgb[grip])


def test_dim_empty_mask_dims_everything():
    rgb, _ = _scene()
    out = overlay_dim(rgb, np.zeros((96, 96), bool)).rgb
    assert np.allclose(out, np.floor(rgb * 0.25 + 0.5), atol=1)


def test_bbox_draws_box_edges_only_and_none_is_identity():
    rgb, mask = _scene()
    m = EntityMasks(mask, np.zeros_like(mask), np.zeros_like(mask), reference=mask)
    out = overlay_bbox(rgb, m).rgb
    assert (out[40, 30:50] == (0, 255, 255)).all() and (out[55, 30:50] == (0, 255, 255)).all()
    assert np.array_equal(out[45:50, 35:45], rgb[45:50, 35:45])
    assert np.array_equal(overlay_none(rgb, m).rgb, rgb)
    with pytest.raises(ValueError, match="unknown overlay"):
        make_overlay("glow", rgb, m)
