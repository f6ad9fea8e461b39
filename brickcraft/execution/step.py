"""One plan step in the closed loop: pick -> pre-condition -> skill (every control cycle) -> post-condition -> retry.

Ground truth (:mod:`brickcraft.execution.failures`) decides the step's success and failure class; a perception
object, when given, grounds the step, tracks every cycle and gives the visual post-condition that decides the retry.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from brickcraft.execution.failures import StepEvidence, classify_step, design_poses, is_square
from brickcraft.perception.types import PerceptionError
from brickcraft.skills.pick import PickConfig, pick

__all__ = ["ExecConfig", "PerceptionError", "StepResult", "run_step", "target_pose"]


@dataclass
class StepResult:
    """Outcome of one plan step (after retries)."""

    step_id: int
    target_id: str
    success: bool
    failure: str | None
    attempts: int
    retries: int
    cycles: int
    failures: list[str] = field(default_factory=list)
    detail: str = ""


@dataclass
class ExecConfig:
    """Runner parameters."""

    max_cycles: int = 200
    retries: int = 2
    settle_cycles: int = 2
    collision_threshold_n: float = 8.0
    stop_on_failure: bool = True
    pick: PickConfig = field(default_factory=PickConfig)


def target_pose(step):
    """Designated grid pose of a step's target (design frame): tau from the reference's design pose."""
    if step.ref is not None and step.tau is not None:
        return step.tau.apply(step.ref)
    return tuple(step.tgt.pos), step.tgt.rot


def _run_policy(world, step, policy, max_cycles: int, on_cycle: Callable | None) -> tuple[int, bool, float]:
    """Run a policy until done; returns (cycles, grasp lost before release, pre-insertion collision force)."""
    world.max_contact_n.clear()
    policy.reset(step, world)
    cycles, lost, coll = 0, False, 0.0
    while not policy.done and cycles < max_cycles:
        obs = world.observe(getattr(policy, "views", ()))
        action = policy.act(obs)
        phase = getattr(policy, "phase", "")
        if phase in ("lift", "above", "aligned"):
            coll = max([coll, *world.max_contact_n.values()])
        world.max_contact_n.clear()
        world.step(action)
        cycles += 1
        if world.held is None and phase not in ("release", "retreat") and action.gripper >= 0.5:
            lost = True
        if on_cycle is not None:
            on_cycle(world, step, obs, action)
    return cycles, lost, coll


def _then(first: Callable, second: Callable | None) -> Callable:
    """One ``on_cycle`` hook: ``first`` (perception tracking) then ``second`` (e.g. a recorder), if any."""
    if second is None:
        return first

    def both(*args) -> None:
        first(*args)
        second(*args)

    return both


def _pick_attempt(world, tgt, cfg: ExecConfig, rng: np.random.Generator) -> tuple[int, str | None]:
    """Pick the target from wherever it lies; returns (cycles, failure detail or None when held).

    A failed pick puts a held brick down; a brick out of the workspace or lying where a top grasp cannot take it
    is discarded, so the feeder supplies a fresh one for the next attempt.
    """
    body = world.bodies[tgt.id]
    if world.held is not None:
        world.release_grasp()
    res = pick(world, tgt.id, cfg.pick, rng)
    if res.ok:
        return res.cycles, None
    if world.held == body:
        world.release_grasp("pick failed")  # a skewed grasp is put down, not assembled
    pos, _ = world.brick_pose(tgt.id)
    if (np.hypot(pos[0], pos[1]) > cfg.pick.reach_max_m or pos[2] < -0.05 or "visible" in res.reason
            or "upright" in res.reason):
        world.remove_brick(tgt.id)
    return res.cycles, f"pick: {res.reason}"


def run_step(world, step, policy, cfg: ExecConfig | None = None, rng: np.random.Generator | None = None,
             on_cycle: Callable | None = None, start_held: bool = False, perception=None) -> StepResult:
    """Pick the step's brick (unless ``start_held``), run the assembly policy, check ground truth, retry.

    ``perception`` (optional, e.g. :class:`brickcraft.perception.pipeline.PerceptionPipeline`): its
    ``before_skill(world, step)`` grounds the step and checks the pre-condition (raising ``PerceptionError``),
    its ``on_cycle`` hook tracks every control cycle (called before ``on_cycle``), and its
    ``after_skill(world, step, truth_failure) -> bool`` (the visual post-condition) decides the retry;
    ground truth still gives the step's success and failure class.

    On a failed post-condition the brick is picked again from wherever it lies (lifting it off a wrong pose
    breaks its lock) and the policy runs again, up to ``cfg.retries`` times. A disturbed earlier brick
    (``deformation``) ends the step at once.
    """
    cfg = cfg or ExecConfig()
    rng = rng or np.random.default_rng(0)
    tgt = step.tgt
    pose = target_pose(step)
    expected = design_poses(step.before)
    squares = frozenset(b.id for b in step.before if is_square(b))
    hook = on_cycle if perception is None else _then(perception.on_cycle, on_cycle)
    failures: list[str] = []
    details: list[str] = []
    cycles = 0
    attempts = 0
    for attempt in range(cfg.retries + 1):
        attempts += 1
        if tgt.id not in world.bodies:
            world.spawn_at_feeder(tgt, dpos_m=rng.uniform(-0.003, 0.003, 2), dyaw_rad=rng.uniform(-0.05, 0.05))
        if not (start_held and attempt == 0) and world.held != world.bodies[tgt.id]:
            c, why = _pick_attempt(world, tgt, cfg, rng)
            cycles += c
            if why is not None:
                failures.append("grasp")
                details.append(why)
                continue
        perception_failed = lost = False
        coll = 0.0
        try:
            if perception is not None:
                perception.before_skill(world, step)
            c, lost, coll = _run_policy(world, step, policy, cfg.max_cycles, hook)
            cycles += c
        except PerceptionError as exc:
            perception_failed = True
            details.append(f"perception: {exc}")
        world.settle(cfg.settle_cycles)
        cycles += cfg.settle_cycles
        ev = StepEvidence(world.engaged(), expected, tgt.id, pose, is_square(tgt), squares, lost, coll,
                          perception_failed)
        cls = classify_step(ev, cfg.collision_threshold_n)
        seen_ok = None if perception is None or perception_failed else perception.after_skill(world, step, cls)
        if cls is None and seen_ok is False:
            cls = "perception"  # placed right but rejected by the visual post-condition: retried
        if cls is None:
            return StepResult(step.step_id, tgt.id, True, None, attempts, attempts - 1, cycles, failures,
                              "; ".join(details))
        failures.append(cls)
        details.append(f"{cls}: engaged={ev.engaged.get(tgt.id)} want={pose} lost={lost} collision={coll:.1f}N")
        if cls == "deformation" or seen_ok:  # seen_ok with a failure: accepted by the visual check, not retried
            break
    return StepResult(step.step_id, tgt.id, False, failures[-1] if failures else "grasp", attempts, attempts - 1,
                      cycles, failures, "; ".join(details))
