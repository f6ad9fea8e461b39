"""AssemblyPlan: the ordered steps eta = (b_ref, b_tgt, tau) with the expected structure around each step."""

from __future__ import annotations

import json
from dataclasses import dataclass, replace
from typing import Any, Sequence

from brickcraft.bricks.model import Brick, Structure
from brickcraft.bricks.tau import Tau


@dataclass(frozen=True)
class PlanStep:
    """One assembly step.

    Attributes:
        step_id: 0-based position in the plan.
        ref: the reference brick already in place (None for the first, hand-placed brick).
        tgt: the brick this step places.
        tau: encoding of ``tgt`` relative to ``ref`` (None for the first step).
        before: the structure before the step.
        after: the structure after the step (``before`` plus ``tgt``).
        grasp_axis: the world axis the fingers close along while placing ``tgt`` (``x`` | ``y``; chosen by the
            planner's operability check; None for the hand-placed first brick or a plan without the check).
    """

    step_id: int
    ref: Brick | None
    tgt: Brick
    tau: Tau | None
    before: Structure
    after: Structure
    grasp_axis: str | None = None


def _brick_json(b: Brick | None) -> dict[str, Any] | None:
    if b is None:
        return None
    return {"brick_id": b.id, "shape": b.type.shape, "color": b.color}


@dataclass(frozen=True)
class AssemblyPlan:
    """An ordered assembly plan for a structure.

    Attributes:
        structure: the finished structure.
        steps: the steps in build order; step 0 places the first brick by hand.
        skill_set: name of the skill set T the plan uses.
    """

    structure: Structure
    steps: tuple[PlanStep, ...]
    skill_set: str = "paper"

    def __len__(self) -> int:
        return len(self.steps)

    @property
    def order(self) -> tuple[str, ...]:
        """Brick ids in build order."""
        return tuple(s.tgt.id for s in self.steps)

    @staticmethod
    def from_order(structure: Structure, order: Sequence[tuple], skill_set: str = "paper") -> "AssemblyPlan":
        """Build the plan from ``(target id, reference id or None[, grasp axis])`` tuples in build order."""
        steps: list[PlanStep] = []
        placed: list[Brick] = []
        for i, item in enumerate(order):
            tid, rid = item[0], item[1]
            axis = item[2] if len(item) > 2 else None
            tgt = structure[tid]
            ref = structure[rid] if rid is not None else None
            before = replace(structure, bricks=tuple(placed))
            placed.append(tgt)
            after = replace(structure, bricks=tuple(placed))
            tau = Tau.between(ref, tgt) if ref is not None else None
            steps.append(PlanStep(i, ref, tgt, tau, before, after, axis))
        return AssemblyPlan(structure, tuple(steps), skill_set)

    def to_paper_json(self) -> list[dict[str, Any]]:
        """The paper's page format: ``[{"step_id", "b_ref", "b_tgt", "task_encoding"}]``."""
        out = []
        for s in self.steps:
            out.append({
                "step_id": s.step_id,
                "b_ref": _brick_json(s.ref),
                "b_tgt": _brick_json(s.tgt),
                "task_encoding": s.tau.paper() if s.tau is not None else None,
                **({"grasp_axis": s.grasp_axis} if s.grasp_axis is not None else {}),
            })
        return out

    def dumps(self) -> str:
        """``to_paper_json`` as indented JSON text."""
        return json.dumps(self.to_paper_json(), indent=2)

    @staticmethod
    def from_paper_json(data: list[dict[str, Any]] | str, structure: Structure | None = None,
                        first_pos: tuple[int, int, int] = (0, 0, 0), skill_set: str = "paper") -> "AssemblyPlan":
        """Read the paper's page format.

        With ``structure`` the bricks are looked up by id (and every tau is checked against it); without, the
        poses are decoded from the taus starting at ``first_pos``, with Duplo bricks of the listed shapes.

        Raises:
            ValueError: malformed entries, unknown ids, or taus that disagree with ``structure``.
        """
        from brickcraft.bricks.library import get_brick_type

        rows = json.loads(data) if isinstance(data, str) else data
        if not isinstance(rows, list) or not rows:
            raise ValueError("a paper plan is a non-empty JSON list of steps")
        placed: dict[str, Brick] = {}
        order: list[tuple[str, str | None]] = []
        for k, row in enumerate(sorted(rows, key=lambda r: int(r.get("step_id", 0)))):
            try:
                tinfo = row["b_tgt"]
                tid = str(tinfo["brick_id"])
                rinfo = row.get("b_ref")
                rid = str(rinfo["brick_id"]) if rinfo else None
                enc = row.get("task_encoding")
            except (KeyError, TypeError) as exc:
                raise ValueError(f"plan step {k}: missing field {exc}") from None
            if rid is not None and rid not in placed:
                raise ValueError(f"plan step {k}: reference {rid!r} is not placed before it")
            if structure is not None:
                if tid not in structure:
                    raise ValueError(f"plan step {k}: brick {tid!r} is not in structure {structure.name!r}")
                tgt = structure[tid]
                if rid is not None and enc is not None:
                    tau = Tau.from_paper(enc)
                    if Tau.between(placed[rid], tgt).vector != tau.vector:
                        raise ValueError(f"plan step {k}: task encoding {enc} disagrees with the structure "
                                         f"({Tau.between(placed[rid], tgt).paper()})")
            else:
                shape = str(tinfo.get("shape", "2x2"))
                try:
                    bt = get_brick_type(f"duplo_{shape}")
                except KeyError:
                    raise ValueError(f"plan step {k}: no Duplo brick of shape {shape!r}") from None
                color = str(tinfo.get("color", "")) or bt.color
                if rid is None:
                    pos, rot = tuple(first_pos), 0
                else:
                    if enc is None:
                        raise ValueError(f"plan step {k}: a step with a reference needs a task_encoding")
                    pos, rot = Tau.from_paper(enc).apply(placed[rid])
                tgt = Brick(tid, bt, pos, rot, color)
            placed[tid] = tgt
            axis = row.get("grasp_axis")
            if axis is not None and axis not in ("x", "y"):
                raise ValueError(f"plan step {k}: grasp_axis must be 'x' or 'y', got {axis!r}")
            order.append((tid, rid, axis))
        if structure is None:
            structure = Structure(tuple(placed.values()), name="plan")
        return AssemblyPlan.from_order(structure, order, skill_set)
