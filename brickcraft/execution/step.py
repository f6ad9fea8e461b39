"""One plan step in the closed loop: pick -> pre-condition -> skill (every control cycle) -> post-condition -> retry.

Ground truth (:mod:`brickcraft.execution.failures`) decides the step's success and failure class; a perception
object, when given, grounds the step, tracks every cycle and gives the visual post-condition that decides the retry.

The loop hosts the world; what it hands the policy and the perception is the observation contract
(:mod:`brickcraft.execution.context`): a ``StepContext`` and one ``Observation`` per cycle, with the situated manual
of that very frame (``obs.manual``) when perception runs -- one perception pass per frame, shared by the policy.
Privileged parts (the pose pick, a privileged policy such as the scripted expert, oracle perception phases, the
handover carry) get the handle of the run's :class:`~brickcraft.sim.privileged.PrivilegeLog`, which records them.

The step is a small state machine (:class:`StepRun`) advanced by one function per phase: :func:`begin_attempt`
(spawn + pick), :func:`begin_skill` (handover, grounding, policy reset), per control cycle :func:`policy_act`,
:func:`world_act` and :func:`track`, then :func:`end_attempt` (settle, ground truth, visual post-condition,
retry or not). :func:`run_step` chains them in plain Python; the node recipe (``recipes/castle.yaml``) calls the
very same functions from its loop nodes (:mod:`brickcraft.execution.stages`), so both give the same results.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Callable

import numpy as np

from brickcraft.execution.context import observe, step_context
from brickcraft.execution.failures import StepEvidence, classify_step, design_poses, is_square
from brickcraft.execution.handover import run_handover, run_staging_carry
from brickcraft.execution.picking import PickRecord, clear_leftover, grasp_across, pick_from_area, pick_mode
from brickcraft.perception.types import PerceptionError
from brickcraft.sim.interface import Action, Observation, StepContext
from brickcraft.sim.pick_area import PickAreaConfig
from brickcraft.sim.privileged import PrivilegeLog
from brickcraft.skills.pick import PickConfig, pick

__all__ = ["ExecConfig", "PerceptionError", "StepResult", "StepRun", "begin_attempt", "begin_skill", "end_attempt",
           "policy_act", "run_step", "run_step_run", "start_step", "target_pose", "track", "world_act"]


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
    #: one ``(placed, accepted)`` per visual post-condition: ground truth's verdict beside the pixels' verdict
    #: (false accept: accepted and not placed; false reject: placed and not accepted)
    checks: list[tuple[bool, bool]] = field(default_factory=list)
    #: one record per pick attempt (mode, outcome, failure class, localization times)
    picks: list[PickRecord] = field(default_factory=list)


@dataclass
class ExecConfig:
    """Runner parameters.

    ``pick``: a :class:`PickConfig` (the pose pick: from the feeder, or the oracle in a pick area) or a
    :class:`~brickcraft.skills.pixel_pick.PixelPickConfig` (the pick from pixels; needs the pick area).
    ``pick_area``: lay the plan's bricks out in a pick area at the episode's start (None: the feeder).
    """

    max_cycles: int = 200
    retries: int = 2
    settle_cycles: int = 2
    collision_threshold_n: float = 8.0
    stop_on_failure: bool = True
    pick: PickConfig = field(default_factory=PickConfig)
    pick_area: PickAreaConfig | None = None


def target_pose(step):
    """Designated grid pose of a step's target (design frame): tau from the reference's design pose."""
    if step.ref is not None and step.tau is not None:
        return step.tau.apply(step.ref)
    return tuple(step.tgt.pos), step.tgt.rot


@dataclass
class SkillRun:
    """The live state of one attempt's skill run (handover + control cycles)."""

    views: tuple[str, ...] = ()
    own: tuple[str, ...] = ()
    pkw: dict[str, Any] = field(default_factory=dict)
    seg: bool = False
    obs: Observation | None = None
    action: Action | None = None
    seen: Observation | None = None
    phase: str = ""
    cycles: int = 0  # handover + skill cycles (counted into the step only when perception did not fail)
    skill_cycles: int = 0
    lost: bool = False
    coll: float = 0.0
    perception_failed: bool = False


@dataclass
class StepRun:
    """The live state of one plan step across its attempts (a handle on the world: never cached or copied).

    ``result`` is set once the step is over (success, attempts used up, or a failure that is not retried);
    ``skill`` is the current attempt's skill run (None when the attempt's pick failed).
    """

    world: Any
    step: Any
    policy: Any
    cfg: ExecConfig
    rng: np.random.Generator
    log: PrivilegeLog
    ctx: StepContext
    pose: Any
    expected: Any
    squares: frozenset
    on_cycle: Callable | None = None
    perception: Any = None
    start_held: bool = False
    verify: bool = True
    handover: bool = True
    failures: list[str] = field(default_factory=list)
    details: list[str] = field(default_factory=list)
    checks: list[tuple[bool, bool]] = field(default_factory=list)
    picks: list[PickRecord] = field(default_factory=list)
    cycles: int = 0
    attempts: int = 0
    skill: SkillRun | None = None
    result: StepResult | None = None

    @property
    def cycling(self) -> bool:
        """True while the current attempt's skill runs control cycles (not done, under ``max_cycles``)."""
        s = self.skill
        return (s is not None and not s.perception_failed and not self.policy.done
                and s.skill_cycles < self.cfg.max_cycles)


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


def _pick_attempt(run: StepRun) -> tuple[int, str | None, str]:
    """Pick the target (see :mod:`brickcraft.execution.picking`); returns (cycles, failure detail or None when
    held, failure class).

    From the feeder: a failed pick puts a held brick down; a brick out of the workspace or lying where a top grasp
    cannot take it is discarded, so the feeder supplies a fresh one for the next attempt. From the pick area: a
    brick left by a failed attempt is cleared first, then a fresh one is picked.
    """
    world, tgt, cfg = run.world, run.step.tgt, run.cfg
    if world.held is not None:
        world.release_grasp()
    if pick_mode(world, cfg.pick) != "feeder":  # raises when the pick and the scene do not fit
        note = clear_leftover(world, tgt)
        if note:
            run.details.append(note)
        cycles, why, cls, rec = pick_from_area(world, tgt, cfg.pick, run.ctx.calibration, run.log,
                                               getattr(run.step, "grasp_axis", None))
        run.picks.append(rec)
        return cycles, why, cls
    res = pick(run.log.handle("pick.pose"), tgt.id, cfg.pick, run.rng,  # the pose pick is an oracle
               across=grasp_across(tgt, getattr(run.step, "grasp_axis", None)))
    run.picks.append(PickRecord("feeder", res.ok, None if res.ok else "grasp", res.reason))
    if res.ok:
        return res.cycles, None, ""
    if res.discard:  # the feeder supplies a fresh brick next attempt (a simulator operation, like the feeder)
        world.remove_brick(tgt.id)
    return res.cycles, f"pick: {res.reason}", "grasp"


def start_step(world, step, policy, cfg: ExecConfig | None = None, rng: np.random.Generator | None = None,
               on_cycle: Callable | None = None, start_held: bool = False, perception=None,
               privilege: PrivilegeLog | None = None, verify: bool = True, handover: bool = True) -> StepRun:
    """The state of ``step`` before its first attempt (arguments as :func:`run_step`)."""
    cfg = cfg or ExecConfig()
    return StepRun(world, step, policy, cfg, rng or np.random.default_rng(0),
                   privilege if privilege is not None else PrivilegeLog(world), step_context(world, step),
                   target_pose(step), design_poses(step.before),
                   frozenset(b.id for b in step.before if is_square(b)), on_cycle, perception, start_held, verify,
                   handover)


def _finish(run: StepRun, success: bool) -> None:
    failure = None if success else (run.failures[-1] if run.failures else "grasp")
    run.result = StepResult(run.step.step_id, run.step.tgt.id, success, failure, run.attempts, run.attempts - 1,
                            run.cycles, run.failures, "; ".join(run.details), list(run.checks), list(run.picks))


def begin_attempt(run: StepRun) -> bool:
    """Start the next attempt: a fresh brick at the feeder when it is gone, then the pick (unless held).

    Returns True when the brick is held; a failed pick is recorded (and ends the step when it was the last
    attempt), and the attempt runs no skill.
    """
    world, tgt = run.world, run.step.tgt
    run.skill = None
    run.attempts += 1
    feeder = getattr(world, "pick_area", None) is None
    if feeder and tgt.id not in world.bodies:
        world.spawn_at_feeder(tgt, dpos_m=run.rng.uniform(-0.003, 0.003, 2), dyaw_rad=run.rng.uniform(-0.05, 0.05))
    held = tgt.id in world.bodies and world.held == world.bodies[tgt.id]
    if not (run.start_held and run.attempts == 1) and not held:
        c, why, cls = _pick_attempt(run)
        run.cycles += c
        if why is not None:
            run.failures.append(cls)
            run.details.append(why)
            if run.attempts > run.cfg.retries:
                _finish(run, False)
            return False
    return True


def _perception_failed(run: StepRun, exc: PerceptionError) -> None:
    run.skill.perception_failed = True
    run.details.append(f"perception: {exc}")


def begin_skill(run: StepRun) -> None:
    """Before the skill's first cycle: the handover carry (privileged), then the first observation, grounded by
    the perception (pre-condition; ``PerceptionError`` marks the attempt failed), and the policy's reset.
    ``handover: staging`` carries it to a staging pose instead (not privileged). ``run.handover`` False (the
    staging start of a single-step trial): no carry, whatever the policy asks."""
    world, policy, perception, log = run.world, run.policy, run.perception, run.log
    s = run.skill = SkillRun()
    asked = getattr(policy, "handover", "none")
    if run.handover and asked == "above":  # privileged setup: carry the brick above its target
        h = run_handover(log.handle("execution.handover"), run.ctx, float(getattr(policy, "handover_min_m", 0.0)),
                         run.on_cycle)
        s.cycles, s.lost, s.coll = h.cycles, h.lost, h.collision_n
    elif run.handover and asked == "staging":  # issue #15: to a staging pose drawn independently of the target
        h = run_staging_carry(world, run.ctx, int(run.rng.integers(2**31)), on_cycle=run.on_cycle)
        s.cycles, s.lost, s.coll = h.cycles, h.lost, h.collision_n
    world.max_contact_n.clear()
    s.views = _views(policy, perception)
    s.own = tuple(getattr(policy, "views", ()))
    if perception is not None and getattr(perception, "needs_privileged", False):
        s.pkw = {"privileged": log.handle("perception.oracle")}
    # the segmentation buffer rides along only where an oracle (a privileged policy, an oracle phase) runs
    s.seg = bool(s.pkw) or bool(getattr(policy, "privileged", False))
    s.obs = observe(world, s.views, s.seg)
    try:
        if perception is not None:
            s.obs.manual = perception.before_skill(run.ctx, s.obs, check=run.verify, **s.pkw).manual
        _reset_policy(policy, run.ctx, s.obs, log)
    except PerceptionError as exc:
        _perception_failed(run, exc)


def policy_act(run: StepRun) -> Action | None:
    """The policy's action on this cycle's observation (with the frame's situated manual); None when the policy
    finds no situated manual (``PerceptionError``: the attempt's perception failed, the cycle ends here)."""
    s = run.skill
    try:
        s.action = run.policy.act(s.obs)
    except PerceptionError as exc:
        _perception_failed(run, exc)
        return None
    s.phase = getattr(run.policy, "phase", "")
    return s.action


def world_act(run: StepRun) -> None:
    """Step the world with the cycle's action (collision force before insertion, grasp loss) and observe."""
    world, s = run.world, run.skill
    if s.perception_failed:
        return
    if s.phase in ("lift", "above", "aligned"):
        s.coll = max([s.coll, *world.max_contact_n.values()])
    world.max_contact_n.clear()
    world.step(s.action)
    s.skill_cycles += 1
    if world.held is None and s.phase not in ("release", "retreat") and s.action.gripper >= 0.5:
        s.lost = True
    s.seen = s.obs
    s.obs = observe(world, s.views, s.seg)


def track(run: StepRun) -> None:
    """Track and overlay the new frame (its situated manual for the next cycle's policy), then the cycle hook
    ``on_cycle(world, step, obs, action)`` with the observation the policy acted on (its own views)."""
    s = run.skill
    if s.perception_failed:
        return
    try:
        if run.perception is not None:
            s.obs.manual = run.perception.on_cycle(s.obs, s.action, **s.pkw)
    except PerceptionError as exc:
        _perception_failed(run, exc)
        return
    if run.on_cycle is not None:
        seen = s.seen
        if len(s.own) != len(seen.frames):  # the hook sees the policy's own views, as the policy asked
            seen = Observation({k: v for k, v in seen.frames.items() if k in s.own}, seen.proprio, seen.t,
                               seen.commanded, seen.manual)
        run.on_cycle(run.world, run.step, seen, s.action)


def end_attempt(run: StepRun) -> bool:
    """After the skill: settle, classify by ground truth, the visual post-condition; True when the step is over.

    On a failed post-condition the step is tried again (the next :func:`begin_attempt` picks the brick from
    wherever it lies); a disturbed earlier brick (``deformation``) or a failure the visual check accepted ends it.
    """
    world, s, cfg, perception = run.world, run.skill, run.cfg, run.perception
    if s is None:  # the pick failed: nothing to check
        return run.result is not None
    lost, coll = False, 0.0  # a failed perception voids the attempt's cycle counts and readings
    if not s.perception_failed:
        run.cycles += s.cycles + s.skill_cycles
        lost, coll = s.lost, s.coll
    world.settle(cfg.settle_cycles)
    run.cycles += cfg.settle_cycles
    tgt = run.step.tgt
    ev = StepEvidence(world.engaged(), run.expected, tgt.id, run.pose, is_square(tgt), run.squares, lost, coll,
                      s.perception_failed)
    cls = classify_step(ev, cfg.collision_threshold_n)
    seen_ok = None
    if perception is not None and run.verify and not s.perception_failed:
        pkw = {"privileged": run.log.handle("perception.oracle")} if getattr(perception, "needs_privileged", False) \
            else {}
        seen_ok = perception.after_skill(run.ctx, observe(world, ("workspace",), bool(pkw)), cls, **pkw)
        run.checks.append((cls is None, bool(seen_ok)))  # ground truth only judges the check, never feeds it
    if cls is None and seen_ok is False:
        cls = "perception"  # placed right but rejected by the visual post-condition: retried
    if cls is None:
        _finish(run, True)
        return True
    run.failures.append(cls)
    run.details.append(f"{cls}: engaged={ev.engaged.get(tgt.id)} want={run.pose} lost={lost} "
                       f"collision={coll:.1f}N")
    if cls == "deformation" or seen_ok or run.attempts > cfg.retries:  # seen_ok: accepted by the visual check
        _finish(run, False)
        return True
    return False


def run_step(world, step, policy, cfg: ExecConfig | None = None, rng: np.random.Generator | None = None,
             on_cycle: Callable | None = None, start_held: bool = False, perception=None,
             privilege: PrivilegeLog | None = None, verify: bool = True, handover: bool = True) -> StepResult:
    """Pick the step's brick (unless ``start_held``), run the assembly policy, check ground truth, retry.

    ``perception`` (optional, e.g. :class:`brickcraft.perception.pipeline.PerceptionPipeline`): its
    ``before_skill(ctx, obs)`` grounds the step and checks the pre-condition (raising ``PerceptionError``),
    its ``on_cycle(obs, action)`` tracks every control cycle and gives the frame's situated manual (the policy
    reads it as ``obs.manual``), and its ``after_skill(ctx, obs, truth_failure) -> bool`` (the visual
    post-condition) decides the retry; ground truth still gives the step's success and failure class.
    ``verify=False``: perception grounds and tracks only (no pre- or post-condition; single-step trials).
    ``privilege``: the run's log of privileged parts (a fresh one when None).
    ``handover=False``: never the privileged handover carry (a start that must tell nothing about the target).

    On a failed post-condition the brick is picked again from wherever it lies (lifting it off a wrong pose
    breaks its lock) and the policy runs again, up to ``cfg.retries`` times. A disturbed earlier brick
    (``deformation``) ends the step at once.
    """
    return run_step_run(start_step(world, step, policy, cfg, rng, on_cycle, start_held, perception, privilege,
                                   verify, handover))


def run_step_run(run: StepRun) -> StepResult:
    """Run a started step (:func:`start_step`) through its attempts to its result."""
    while run.result is None:
        if begin_attempt(run):
            begin_skill(run)
            while run.cycling:
                policy_act(run)
                world_act(run)
                track(run)
        end_attempt(run)
    return run.result
