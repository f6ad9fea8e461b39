"""Rules of the gripper and the skill's end: grasp-loss abort, release latch, hold until contact, termination."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from brickcraft.sim.interface import Action
from brickcraft.skills.controller.base import ControllerState, Rule, RuleContext, SignalsConfig
from brickcraft.skills.proprio import ProprioView


@dataclass
class GraspLossConfig:
    """``policy.rules.grasp_loss``.

    Attributes:
        enabled: apply the rule.
        opening_m: how far the finger opening may fall below its value at the first learned cycle (m).
    """

    enabled: bool = True
    opening_m: float = 0.005

    def __post_init__(self) -> None:
        if self.enabled and self.opening_m <= 0:
            raise ValueError(f"rules.grasp_loss.opening_m must be > 0, got {self.opening_m}")


class GraspLoss(Rule):
    """Grasp-loss abort: the fingers closed past the held brick's width, so the brick slipped out.

    Runs before the network (``preempt``): once the finger opening has fallen more than ``opening_m`` below its
    value at the skill's first learned cycle while nothing was released, the skill ends (``phase`` ``lost``) with
    the gripper opened and the arm holding its pose. Without it the empty hand keeps descending into the
    structure (hundreds of newtons); the runner's post-condition then retries with a fresh pick. Reads:
    ``proprio.gripper_opening_m``, ``proprio.ee_pos_m`` (the pose it holds).
    """

    name = "grasp_loss"

    def __init__(self, cfg: GraspLossConfig) -> None:
        super().__init__()
        self.cfg = cfg
        self.opening0: float | None = None

    def reset(self, ctx: RuleContext) -> None:
        super().reset(ctx)
        self.opening0 = None

    def preempt(self, p: ProprioView, state: ControllerState) -> Action | None:
        if state.released:
            return None
        opening = float(p.gripper_opening_m)
        if self.opening0 is None:  # the first learned cycle: the held brick's width
            self.opening0 = opening
            return None
        if opening < self.opening0 - self.cfg.opening_m:
            state.done, state.phase, state.aborted = True, "lost", True
            self.count += 1
            return Action(np.asarray(p.ee_pos_m, dtype=float).copy(), state.yaw_cmd, 0.0)
        return None


@dataclass
class ReleaseLatchConfig:
    """``policy.rules.release_latch``.

    Attributes:
        enabled: apply the rule.
        below: after contact, a commanded gripper below this is the release.
    """

    enabled: bool = True
    below: float = 0.9

    def __post_init__(self) -> None:
        if self.enabled and not 0.0 < self.below < 1.0:
            raise ValueError(f"rules.release_latch.below must be in (0, 1), got {self.below}")


class ReleaseLatch(Rule):
    """Release hysteresis: after contact a gripper vote below ``below`` is the release, and it stays open.

    The demonstrations' gripper is binary, so the sample median near the release sits at 0.50-0.64 for a few
    cycles: without the latch the world still reads that as closed while the network already lifts (pulling a
    clicked-in brick and the structure under it apart), or the hand re-closes on the brick. Before contact
    ``signals.open_below`` alone decides. Reads: ``ControllerState.touched`` (wrist force z and the commanded
    gripper, kept by the controller), the commanded gripper; changes ``action.gripper``.
    """

    name = "release_latch"

    def __init__(self, cfg: ReleaseLatchConfig) -> None:
        super().__init__()
        self.cfg = cfg

    def apply(self, action: Action, p: ProprioView, state: ControllerState) -> None:
        if state.released:
            action.gripper = 0.0
            return
        if state.touched and action.gripper < self.cfg.below:
            action.gripper = 0.0
            self.count += 1


@dataclass
class HoldUntilContactConfig:
    """``policy.rules.hold_until_contact``.

    Attributes:
        enabled: apply the rule.
    """

    enabled: bool = True


class HoldUntilContact(Rule):
    """No release before contact: a command to open while the held brick has touched nothing is held closed.

    A release in free air drops the brick; the demonstrations only ever open after the press (on layouts they
    never showed the network crept down and let go 17 mm above the studs). Reads: ``ControllerState.touched``,
    the commanded gripper (open per ``signals.open_below``); changes ``action.gripper``.
    """

    name = "hold_until_contact"

    def __init__(self, cfg: HoldUntilContactConfig, signals: SignalsConfig) -> None:
        super().__init__()
        self.cfg = cfg
        self.signals = signals

    def apply(self, action: Action, p: ProprioView, state: ControllerState) -> None:
        if state.released or state.touched:
            return
        if action.gripper < self.signals.open_below:
            action.gripper = 1.0
            self.count += 1


@dataclass
class TerminationConfig:
    """``policy.rules.termination``.

    Attributes:
        retreat_m: rise above the release height that ends the skill (the expert's own retreat: the pixel
            post-condition then sees the placed brick without the hand over it).
        retreat_cycles: cycles after the release that end the skill even without that rise.
        max_cycles: learned cycles after which the skill ends regardless (the handover carry is extra; the
            runner's own ``max_cycles`` also applies).
    """

    retreat_m: float = 0.06
    retreat_cycles: int = 20
    max_cycles: int = 150

    def __post_init__(self) -> None:
        if self.max_cycles < 1 or self.retreat_cycles < 0 or self.retreat_m < 0:
            raise ValueError(f"rules.termination: max_cycles must be >= 1, retreat_cycles and retreat_m >= 0, got "
                             f"{self.max_cycles} / {self.retreat_cycles} / {self.retreat_m}")


class Termination(Rule):
    """The phase and the end of the skill (always the last rule; it cannot be switched off).

    The first command to open (below ``signals.open_below``, as the rules before left it) is the release; the
    skill is done once the EE has risen ``retreat_m`` above its height at the release, or ``retreat_cycles``
    cycles after it, and in any case after ``max_cycles`` learned cycles. ``phase``: ``approach`` -> ``press``
    (wrist force z >= ``signals.press_force_n`` while closed) -> ``release`` -> ``retreat``. Reads:
    ``proprio.ee_pos_m`` (z), ``proprio.wrist_force_n`` (z), the commanded gripper; sets the state's
    ``released_at``, ``phase`` and ``done``.
    """

    name = "termination"

    def __init__(self, cfg: TerminationConfig, signals: SignalsConfig) -> None:
        super().__init__()
        self.cfg = cfg
        self.signals = signals

    def apply(self, action: Action, p: ProprioView, state: ControllerState) -> None:
        z = float(p.ee_z_m)
        if not state.released:
            if action.gripper < self.signals.open_below:
                state.released_at, state.release_z_m, state.phase = state.cycle, z, "release"
            elif float(p.wrist_force_z_n) >= self.signals.press_force_n:
                state.phase = "press"
        else:
            state.phase = "retreat" if state.cycle > state.released_at else "release"
            risen = z >= state.release_z_m + self.cfg.retreat_m
            if risen or state.cycle - state.released_at >= self.cfg.retreat_cycles:
                state.done = True
        if state.cycle + 1 >= self.cfg.max_cycles:  # this was the last allowed cycle
            state.done = True
