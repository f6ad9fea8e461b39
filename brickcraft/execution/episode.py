"""The whole-plan episode: the first brick placed by hand, then one closed-loop step per plan step."""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Any, Callable

import numpy as np

from brickcraft.execution.failures import correct_count, design_poses, failure_counts, is_square
from brickcraft.execution.step import ExecConfig, StepResult, StepRun, run_step_run, start_step
from brickcraft.sim.pick_area import fit_layout, layout_for, setup_pick_area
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
    #: spares laid out in the pick area (None without one; fewer than asked when a large design fills it)
    pick_area_spares: int | None = None

    def metrics(self) -> dict[str, float]:
        out = {"completion_rate": self.completion_rate, "bricks_placed": self.bricks_placed,
               "bricks_total": self.bricks_total, "retries": self.retries, "cycles": self.cycles,
               "wall_s": self.wall_s, "privileged": self.privileged}
        out.update({f"failures/{k}": v for k, v in self.failures.items()})
        out.update(pick_metrics([p for s in self.steps for p in s.picks], self.privileged_parts))
        if self.pick_area_spares is not None:
            out["pick_area/spares"] = self.pick_area_spares
        return out


def pick_metrics(picks: list, privileged_parts=()) -> dict[str, float]:
    """The picks' counts: attempts, successes, failures by class, the median localization time (ms, pixel
    pick), and ``privileged/pick`` (1 when a privileged pick ran: the pose pick or the oracle)."""
    out: dict[str, float] = {"pick/attempts": len(picks), "pick/ok": sum(p.ok for p in picks),
                             "privileged/pick": int(any(n.startswith("pick.") for n in privileged_parts))}
    for cls in sorted({p.failure for p in picks if p.failure}):
        out[f"pick/failures/{cls}"] = sum(p.failure == cls for p in picks)
    times = [t for p in picks for t in p.localize_s]
    if times:
        out["pick/localize_median_ms"] = float(np.median(times) * 1000.0)
    return out


@dataclass
class EpisodeRun:
    """The live state of an episode (a handle on the world: never cached or copied).

    ``index`` is the next plan step to run; ``done`` is set when every step ran or a failed step stops the
    episode (``cfg.stop_on_failure``).
    """

    world: Any
    plan: Any
    policy: Any
    cfg: ExecConfig
    seed: int
    log: PrivilegeLog
    rng: np.random.Generator
    t0: float
    design: Any
    squares: list
    results: list[StepResult]
    best: int
    on_cycle: Callable | None = None
    on_step: Callable | None = None
    perception: Any = None
    index: int = 1
    done: bool = False
    step: StepRun | None = None
    #: False: the perception only grounds and tracks (the policy's manual); ground truth alone decides the retries
    verify: bool = True


def start_episode(world, plan, policy, cfg: ExecConfig | None = None, seed: int = 0,
                  on_cycle: Callable | None = None, on_step: Callable | None = None,
                  perception=None, verify: bool = True) -> EpisodeRun:
    """The episode before its second plan step: the first brick placed by hand (arguments as :func:`execute_plan`)."""
    cfg = cfg or ExecConfig()
    log = PrivilegeLog(world)
    rng = np.random.default_rng(seed)
    t0 = time.perf_counter()
    design = design_poses(plan.structure)
    squares = [b.id for b in plan.structure if is_square(b)]
    first = plan.steps[0]
    if first.tgt.id not in world.bodies:
        world.add_brick(first.tgt, locked=True)
    if cfg.pick_area is not None and getattr(world, "pick_area", None) is None:  # issue #16: the scattered bricks
        needed = [(s.tgt.type.name, s.tgt.color) for s in plan.steps[1:]]
        if cfg.pick_area.layout == "scatter":
            items, area_cfg = fit_layout(needed, seed, cfg.pick_area)  # a large design: fewer spares, a larger area
        else:
            items, area_cfg = layout_for(needed, seed, cfg.pick_area), cfg.pick_area
        area = setup_pick_area(world, items, area_cfg, seed)
        area.spares = len(area.items) - len(needed)
    results = [StepResult(first.step_id, first.tgt.id, True, None, 1, 0, 0)]
    best = correct_count(world.engaged(), design, squares)
    return EpisodeRun(world, plan, policy, cfg, int(seed), log, rng, t0, design, squares, results, best, on_cycle,
                      on_step, perception, 1, len(plan.steps) <= 1, verify=verify)


def begin_step(ep: EpisodeRun) -> StepRun:
    """The state of the episode's next plan step, before its first attempt."""
    ep.step = start_step(ep.world, ep.plan.steps[ep.index], ep.policy, ep.cfg, ep.rng, ep.on_cycle,
                         perception=ep.perception, privilege=ep.log, verify=ep.verify)
    return ep.step


def end_step(ep: EpisodeRun, r: StepResult) -> bool:
    """Record the finished step (best count so far, ``on_step`` hook); True when the episode is over."""
    ep.results.append(r)
    ep.best = max(ep.best, correct_count(ep.world.engaged(), ep.design, ep.squares))
    if ep.on_step is not None:
        ep.on_step(ep.world, ep.plan.steps[ep.index], r)
    ep.index += 1
    ep.step = None
    ep.done = ep.index >= len(ep.plan.steps) or (not r.success and ep.cfg.stop_on_failure)
    return ep.done


def episode_result(ep: EpisodeRun) -> EpisodeResult:
    """The episode's result (completion rate, failures, cycles, wall time, privileged parts)."""
    results, total = ep.results, len(ep.plan.structure)
    all_fail = [f for r in results for f in r.failures]
    return EpisodeResult(ep.best / total if total else 0.0, ep.best, total, sum(r.retries for r in results),
                         failure_counts(all_fail), results, sum(r.cycles for r in results),
                         time.perf_counter() - ep.t0, ep.plan.structure.name, ep.seed, ep.log.privileged,
                         tuple(sorted(ep.log.used)),
                         getattr(getattr(ep.world, "pick_area", None), "spares", None))


def execute_plan(world, plan, policy, cfg: ExecConfig | None = None, seed: int = 0,
                 on_cycle: Callable | None = None, on_step: Callable | None = None,
                 perception=None, verify: bool = True) -> EpisodeResult:
    """Execute a plan: the first brick placed by hand, then pick -> assembly skill -> check -> next.

    Completion rate = the largest count of bricks engaged at their designed pose at any step boundary / total.
    The result's ``privileged`` says whether any privileged part ran (:class:`PrivilegeLog`). The same functions
    (:func:`start_episode`, :func:`begin_step`, :func:`end_step`, :func:`episode_result`) back the loop nodes of
    the node recipe (:mod:`brickcraft.execution.stages`).
    """
    ep = start_episode(world, plan, policy, cfg, seed, on_cycle, on_step, perception, verify)
    while not ep.done:
        run = begin_step(ep)
        end_step(ep, run_step_run(run))
    return episode_result(ep)
