"""Rules on how fast and how hard the arm moves: velocity limit, planned-contact slow zone, guarded move."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from brickcraft.sim.interface import Action
from brickcraft.skills.controller.base import ControllerState, Rule, RuleContext, SignalsConfig
from brickcraft.skills.proprio import ProprioView


@dataclass
class VelocityLimitConfig:
    """``policy.rules.velocity_limit``.

    Attributes:
        enabled: apply the rule.
        max_step_m: farthest a command may lie from the current EE position (m per 10 Hz cycle; 0.01 = 0.1 m/s,
            the expert's descent peaks at 8.3 mm per cycle).
    """

    enabled: bool = True
    max_step_m: float = 0.01

    def __post_init__(self) -> None:
        if self.enabled and self.max_step_m <= 0:
            raise ValueError(f"rules.velocity_limit.max_step_m must be > 0, got {self.max_step_m}")


class VelocityLimit(Rule):
    """A command farther than ``max_step_m`` from the end-effector is pulled onto that sphere.

    It bounds the impact when a new chunk starts with a jump, and the speed at which the held brick meets the
    studs. Reads: ``proprio.ee_pos_m``; changes ``action.pos_m``.
    """

    name = "velocity_limit"

    def __init__(self, cfg: VelocityLimitConfig) -> None:
        super().__init__()
        self.cfg = cfg

    def apply(self, action: Action, p: ProprioView, state: ControllerState) -> None:
        lim = float(self.cfg.max_step_m)
        ee = np.asarray(p.ee_pos_m, dtype=float)
        d = action.pos_m - ee
        n = float(np.linalg.norm(d))
        if n > lim:
            action.pos_m[:] = ee + d * (lim / n)
            self.count += 1


def planned_contact_ee_z(step: Any) -> float:
    """EE height (m) at which the step's target, held at the pick skill's nominal grasp, first touches the studs.

    From the plan only: the target's designed (seated) centre height plus the stud height, plus the grasp's
    nominal EE-above-centre offset. Horizontal placement does not enter.
    """
    from brickcraft.sim.geometry import STUD_HEIGHT_M, brick_pose_m
    from brickcraft.skills.pick import PickConfig

    centre, _ = brick_pose_m(step.tgt, (0, 0))
    return float(centre[2]) + STUD_HEIGHT_M + PickConfig().grasp_z_offset_m


@dataclass
class SlowZoneConfig:
    """``policy.rules.slow_zone``.

    Attributes:
        enabled: apply the rule.
        zone_m: height of the zone above the planned touch-down (m).
        step_m: the deepest a command in the zone may go below the EE (m per 10 Hz cycle; the expert touches at
            1 mm per cycle).
    """

    enabled: bool = True
    zone_m: float = 0.008
    step_m: float = 0.0015

    def __post_init__(self) -> None:
        if self.enabled and (self.zone_m <= 0 or self.step_m <= 0):
            raise ValueError(f"rules.slow_zone.zone_m and step_m must be > 0, got {self.zone_m} / {self.step_m}")


class SlowZone(Rule):
    """Planned-contact slow zone: within ``zone_m`` above the planned touch-down a descent goes ``step_m`` per cycle.

    The touch-down height comes from the plan alone (:func:`planned_contact_ee_z`: the target's designed layer,
    the baseplate height, the pick skill's nominal grasp offset); no x/y information enters. An 8 mm-per-cycle
    touch-down makes a physics-rate impact that tips cantilevered structures. Silent from the release on.
    Reads: ``proprio.ee_pos_m`` (z), the step's target brick (at reset); changes ``action.pos_m`` (z).

    Args:
        cfg: the rule's config.
        reach_m: how far one command can move the EE (the velocity limit's ``max_step_m``; 0 with the velocity
            limit off): from higher than ``zone_m + reach_m`` above the touch-down no command reaches the zone, and
            from above it a command may enter the zone by one slow step at most.
    """

    name = "slow_zone"

    def __init__(self, cfg: SlowZoneConfig, reach_m: float) -> None:
        super().__init__()
        self.cfg = cfg
        self.reach_m = float(reach_m)
        self.contact_z: float | None = None

    def reset(self, ctx: RuleContext) -> None:
        super().reset(ctx)
        self.contact_z = planned_contact_ee_z(ctx.step)

    def apply(self, action: Action, p: ProprioView, state: ControllerState) -> None:
        if self.contact_z is None or state.released:
            return
        z = float(p.ee_z_m)
        if z > self.contact_z + self.cfg.zone_m + self.reach_m:
            return
        floor = min(z, self.contact_z + self.cfg.zone_m) - self.cfg.step_m
        if float(action.pos_m[2]) < floor:
            action.pos_m[2] = floor
            self.count += 1


@dataclass
class GuardedMoveConfig:
    """``policy.rules.guarded_move``.

    Attributes:
        enabled: apply the rule.
        max_push_n: support force (N) above which the arm's controller holds the descent (the clutch needs 6 N to
            engage; 12 N with the slow zone is the measured default).
    """

    enabled: bool = True
    max_push_n: float = 12.0

    def __post_init__(self) -> None:
        if self.enabled and self.max_push_n <= 0:
            raise ValueError(f"rules.guarded_move.max_push_n must be > 0, got {self.max_push_n}")


class GuardedMove(Rule):
    """Ask the arm for a force-limited descent (``Action.max_push_n``) while holding, before the release.

    The world checks the limit at physics rate inside the cycle (docs/sim.md); a 10 Hz policy otherwise commits a
    tenth of a second of position-controlled descent into a stiff contact (30-400 N). Reads: the commanded
    gripper (closed per ``signals.open_below``); sets ``action.max_push_n``.
    """

    name = "guarded_move"

    def __init__(self, cfg: GuardedMoveConfig, signals: SignalsConfig) -> None:
        super().__init__()
        self.cfg = cfg
        self.signals = signals

    def apply(self, action: Action, p: ProprioView, state: ControllerState) -> None:
        if not state.released and action.gripper >= self.signals.open_below:
            action.max_push_n = float(self.cfg.max_push_n)
            self.count += 1
