"""The whole-plan episode: the first brick placed by hand, then one closed-loop step per plan step."""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Callable

import numpy as np

from brickcraft.execution.failures import correct_count, design_poses, failure_counts, is_square
from brickcraft.execution.step import ExecConfig, StepResult, run_step
from brickcraft.sim.privileged import PrivilegeLog


@dataclass
class EpisodeResult:
    """Outcome of executing a plan."""

    completion_rate: float
    bricks_placed: int
    bricks_total: int
    retries: int
    failures: dict[str, int]
    steps: list[StepResult]
    cycles: int
    wall_s: float
    #: design name (``plan.structure.name``) and trial seed, for per-design aggregation
    design: str = ""
    seed: int = 0
    #: 1 when a privileged part ran (pose pick, scripted expert, oracle perception, handover; see ``used``)
    privileged: int = 0
    privileged_parts: tuple[str, ...] = ()

    def metrics(self) -> dict[str, float]:
        out = {"completion_rate": self.completion_rate, "bricks_placed": self.bricks_placed,
               "bricks_total": self.bricks_total, "retries": self.retries, "cycles": self.cycles,
               "wall_s": self.wall_s, "privileged": self.privileged}
        out.update({f"failures/{k}": v for k, v in self.failures.items()})
        return out


def execute_plan(world, plan, policy, cfg: ExecConfig | None = None, seed: int = 0,
                 on_cycle: Callable | None = None, on_step: Callable | None = None,
                 perception=None) -> EpisodeResult:
    """Execute a plan: the first brick placed by hand, then pick -> assembly skill -> check -> next.

    Completion rate = the largest count of bricks engaged at their designed pose at any step boundary / total.
    The result's ``privileged`` says whether any privileged part ran (:class:`PrivilegeLog`).
    """
    cfg = cfg or ExecConfig()
    log = PrivilegeLog(world)
    rng = np.random.default_rng(seed)
    t0 = time.perf_counter()
    design = design_poses(plan.structure)
    squares = [b.id for b in plan.structure if is_square(b)]
    first = plan.steps[0]
    if first.tgt.id not in world.bodies:
        world.add_brick(first.tgt, locked=True)
    results = [StepResult(first.step_id, first.tgt.id, True, None, 1, 0, 0)]
    best = correct_count(world.engaged(), design, squares)
    for step in plan.steps[1:]:
        r = run_step(world, step, policy, cfg, rng, on_cycle, perception=perception, privilege=log)
        results.append(r)
        best = max(best, correct_count(world.engaged(), design, squares))
        if on_step is not None:
            on_step(world, step, r)
        if not r.success and cfg.stop_on_failure:
            break
    total = len(plan.structure)
    all_fail = [f for r in results for f in r.failures]
    return EpisodeResult(best / total if total else 0.0, best, total, sum(r.retries for r in results),
                         failure_counts(all_fail), results, sum(r.cycles for r in results),
                         time.perf_counter() - t0, plan.structure.name, int(seed), log.privileged,
                         tuple(sorted(log.used)))
