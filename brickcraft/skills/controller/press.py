"""Rules of the press: press compliance in contact, the force-guarded press height, the press timeout."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from brickcraft.sim.interface import Action
from brickcraft.skills.controller.base import ControllerState, Rule, RuleContext, SignalsConfig
from brickcraft.skills.proprio import ProprioView

CONTACT_XY = ("policy", "follow")


@dataclass
class ContactPressConfig:
    """``policy.rules.contact_press``.

    Attributes:
        enabled: apply the rule.
        step_m: the push a held height becomes while the force is below a full press (m per cycle).
        max_depth_m: the deepest a command may go below the EE in contact (m; bounded push, bounded force).
        xy: ``policy`` keeps the network's x/y in contact; ``follow`` commands the EE's own (a laterally compliant
            press: a millimetre of position error cannot shear the structure).
    """

    enabled: bool = True
    step_m: float = 0.001
    max_depth_m: float = 0.002
    xy: str = "policy"

    def __post_init__(self) -> None:
        if self.xy not in CONTACT_XY:
            raise ValueError(f"rules.contact_press.xy must be 'policy' or 'follow', got {self.xy!r}")
        if self.step_m < 0 or self.max_depth_m < 0:
            raise ValueError(f"rules.contact_press.step_m and max_depth_m must be >= 0, got {self.step_m} / "
                             f"{self.max_depth_m}")


class ContactPress(Rule):
    """Press compliance while the held brick rests on something.

    In contact (touching per ``signals`` for ``contact_cycles`` consecutive cycles, judged on the command as the
    rules before left it, before the release): a command more than ``max_depth_m`` below the EE is raised to that
    depth, and a command that holds the height (within ``step_m``) while the force is still below
    ``press_force_n`` becomes a ``step_m`` push. The policy decides where to go and when to let go; this supplies
    the clutch's engagement force, which a millimetre of position cannot express to a position-controlled arm.
    Reads: ``proprio.ee_pos_m``, ``proprio.wrist_force_n`` (z), the commanded gripper; changes ``action.pos_m``.
    """

    name = "contact_press"

    def __init__(self, cfg: ContactPressConfig, signals: SignalsConfig) -> None:
        super().__init__()
        self.cfg = cfg
        self.signals = signals
        self.streak = 0

    def reset(self, ctx: RuleContext) -> None:
        super().reset(ctx)
        self.streak = 0

    def apply(self, action: Action, p: ProprioView, state: ControllerState) -> None:
        if state.released:
            return
        f, z = float(p.wrist_force_z_n), float(p.ee_z_m)
        self.streak = self.streak + 1 if self.signals.touching(action, p) else 0
        if self.streak < self.signals.contact_cycles:
            return
        if self.cfg.xy == "follow":  # laterally compliant: no position error pushes the structure sideways
            action.pos_m[:2] = np.asarray(p.ee_pos_m[:2], dtype=float)
        step, deepest = float(self.cfg.step_m), z - float(self.cfg.max_depth_m)
        zc = float(action.pos_m[2])
        if zc < deepest:
            action.pos_m[2] = deepest
        elif abs(zc - z) <= step and f < self.signals.press_force_n:
            action.pos_m[2] = z - step
        else:
            return
        self.count += 1


@dataclass
class ForceGuardConfig:
    """``policy.rules.force_guard``.

    Attributes:
        enabled: apply the rule (the demonstrations' press commands were clamped by it, so the network is trained
            on this controller's actions).
    """

    enabled: bool = True


class ForceGuard(Rule):
    """The scripted expert's force-guarded press: once pressing, commanded heights go no lower than before it.

    Once a full press (``signals.pressing``) has lasted ``contact_cycles`` consecutive cycles, commanded heights
    go no lower than the last command before that press began, until the skill ends. Reads:
    ``proprio.wrist_force_n`` (z), ``proprio.ee_pos_m`` (z, when no command came before), the commanded gripper;
    changes ``action.pos_m`` (z).
    """

    name = "force_guard"

    def __init__(self, cfg: ForceGuardConfig, signals: SignalsConfig) -> None:
        super().__init__()
        self.cfg = cfg
        self.signals = signals
        self.z_floor: float | None = None
        self._last_cmd_z: float | None = None
        self._candidate: float | None = None
        self._streak = 0

    def reset(self, ctx: RuleContext) -> None:
        super().reset(ctx)
        self.z_floor = self._last_cmd_z = self._candidate = None
        self._streak = 0

    def apply(self, action: Action, p: ProprioView, state: ControllerState) -> None:
        if self.z_floor is None:
            pressing = self.signals.pressing(action, p)
            if pressing and not self._streak:  # remember the command before the contact began
                self._candidate = self._last_cmd_z if self._last_cmd_z is not None else float(p.ee_z_m)
            self._streak = self._streak + 1 if pressing else 0
            # a sustained force is contact; a single-cycle spike is the held brick's inertia on a fast move
            if self._streak >= self.signals.contact_cycles:
                self.z_floor = self._candidate
        if self.z_floor is not None and action.pos_m[2] < self.z_floor:
            action.pos_m[2] = self.z_floor
            self.count += 1
        self._last_cmd_z = float(action.pos_m[2])


@dataclass
class PressTimeoutConfig:
    """``policy.rules.press_timeout``.

    Attributes:
        enabled: apply the rule.
        cycles: consecutive full-press cycles after which the release is commanded.
    """

    enabled: bool = True
    cycles: int = 8

    def __post_init__(self) -> None:
        if self.enabled and self.cycles < 1:
            raise ValueError(f"rules.press_timeout.cycles must be >= 1, got {self.cycles}")


class PressTimeout(Rule):
    """The expert's timed press as a rule: after ``cycles`` consecutive full-press cycles, release.

    A seated brick the network keeps pressing on loads a cantilevered structure until it tips. The release it
    commands is then kept by the release latch (and the termination rule sees it). Silent from the release on.
    Reads: ``proprio.wrist_force_n`` (z), the commanded gripper; changes ``action.gripper``.
    """

    name = "press_timeout"

    def __init__(self, cfg: PressTimeoutConfig, signals: SignalsConfig) -> None:
        super().__init__()
        self.cfg = cfg
        self.signals = signals
        self.streak = 0

    def reset(self, ctx: RuleContext) -> None:
        super().reset(ctx)
        self.streak = 0

    def apply(self, action: Action, p: ProprioView, state: ControllerState) -> None:
        if state.released:
            return
        self.streak = self.streak + 1 if self.signals.pressing(action, p) else 0
        if self.streak > self.cfg.cycles:
            action.gripper = 0.0
            self.count += 1
