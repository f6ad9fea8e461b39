"""Independent replay check of a plan: every step forward satisfies the four criteria."""

from brickcraft.bricks.tau import Tau
from brickcraft.reasoning.config import PlannerConfig
from brickcraft.reasoning.criteria import observable_in, operable_in
from brickcraft.reasoning.stability import analyze_stability


def replay_problems(plan, config: PlannerConfig) -> list[str]:
    """Problems found when replaying ``plan`` forward (empty when valid)."""
    out = []
    skills = config.skill_set()
    full = plan.structure
    assert sorted(plan.order) == sorted(full.ids), "plan must place every brick exactly once"
    first = plan.steps[0]
    if first.ref is not None or first.tgt.pos[2] != 0:
        out.append("step 0 must be a hand-placed brick on the baseplate")
    for s in plan.steps:
        assert tuple(b.id for b in s.after.bricks) == tuple(plan.order[: s.step_id + 1])
        assert set(s.after.ids) - set(s.before.ids) == {s.tgt.id}
        models = config.contact_models()
        if not analyze_stability(s.after, models).stable:
            out.append(f"step {s.step_id}: structure after is not stable")
        if s.step_id == 0:
            continue
        if s.ref is None or s.ref.id not in s.before:
            out.append(f"step {s.step_id}: reference missing")
            continue
        if s.tau != Tau.between(s.ref, s.tgt) or not skills.allows(s.ref, s.tgt):
            out.append(f"step {s.step_id}: tau {s.tau} not in T")
        if operable_in(s.after, s.tgt.id, config, s.grasp_axis):  # the axis the plan chose for the step
            out.append(f"step {s.step_id}: not operable")
        # the camera is placed for the finished structure (or the baseplate), as in the planner
        vt = observable_in(s.after, s.tgt.id, config, camera_structure=full)
        vr = observable_in(s.before, s.ref.id, config, camera_structure=full)
        if vt < config.visible_fraction or vr < config.visible_fraction:
            out.append(f"step {s.step_id}: not observable ({vt:.2f}, {vr:.2f})")
    return out
