"""One plan step in the closed loop: pick -> pre-condition -> skill (every control cycle) -> post-condition -> retry.

Ground truth (:mod:`brickcraft.execution.failures`) decides the step's success and failure class; a perception
object, when given, grounds the step, tracks every cycle and gives the visual post-condition that decides the retry.

The loop hosts the world; what it hands the policy and the perception is the observation contract
(:mod:`brickcraft.execution.context`): a ``StepContext`` and one ``Observation`` per cycle, with the situated manual
of that very frame (``obs.manual``) when perception runs -- one perception pass per frame, shared by the policy.
Privileged parts (the pose pick, a privileged policy such as the scripted expert, oracle perception phases, the
handover carry) get the handle of the run's :class:`~brickcraft.sim.privileged.PrivilegeLog`, which records them.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from brickcraft.execution.context import observe, step_context
from brickcraft.execution.failures import StepEvidence, classify_step, design_poses, is_square
from brickcraft.execution.handover import run_handover
from brickcraft.perception.types import PerceptionError
from brickcraft.sim.interface import Observation, StepContext
from brickcraft.sim.privileged import PrivilegeLog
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


def _views(policy, perception) -> tuple[str, ...]:
    """The views rendered every cycle: the policy's, plus the workspace when perception runs."""
    views = tuple(getattr(policy, "views", ()))
    return views + ("workspace",) if perception is not None and "workspace" not in views else views


def _reset_policy(policy, ctx: StepContext, obs: Observation, log: PrivilegeLog) -> None:
    """``policy.reset(ctx, obs)``; a privileged policy (``privileged = True``) also gets the handle."""
    if getattr(policy, "privileged", False):
        policy.reset(ctx, obs, log.handle(f"policy.{type(policy).__name__}"))
    else:
        policy.reset(ctx, obs)


def _run_policy(world, ctx: StepContext, policy, max_cycles: int, on_cycle: Callable | None, perception,
                log: PrivilegeLog, check: bool = True) -> tuple[int, bool, float]:
    """Run a policy until done; returns (cycles, grasp lost before release, pre-insertion collision force).

    Per cycle: the policy acts on the observation (with the situated manual of that frame when perception runs),
    the world steps, the next observation is rendered and tracked, then ``on_cycle(world, step, obs, action)``
    sees the observation the policy acted on (its own views) and the action.
    """
    cycles, lost, coll = 0, False, 0.0
    if getattr(policy, "handover", "none") == "above":  # privileged setup: carry the brick above its target
        h = run_handover(log.handle("execution.handover"), ctx, float(getattr(policy, "handover_min_m", 0.0)),
                         on_cycle)
        cycles, lost, coll = h.cycles, h.lost, h.collision_n
    world.max_contact_n.clear()
    views = _views(policy, perception)
    own = tuple(getattr(policy, "views", ()))
    pkw = {}
    if perception is not None and getattr(perception, "needs_privileged", False):
        pkw = {"privileged": log.handle("perception.oracle")}
    # the segmentation buffer rides along only where an oracle (a privileged policy, an oracle phase) runs
    seg = bool(pkw) or bool(getattr(policy, "privileged", False))
    obs = observe(world, views, seg)
    if perception is not None:
        obs.manual = perception.before_skill(ctx, obs, check=check, **pkw).manual
    _reset_policy(policy, ctx, obs, log)
    skill_cycles = 0
    while not policy.done and skill_cycles < max_cycles:
        action = policy.act(obs)
        phase = getattr(policy, "phase", "")
        if phase in ("lift", "above", "aligned"):
            coll = max([coll, *world.max_contact_n.values()])
        world.max_contact_n.clear()
        world.step(action)
        skill_cycles += 1
        if world.held is None and phase not in ("release", "retreat") and action.gripper >= 0.5:
            lost = True
        seen = obs
        obs = observe(world, views, seg)
        if perception is not None:
            obs.manual = perception.on_cycle(obs, action, **pkw)
        if on_cycle is not None:
            if len(own) != len(seen.frames):  # the hook sees the policy's own views, as the policy asked
                seen = Observation({k: v for k, v in seen.frames.items() if k in own}, seen.proprio, seen.t,
                                   seen.commanded, seen.manual)
            on_cycle(world, ctx.step, seen, action)
    return cycles + skill_cycles, lost, coll


def _pick_attempt(world, tgt, cfg: ExecConfig, rng: np.random.Generator, log: PrivilegeLog) -> tuple[int, str | None]:
    """Pick the target from wherever it lies; returns (cycles, failure detail or None when held).

    A failed pick puts a held brick down; a brick out of the workspace or lying where a top grasp cannot take it
    is discarded, so the feeder supplies a fresh one for the next attempt.
    """
    body = world.bodies[tgt.id]
    if world.held is not None:
        world.release_grasp()
    res = pick(log.handle("pick.pose"), tgt.id, cfg.pick, rng)  # the pose pick is an oracle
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
             on_cycle: Callable | None = None, start_held: bool = False, perception=None,
             privilege: PrivilegeLog | None = None, verify: bool = True) -> StepResult:
    """Pick the step's brick (unless ``start_held``), run the assembly policy, check ground truth, retry.

    ``perception`` (optional, e.g. :class:`brickcraft.perception.pipeline.PerceptionPipeline`): its
    ``before_skill(ctx, obs)`` grounds the step and checks the pre-condition (raising ``PerceptionError``),
    its ``on_cycle(obs, action)`` tracks every control cycle and gives the frame's situated manual (the policy
    reads it as ``obs.manual``), and its ``after_skill(ctx, obs, truth_failure) -> bool`` (the visual
    post-condition) decides the retry; ground truth still gives the step's success and failure class.
    ``verify=False``: perception grounds and tracks only (no pre- or post-condition; single-step trials).
    ``privilege``: the run's log of privileged parts (a fresh one when None).

    On a failed post-condition the brick is picked again from wherever it lies (lifting it off a wrong pose
    breaks its lock) and the policy runs again, up to ``cfg.retries`` times. A disturbed earlier brick
    (``deformation``) ends the step at once.
    """
    cfg = cfg or ExecConfig()
    rng = rng or np.random.default_rng(0)
    log = privilege if privilege is not None else PrivilegeLog(world)
    ctx = step_context(world, step)
    tgt = step.tgt
    pose = target_pose(step)
    expected = design_poses(step.before)
    squares = frozenset(b.id for b in step.before if is_square(b))
    failures: list[str] = []
    details: list[str] = []
    cycles = 0
    attempts = 0
    for attempt in range(cfg.retries + 1):
        attempts += 1
        if tgt.id not in world.bodies:
            world.spawn_at_feeder(tgt, dpos_m=rng.uniform(-0.003, 0.003, 2), dyaw_rad=rng.uniform(-0.05, 0.05))
        if not (start_held and attempt == 0) and world.held != world.bodies[tgt.id]:
            c, why = _pick_attempt(world, tgt, cfg, rng, log)
            cycles += c
            if why is not None:
                failures.append("grasp")
                details.append(why)
                continue
        perception_failed = lost = False
        coll = 0.0
        try:
            c, lost, coll = _run_policy(world, ctx, policy, cfg.max_cycles, on_cycle, perception, log, verify)
            cycles += c
        except PerceptionError as exc:
            perception_failed = True
            details.append(f"perception: {exc}")
        world.settle(cfg.settle_cycles)
        cycles += cfg.settle_cycles
        ev = StepEvidence(world.engaged(), expected, tgt.id, pose, is_square(tgt), squares, lost, coll,
                          perception_failed)
        cls = classify_step(ev, cfg.collision_threshold_n)
        seen_ok = None
        if perception is not None and verify and not perception_failed:
            pkw = {"privileged": log.handle("perception.oracle")} if getattr(perception, "needs_privileged", False) \
                else {}
            seen_ok = perception.after_skill(ctx, observe(world, ("workspace",), bool(pkw)), cls, **pkw)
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
