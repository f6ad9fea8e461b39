import numpy as np

from brickcraft.execution.failures import StepEvidence, classify_step, correct_count, failure_counts


def ev(**kw):
    base = dict(engaged={"a": ((0, 0, 0), 0), "t": ((2, 0, 0), 0)}, expected_before={"a": ((0, 0, 0), 0)},
                target_id="t", target_pose=((2, 0, 0), 0), square_ids=frozenset({"a"}))
    base.update(kw)
    return StepEvidence(**base)


def test_classify_step():
    assert classify_step(ev()) is None
    assert classify_step(ev(engaged={"t": ((2, 0, 0), 0)})) == "deformation"
    assert classify_step(ev(engaged={"a": ((0, 0, 0), 0), "t": ((3, 0, 0), 0)})) == "misalignment"
    assert classify_step(ev(engaged={"a": ((0, 0, 0), 0)})) == "misalignment"
    assert classify_step(ev(engaged={"a": ((0, 0, 0), 0)}, collision_n=20.0)) == "collision"
    assert classify_step(ev(engaged={"a": ((0, 0, 0), 0)}, held_lost=True)) == "grasp"
    assert classify_step(ev(perception_failed=True)) == "perception"
    assert failure_counts(["grasp", None, "grasp"])["grasp"] == 2
    assert correct_count({"a": ((0, 0, 0), 2)}, {"a": ((0, 0, 0), 0)}, ["a"]) == 1  # square: any rotation


def test_execute_plan_stage_writes_metrics_and_a_readable_recording(tmp_path, pyramid_plan):
    from brickcraft.engine.context import make_context
    from brickcraft.execution.stages import ExecutePlanStage
    from brickcraft.viz.recording import recorded_entities

    plan = type(pyramid_plan)(pyramid_plan.structure.subset(["b0", "b1", "b3"]),
                              (pyramid_plan.steps[0], pyramid_plan.steps[1], pyramid_plan.steps[3]))
    ctx = make_context("execute", seed=1, run_dir=tmp_path)
    stage = ExecutePlanStage(ExecutePlanStage.Config(image_every=10))
    out = stage.run(ctx, plan=plan)
    ep = out["episode"]
    assert ep.completion_rate == 1.0
    run_dir = ctx.run_dir
    ents = recorded_entities(run_dir / "run.rrd")
    ents = {e.lstrip("/") for e in ents}
    assert {"camera/workspace", "camera/wrist", "wrist_force/z", "world/bricks", "plan/step"} <= ents
    assert len(list((run_dir / "steps").glob("step_*.png"))) == 2
    assert np.isfinite(ep.wall_s)
