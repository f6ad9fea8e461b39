import numpy as np
import pytest

from brickcraft.perception.scenes import SceneConfig, design_structure
from brickcraft.perception.segmentation import decode_seg, per_class_iou, segment_color, segment_oracle
from brickcraft.perception.unet_config import DEFAULT_CHECKPOINT


def test_decode_seg_handles_link_encoded_and_plain_buffers():
    seg = np.array([[-1, 5, 5 + (3 << 24)]], dtype=np.int32)
    obj, link = decode_seg(seg)
    assert obj.tolist() == [[-1, 5, 5]]
    assert link.tolist() == [[-2, -1, 2]]
    m = segment_oracle(seg, structure_ids=[], gripper_ids=[(5, 2)], target_ids=[])
    assert m.gripper.tolist() == [[False, False, True]]


def test_oracle_matches_scene_labels(scenes, rng):
    sc = scenes.sample(rng, hand="held")
    m = segment_oracle(sc.seg, sc.body_of.values(), [sc.robot_body], [sc.target_body])
    assert np.array_equal(m.to_labels(), sc.labels)
    assert m.target.any() and m.structure.any()


def test_color_segments_a_plain_structure(scenes, rng):
    """World colours, no hand, no loose bricks: the structure blob is found."""
    st = design_structure("castle", 8, "yellow")
    old = scenes.cfg
    scenes.cfg = SceneConfig(recolor_prob=0.0, light_jitter=False, feeder_prob=0.0, distractor_prob=0.0)
    try:
        sc = scenes.sample(rng, structure=st, hand="away")
    finally:
        scenes.cfg = old
    m = segment_color(sc.rgb)
    assert per_class_iou(m, sc.labels)["structure"] >= 0.85
    assert not m.target.any()


@pytest.mark.skipif(not DEFAULT_CHECKPOINT.exists(), reason="no committed U-Net checkpoint")
def test_unet_per_class_iou_on_held_out_scenes():
    from brickcraft.perception.scenes import generate_dataset
    from brickcraft.perception.unet import UNetSegmenter, evaluate_iou

    x, y = generate_dataset(20, seed=424242)  # a seed never used for training
    seg = UNetSegmenter()
    m = evaluate_iou(seg.predict_labels, x, y)
    assert m["iou_structure"] >= 0.9, m
    assert m["iou_gripper"] >= 0.9, m
    assert m["iou_target"] >= 0.7, m


def test_unet_forward_shapes_and_checkpoint_roundtrip(tmp_path):
    import torch

    from brickcraft.perception.unet import UNet, UNetSegmenter, load_checkpoint, save_checkpoint

    net = UNet((4, 8))
    x = torch.rand(2, 3, 32, 32)
    assert net(x).shape == (2, 4, 32, 32)
    p = tmp_path / "w.pt"
    save_checkpoint(net.eval(), p, {"note": 1})
    net2, meta = load_checkpoint(p)
    assert meta == {"note": 1}
    assert torch.allclose(net2(x), net(x), atol=2e-2)  # fp16 storage
    masks = UNetSegmenter(p)(np.zeros((32, 32, 3), np.uint8))
    assert masks.shape == (32, 32)


def _masks(structure, gripper=None):
    from brickcraft.perception.types import EntityMasks

    z = np.zeros_like(structure)
    return EntityMasks(structure, z if gripper is None else gripper, z.copy())


def test_fill_structure_holes_fills_small_enclosed_holes_only():
    from brickcraft.perception.segmentation import fill_structure_holes

    st = np.zeros((40, 60), bool)
    st[5:15, 5:15] = True
    st[8:11, 8:11] = False  # 9-px hole inside a brick face: filled
    st[5:35, 25:55] = True
    st[10:30, 30:50] = False  # 400-px courtyard: kept
    st[20:23, 5:15] = True
    st[20:23, 9:11] = False  # a notch open to the outside: kept
    out = fill_structure_holes(_masks(st), 40).structure
    assert out[8:11, 8:11].all()
    assert not out[10:30, 30:50].any()
    assert not out[20:23, 9:11].any()
    assert np.array_equal(out & st, st)  # nothing removed
    assert np.array_equal(fill_structure_holes(_masks(st), 0).structure, st)


def test_fill_structure_holes_keeps_holes_framed_by_the_gripper():
    from brickcraft.perception.segmentation import fill_structure_holes

    st = np.zeros((30, 30), bool)
    grip = np.zeros_like(st)
    grip[5:15, 5:15] = True
    grip[8:11, 8:11] = False  # a hole inside the gripper mask: not structure
    out = fill_structure_holes(_masks(st | np.pad(np.ones((2, 2), bool), ((25, 3), (25, 3))), grip), 40)
    assert not out.structure[8:11, 8:11].any()
    assert np.array_equal(out.gripper, grip)


def test_resolve_weights_finds_committed_names_and_rejects_unknown():
    from brickcraft.paths import resolve_weights

    assert resolve_weights(DEFAULT_CHECKPOINT.name, "perception") == DEFAULT_CHECKPOINT
    with pytest.raises(FileNotFoundError, match="no_such_weights"):
        resolve_weights("no_such_weights.pt", "perception")


def test_pipeline_unet_option_takes_fill_holes_and_rejects_unknown_keys():
    from brickcraft.perception.stages import perception_config

    cfg = perception_config(segmentation={"_stage_": "segmentation.unet", "fill_holes_px": 0})
    assert cfg.phases["segmentation"].config.fill_holes_px == 0
    assert perception_config().phases["segmentation"].config.fill_holes_px > 0
    with pytest.raises(ValueError, match="'fill_hole' of segmentation.unet: unknown config key.*fill_holes_px"):
        perception_config(segmentation={"_stage_": "segmentation.unet", "fill_hole": 3})
