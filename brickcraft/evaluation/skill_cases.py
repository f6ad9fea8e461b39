"""Single-step skill evaluation cases: a base structure, a reference brick and the target to place."""

from __future__ import annotations

from dataclasses import dataclass

from brickcraft.bricks.model import Brick, Structure


@dataclass(frozen=True)
class SkillCase:
    """One evaluation base structure with its next step.

    Attributes:
        name: case name (e.g. the design file stem).
        skill: ``stack`` / ``stack_offset`` / ``beside``.
        split: ``seen`` or ``unseen``.
        base: the bricks already built.
        ref_id: the reference brick (in ``base``).
        tgt: the brick to place.
    """

    name: str
    skill: str
    split: str
    base: Structure
    ref_id: str
    tgt: Brick

    def plan_step(self):
        """The case as a :class:`~brickcraft.reasoning.plan.PlanStep`."""
        from brickcraft.bricks.tau import Tau
        from brickcraft.reasoning.plan import PlanStep

        ref = self.base[self.ref_id]
        return PlanStep(len(self.base), ref, self.tgt, Tau.between(ref, self.tgt), self.base,
                        self.base.with_brick(self.tgt))


def cases_from_plan(plan, split: str = "seen", name: str = "") -> list[SkillCase]:
    """Every step after the first of a plan as a single-step case."""
    from brickcraft.bricks.tau import skill_name

    return [SkillCase(f"{name or plan.structure.name}/{s.step_id}", skill_name(s.tau), split, s.before, s.ref.id, s.tgt)
            for s in plan.steps[1:]]


def as_skill_case(obj) -> SkillCase:
    """A SkillCase from itself or from a ``brickcraft.reasoning.evalset.EvalCase``-like object."""
    if isinstance(obj, SkillCase):
        return obj
    try:
        return SkillCase(obj.name, obj.skill, obj.split, obj.structure, obj.reference_id, obj.target)
    except AttributeError as exc:
        raise TypeError(f"not a skill case: {type(obj).__name__} lacks {exc.name!r}") from None
