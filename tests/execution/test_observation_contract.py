"""The observation contract: what the loop hands a policy and a perception stage, and the privilege log."""

from __future__ import annotations

import numpy as np
import pytest

from brickcraft.bricks.model import Brick
from brickcraft.execution.cases import SkillCase
from brickcraft.execution.step import ExecConfig, run_step
from brickcraft.execution.trial import hold_in_hand
from brickcraft.sim.build import build_world
from brickcraft.sim.interface import Action, Observation, StepContext
from brickcraft.sim.privileged import Privileged, PrivilegeLog
from brickcraft.sim.trial import make_trial
from execution_helpers import row


class _Manual:
    def __init__(self, t: int) -> None:
        self.t = t
        self.rgb = np.zeros((4, 4, 3), np.uint8)


class _PixelPerception:
    """A perception stub with no oracle phase: grounds and tracks by returning a manual per frame."""

    needs_privileged = False

    def __init__(self) -> None:
        self.calls: list[tuple] = []

    def before_skill(self, ctx, obs, privileged=None, check=True):
        self.calls.append(("before", type(ctx), type(obs), privileged, check))
        return type("Seen", (), {"manual": _Manual(obs.t)})()

    def on_cycle(self, obs, action=None, privileged=None):
        self.calls.append(("cycle", obs.t, privileged))
        return _Manual(obs.t)

    def after_skill(self, ctx, obs, truth_failure=None, privileged=None):
        self.calls.append(("after", privileged))
        return True


class _HoldStill:
    """A non-privileged policy: holds the commanded pose for three cycles, keeping what it was given."""

    views = ("workspace",)
    privileged = False

    def __init__(self) -> None:
        self.reset_args: tuple = ()
        self.manual_t: list[int] = []
        self.n = 0

    @property
    def done(self) -> bool:
        return self.n >= 3

    def reset(self, *args) -> None:
        self.reset_args, self.n = args, 0

    def act(self, obs: Observation) -> Action:
        assert obs.manual is not None and obs.manual.t == obs.t  # the manual of this very frame
        self.manual_t.append(obs.t)
        self.n += 1
        pos, yaw = obs.commanded
        return Action(np.asarray(pos).copy(), float(yaw), 1.0)


class _Oracle(_HoldStill):
    privileged = True


def _held_world():
    case = SkillCase("test/stack", "stack", "seen", row([(0, 0, 0), (2, 0, 0)]), "b1",
                     Brick.make("t", "duplo_2x2", (2, 0, 1)))
    step = case.plan_step()
    world = build_world(make_trial(step.after, 4))
    for b in step.before:
        world.add_brick(b, locked=True)
    setup = PrivilegeLog(world)
    hold_in_hand(setup.handle("execution.hold_in_hand"), step.tgt)
    world.settle(1)
    assert setup.privileged == 1  # the held start is a privileged setup
    return world, step


def test_an_all_pixel_step_is_not_privileged_and_sees_no_world():
    world, step = _held_world()
    try:
        policy, perception, log = _HoldStill(), _PixelPerception(), PrivilegeLog(world)
        run_step(world, step, policy, ExecConfig(retries=0), np.random.default_rng(0), start_held=True,
                 perception=perception, privilege=log)
        assert log.privileged == 0 and log.metrics() == {"privileged": 0} and not log.used
        ctx, obs = policy.reset_args  # reset(ctx, obs): no world, no handle
        assert isinstance(ctx, StepContext) and isinstance(obs, Observation) and ctx.step is step
        assert ctx.layer == 1 and ctx.calibration.control_hz == world.cfg.control_hz
        assert obs.manual is not None and obs.commanded is not None
        assert obs.frames["workspace"].seg is None  # no oracle in this loop: no segmentation buffer
        kinds = [c[0] for c in perception.calls]
        assert kinds == ["before"] + ["cycle"] * 3 + ["after"] and perception.calls[0][4] is True
        handles = [c[3] if c[0] == "before" else c[-1] for c in perception.calls]
        assert handles == [None] * 5  # no oracle phase: no privileged handle
        assert len(policy.manual_t) == 3 and len(set(policy.manual_t)) == 3
    finally:
        world.close()


def test_a_privileged_policy_gets_the_handle_and_marks_the_run():
    world, step = _held_world()
    try:
        policy, log = _Oracle(), PrivilegeLog(world)
        run_step(world, step, policy, ExecConfig(retries=0), np.random.default_rng(0), start_held=True,
                 perception=_PixelPerception(), privilege=log)
        _, _, priv = policy.reset_args
        assert isinstance(priv, Privileged) and priv.world is world
        assert policy.reset_args[1].frames["workspace"].seg is not None  # an oracle may read the buffer
        assert log.privileged == 1 and log.used == {"policy._Oracle"}
    finally:
        world.close()


def test_the_handle_comes_only_from_the_log_which_records_the_taker():
    empty = PrivilegeLog()
    assert empty.privileged == 0
    with pytest.raises(RuntimeError, match="no world"):
        empty.handle("pick.pose")
    empty.merge(["perception.oracle"])
    assert empty.metrics() == {"privileged": 1}
