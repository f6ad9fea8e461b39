from pathlib import Path

import numpy as np
import pytest
import yaml

from brickcraft.engine.context import make_context
from brickcraft.engine import registry

ROOT = Path(__file__).resolve().parents[2]
KINDS = ("render", "segmentation", "alignment", "tracking", "overlay", "verification")


def _option_files():
    return sorted(p for k in KINDS for p in (ROOT / "stages" / k).glob("*.yaml"))


def test_every_option_yaml_names_a_registered_stage_with_valid_fields():
    reg = registry()
    files = _option_files()
    assert {p.parent.name + "/" + p.stem for p in files} >= {
        "render/reference", "segmentation/oracle", "segmentation/color", "segmentation/unet", "alignment/ecc",
        "tracking/reseg", "tracking/flow", "tracking/oracle", "overlay/dim", "overlay/bbox", "overlay/none",
        "verification/visual", "verification/oracle"}
    for p in files:
        data = yaml.safe_load(p.read_text())
        name = data.pop("_stage_")
        assert name in reg, f"{p}: {name} not registered"
        fields = reg[name].config_fields()
        unknown = set(data) - set(fields)
        assert not unknown, f"{p}: unknown config keys {unknown}"
        if name == "tracking.sam2":  # optional: its Config refuses when sam2 or its weights are missing
            from brickcraft.perception.tracking import sam2_unavailable

            why = sam2_unavailable(data.get("checkpoint", ""), data.get("model_cfg", ""))
            if why:
                with pytest.raises(ValueError, match="tracking.sam2 cannot run"):
                    reg[name].Config(**data)
                continue
        reg[name].Config(**data)  # builds


def _frame(scene):
    from brickcraft.sim.camera import Frame

    return Frame(rgb=scene.rgb, depth_m=np.zeros(scene.seg.shape, np.float32), seg=scene.seg, camera=scene.camera)


def test_stage_chain_render_segment_align_track_overlay_verify(scenes, tmp_path):
    from brickcraft.reasoning.plan import AssemblyPlan
    from brickcraft.perception.scenes import design_structure

    reg = registry()
    ctx = make_context("t", 0, tmp_path)
    full = design_structure("castle", 9)
    plan = AssemblyPlan.from_order(full, [(f"b{i}", None if i == 0 else f"b{i - 1}") for i in range(9)])
    step = plan.steps[8]
    ref = reg["render.reference"]().run(ctx, step=step)["reference"]
    assert ref.mask_ref.any() and ref.mask_str_after is not None
    rng = np.random.default_rng(0)
    sc = scenes.sample(rng, structure=step.before, target=step.tgt, hand="held")
    frame = _frame(sc)
    ids = {"structure": list(sc.body_of.values()), "gripper": [sc.robot_body], "target": [sc.target_body]}
    masks = reg["segmentation.oracle"]().run(ctx, frame=frame, ids=ids)["masks"]
    g = reg["alignment.ecc"]().run(ctx, reference=ref, masks=masks)["grounding"]
    assert g.ok, g.reason
    tr = reg["tracking.flow"](reg["tracking.flow"].Config(segmenter="color"))
    out = tr.run(ctx, frame=frame, grounding=g, masks=masks)
    out2 = tr.run(ctx, frame=frame, grounding=g, state=out["state"])
    assert out2["masks"].reference is not None
    manual = reg["overlay.dim"]().run(ctx, frame=frame, masks=out2["masks"])["manual"]
    assert manual.rgb.shape == frame.rgb.shape and manual.rgb.sum() < frame.rgb.sum()
    cond = reg["verification.visual"](reg["verification.visual"].Config(mode="pre")).run(
        ctx, reference=ref, masks=masks, grounding=g)["condition"]
    assert cond.ok, cond.reason
    engaged = {b.id: (b.pos, b.rot) for b in step.before}
    ok = reg["verification.oracle"](reg["verification.oracle"].Config(mode="pre")).run(
        ctx, step=step, engaged=engaged)["condition"]
    assert ok.ok
    with pytest.raises(ValueError, match="mode"):
        reg["verification.oracle"](reg["verification.oracle"].Config(mode="later")).run(ctx, step=step,
                                                                                          engaged=engaged)


def test_every_option_in_stages_fits_its_phase():
    # The pipeline calls the option's registered stage through its ports: each option file of the five phase
    # groups names a stage that fits (the loop offers what it needs and reads what it gives).
    import yaml

    from brickcraft.perception.pipeline import PHASES
    from brickcraft.perception.stages import fitting_stages, phase

    root = Path(__file__).resolve().parents[2] / "stages"
    for group in PHASES:
        files = sorted((root / group).glob("*.yaml"))
        assert files, group
        for f in files:
            spec = yaml.safe_load(f.read_text())
            if spec["_stage_"] == "tracking.sam2":
                continue  # its config refuses to build without the optional package (tested in test_perception_sam2)
            ph = phase(group, spec)
            assert ph.stage in fitting_stages(group), f"{group}/{f.name}"
    assert "overlay.dim" not in fitting_stages("segmentation")
    reg = registry()
    with pytest.raises(ValueError, match="post_warp"):
        reg["verification.visual"].Config(post_warp="sideways")
