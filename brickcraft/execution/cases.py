"""Single-step trial cases (a base structure, a reference brick and the target to place) and their seeds."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Iterable

import numpy as np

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


def trial_seed(seed: int, case_index: int, rep: int) -> int:
    """The trial seed of repetition ``rep`` of case ``case_index`` (independent of how many are run)."""
    return int(np.random.SeedSequence([int(seed), int(case_index), int(rep)]).generate_state(1)[0])


def seen_cases(eval_dir: str | Path = "designs/eval", skills: Iterable[str] | None = None,
               split: str = "seen") -> list[tuple[SkillCase, str]]:
    """(SkillCase, design file) of the evaluation set's ``split`` structures, in ``index.yaml`` order."""
    import yaml

    from brickcraft.reasoning.evalset import load_eval_case

    d = Path(eval_dir)
    idx = d / "index.yaml"
    if not idx.exists():
        raise FileNotFoundError(f"{idx}: no evaluation-set index (scripts/make_eval_set.py writes it)")
    rows = yaml.safe_load(idx.read_text())["cases"]
    want = None if skills is None else set(skills)
    out = []
    for row in rows:
        if row["split"] != split or (want is not None and row["skill"] not in want):
            continue
        out.append((as_skill_case(load_eval_case(d / row["file"])), str(d / row["file"])))
    if not out:
        raise ValueError(f"{idx}: no {split!r} cases for skills {sorted(want) if want else 'any'}")
    return out
