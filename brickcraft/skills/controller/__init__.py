"""The closed-loop rules layered on the learned policy's output, as small objects in an ordered list.

Every cycle the network proposes a command; the :class:`Controller` runs its rules on it in order (docs/learned.md,
"Controller rules", lists each rule, its config keys and the observation fields it reads)::

    from brickcraft.skills.controller import RulesConfig, SignalsConfig, build_controller
    ctl = build_controller(RulesConfig(), SignalsConfig())
    ctl.reset(RuleContext(step), yaw_rad)          # per skill execution
    action = ctl.preempt(proprio) or network_command
    ctl.apply(action, proprio)                     # in place; ctl.state.done / .phase afterwards
"""

from brickcraft.skills.controller.base import Controller, ControllerState, Rule, RuleContext, SignalsConfig
from brickcraft.skills.controller.config import (RULE_ORDER, RulesConfig, build_controller, build_rules,
                                                 checked_value, coerce_nested, config_from_mapping)
from brickcraft.skills.controller.motion import (GuardedMove, GuardedMoveConfig, SlowZone, SlowZoneConfig,
                                                 VelocityLimit, VelocityLimitConfig, planned_contact_ee_z)
from brickcraft.skills.controller.press import (ContactPress, ContactPressConfig, ForceGuard, ForceGuardConfig,
                                                PressTimeout, PressTimeoutConfig)
from brickcraft.skills.controller.release import (GraspLoss, GraspLossConfig, HoldUntilContact,
                                                  HoldUntilContactConfig, ReleaseLatch, ReleaseLatchConfig,
                                                  Termination, TerminationConfig)

__all__ = [
    "RULE_ORDER", "ContactPress", "ContactPressConfig", "Controller", "ControllerState", "ForceGuard",
    "ForceGuardConfig", "GraspLoss", "GraspLossConfig", "GuardedMove", "GuardedMoveConfig", "HoldUntilContact",
    "HoldUntilContactConfig", "PressTimeout", "PressTimeoutConfig", "ReleaseLatch", "ReleaseLatchConfig", "Rule",
    "RuleContext", "RulesConfig", "SignalsConfig", "SlowZone", "SlowZoneConfig", "Termination", "TerminationConfig",
    "VelocityLimit", "VelocityLimitConfig", "build_controller", "build_rules", "checked_value", "coerce_nested",
    "config_from_mapping", "planned_contact_ee_z",
]
