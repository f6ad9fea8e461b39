"""Domain episode runners: one plan step, a whole plan, single-step skill trials (ground-truth outcomes)."""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

from brickcraft.evaluation.failures import StepEvidence, classify_step, correct_count, failure_counts
from brickcraft.sim.geometry import brick_pose_m, quat_yaw_rad
from brickcraft.skills.pick import PickConfig, grasp_yaw, pick


class PerceptionError(RuntimeError):
    """Raised by a policy / grounding stage when perception fails (classified as ``perception``)."""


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

    def metrics(self) -> dict[str, float]:
        out = {"completion_rate": self.completion_rate, "bricks_placed": self.bricks_placed,
               "bricks_total": self.bricks_total, "retries": self.retries, "cycles": self.cycles,
               "wall_s": self.wall_s}
        out.update({f"failures/{k}": v for k, v in self.failures.items()})
        return out


@dataclass
class ExecConfig:
    """Runner parameters."""

    max_cycles: int = 200
    retries: int = 2
    settle_cycles: int = 2
    collision_threshold_n: float = 8.0
    stop_on_failure: bool = True
    pick: PickConfig = field(default_factory=PickConfig)


def _square(b) -> bool:
    return b.type.length == b.type.width


def _design_poses(bricks) -> dict:
    return {b.id: (tuple(b.pos), b.rot) for b in bricks}


def target_pose(step, world):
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


def run_step(world, step, policy, cfg: ExecConfig | None = None, rng: np.random.Generator | None = None,
             on_cycle: Callable | None = None, start_held: bool = False, perception=None) -> StepResult:
    """Pick the step's brick (unless ``start_held``), run the assembly policy, check ground truth, retry.

    ``perception`` (optional, e.g. :class:`brickcraft.perception.pipeline.PerceptionPipeline`): its
    ``before_skill(world, step)`` grounds the step and checks the pre-condition (raising ``PerceptionError``),
    its ``on_cycle`` hook tracks every control cycle (called before ``on_cycle``), and its ``after_skill(world, step, truth_failure) -> bool`` (the visual post-condition) decides the retry;
    ground truth still gives the step's success and failure class.

    On a failed post-condition the brick is picked again from wherever it lies (lifting it off a wrong pose
    breaks its lock) and the policy runs again, up to ``cfg.retries`` times. A disturbed earlier brick
    (``deformation``) ends the step at once.
    """
    cfg = cfg or ExecConfig()
    rng = rng or np.random.default_rng(0)
    tgt = step.tgt
    pose = target_pose(step, world)
    expected = _design_poses(step.before)
    squares = frozenset(b.id for b in step.before if _square(b))
    failures: list[str] = []
    details: list[str] = []
    cycles = 0
    attempts = 0
    for attempt in range(cfg.retries + 1):
        attempts += 1
        body = world.bodies.get(tgt.id)
        if body is None:
            world.spawn_at_feeder(tgt, dpos_m=rng.uniform(-0.003, 0.003, 2), dyaw_rad=rng.uniform(-0.05, 0.05))
            body = world.bodies[tgt.id]
        perception_failed = lost = False
        coll = 0.0
        if not (start_held and attempt == 0) and world.held != body:
            if world.held is not None:
                world.release_grasp()
            res = pick(world, tgt.id, cfg.pick, rng)
            cycles += res.cycles
            if not res.ok:
                failures.append("grasp")
                details.append(f"pick: {res.reason}")
                if world.held == body:
                    world.release_grasp("pick failed")  # a skewed grasp is put down, not assembled
                pos, _ = world.brick_pose(tgt.id)
                if (np.hypot(pos[0], pos[1]) > cfg.pick.reach_max_m or pos[2] < -0.05 or "visible" in res.reason
                        or "upright" in res.reason):
                    # out of the workspace or lying where a top grasp cannot take it: discarded, and the
                    # feeder supplies a fresh one
                    world.remove_brick(tgt.id)
                continue
        try:
            if perception is not None:
                perception.before_skill(world, step)
            c, lost, coll = _run_policy(world, step, policy, cfg.max_cycles, on_cycle if perception is None
                                        else _then(perception.on_cycle, on_cycle))
            cycles += c
        except PerceptionError as exc:
            perception_failed = True
            details.append(f"perception: {exc}")
        world.settle(cfg.settle_cycles)
        cycles += cfg.settle_cycles
        ev = StepEvidence(world.engaged(), expected, tgt.id, pose, _square(tgt), squares, lost, coll,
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


def execute_plan(world, plan, policy, cfg: ExecConfig | None = None, seed: int = 0,
                 on_cycle: Callable | None = None, on_step: Callable | None = None,
                 perception=None) -> EpisodeResult:
    """Execute a plan: the first brick placed by hand, then pick -> assembly skill -> check -> next.

    Completion rate = the largest count of bricks engaged at their designed pose at any step boundary / total.
    """
    cfg = cfg or ExecConfig()
    rng = np.random.default_rng(seed)
    t0 = time.perf_counter()
    design = _design_poses(plan.structure)
    squares = [b.id for b in plan.structure if _square(b)]
    first = plan.steps[0]
    if first.tgt.id not in world.bodies:
        world.add_brick(first.tgt, locked=True)
    results = [StepResult(first.step_id, first.tgt.id, True, None, 1, 0, 0)]
    best = correct_count(world.engaged(), design, squares)
    for step in plan.steps[1:]:
        r = run_step(world, step, policy, cfg, rng, on_cycle, perception=perception)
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
                         time.perf_counter() - t0, plan.structure.name, int(seed))


def hold_in_hand(world, brick, height_m: float = 0.06) -> None:
    """Setup: the arm above the target's designed pose with ``brick`` grasped (single-step trials)."""
    centre, quat = brick_pose_m(brick, world.offset)
    yaw = grasp_yaw(quat_yaw_rad(quat), brick.type.length, brick.type.width)
    top = world.p.getAABB(world.plate, physicsClientId=world.cid)[1][2]
    for b in world.interlock.engaged():
        top = max(top, world.p.getAABB(b, physicsClientId=world.cid)[1][2])
    ee = np.array([centre[0], centre[1], top + height_m + brick.type.height_m / 2])
    world.teleport_ee(ee, yaw, gripper=1.0)
    ee_pos, _ = world.robot.ee_pose()
    grasp_z = PickConfig().grasp_z_offset_m
    world.add_brick(brick, locked=False, pos_m=ee_pos - np.array([0, 0, grasp_z]),
                    quat_xyzw=world.p.getQuaternionFromEuler([0, 0, yaw]))
    world.attach(brick.id)


@dataclass
class SkillTrialResult:
    """One single-step trial."""

    name: str
    skill: str
    split: str
    seed: int
    success: bool
    failure: str | None
    cycles: int


def run_skill_trial(world, step, policy, cfg: ExecConfig | None = None, seed: int = 0, name: str = "",
                    skill: str = "", split: str = "seen", on_cycle: Callable | None = None) -> SkillTrialResult:
    """A single-step trial: ``step.before`` built by hand, the target already held above, one policy run."""
    cfg = cfg or ExecConfig(retries=0)
    for b in step.before:
        if b.id not in world.bodies:
            world.add_brick(b, locked=True)
    hold_in_hand(world, step.tgt)
    world.settle(1)
    r = run_step(world, step, policy, cfg, np.random.default_rng(seed), on_cycle, start_held=True)
    from brickcraft.bricks.tau import skill_name

    return SkillTrialResult(name, skill or (skill_name(step.tau) if step.tau else "first"), split, seed, r.success,
                            r.failure, r.cycles)
