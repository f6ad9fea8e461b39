"""The controller's config tree (``policy.signals``, ``policy.rules.<rule>``) and the ordered rule list built from it.

Recipes set any leaf by its dotted key, e.g. ``policy.rules.slow_zone.step_m=0.001`` or
``policy.rules.press_timeout.enabled=false``. Nested values arrive from YAML as plain mappings;
:func:`coerce_nested` turns them into the dataclasses, refusing unknown keys and wrong types by their dotted name.
"""

from __future__ import annotations

import dataclasses
import typing
from dataclasses import dataclass, field
from typing import Any, Callable, Mapping

from brickcraft.skills.controller.base import Controller, Rule, SignalsConfig
from brickcraft.skills.controller.motion import (GuardedMove, GuardedMoveConfig, SlowZone, SlowZoneConfig,
                                                 VelocityLimit, VelocityLimitConfig)
from brickcraft.skills.controller.press import (ContactPress, ContactPressConfig, ForceGuard, ForceGuardConfig,
                                                PressTimeout, PressTimeoutConfig)
from brickcraft.skills.controller.release import (GraspLoss, GraspLossConfig, HoldUntilContact,
                                                  HoldUntilContactConfig, ReleaseLatch, ReleaseLatchConfig,
                                                  Termination, TerminationConfig)


@dataclass
class RulesConfig:
    """``policy.rules``: one entry per rule, in the order the rules apply (see docs/learned.md, "Controller rules").

    Attributes:
        grasp_loss: abort when the brick slipped out (before the network runs).
        release_latch: after contact a hesitant gripper vote is the release, latched open.
        hold_until_contact: no release in free air.
        press_timeout: release after a sustained full press.
        velocity_limit: bounded step per cycle.
        slow_zone: slow descent near the planned touch-down.
        contact_press: bounded push and engagement force in contact.
        force_guard: no lower than the height before the press.
        guarded_move: force-limited descent at physics rate.
        termination: phase and end of the skill (always on).
    """

    grasp_loss: GraspLossConfig = field(default_factory=GraspLossConfig)
    release_latch: ReleaseLatchConfig = field(default_factory=ReleaseLatchConfig)
    hold_until_contact: HoldUntilContactConfig = field(default_factory=HoldUntilContactConfig)
    press_timeout: PressTimeoutConfig = field(default_factory=PressTimeoutConfig)
    velocity_limit: VelocityLimitConfig = field(default_factory=VelocityLimitConfig)
    slow_zone: SlowZoneConfig = field(default_factory=SlowZoneConfig)
    contact_press: ContactPressConfig = field(default_factory=ContactPressConfig)
    force_guard: ForceGuardConfig = field(default_factory=ForceGuardConfig)
    guarded_move: GuardedMoveConfig = field(default_factory=GuardedMoveConfig)
    termination: TerminationConfig = field(default_factory=TerminationConfig)

    def __post_init__(self) -> None:
        coerce_nested(self, "rules")


RULE_ORDER: tuple[str, ...] = tuple(f.name for f in dataclasses.fields(RulesConfig))
"""The rules' names in the order they apply (the field order of :class:`RulesConfig`)."""


def build_rules(cfg: RulesConfig, signals: SignalsConfig) -> list[Rule]:
    """The enabled rules, in :data:`RULE_ORDER` (termination, which has no switch, last)."""
    c = cfg
    # the slow zone knows how far one command can move: the velocity limit's step (0 without a limit)
    reach = c.velocity_limit.max_step_m if c.velocity_limit.enabled else 0.0
    make: dict[str, Callable[[], Rule]] = {
        "grasp_loss": lambda: GraspLoss(c.grasp_loss),
        "release_latch": lambda: ReleaseLatch(c.release_latch),
        "hold_until_contact": lambda: HoldUntilContact(c.hold_until_contact, signals),
        "press_timeout": lambda: PressTimeout(c.press_timeout, signals),
        "velocity_limit": lambda: VelocityLimit(c.velocity_limit),
        "slow_zone": lambda: SlowZone(c.slow_zone, reach),
        "contact_press": lambda: ContactPress(c.contact_press, signals),
        "force_guard": lambda: ForceGuard(c.force_guard, signals),
        "guarded_move": lambda: GuardedMove(c.guarded_move, signals),
        "termination": lambda: Termination(c.termination, signals),
    }
    return [make[name]() for name in RULE_ORDER if getattr(getattr(c, name), "enabled", True)]


def build_controller(cfg: RulesConfig, signals: SignalsConfig) -> Controller:
    """A :class:`Controller` with the enabled rules of ``cfg``."""
    return Controller(build_rules(cfg, signals), signals)


# -- nested config from plain mappings ---------------------------------------------------------------------------
_SCALARS = (bool, int, float, str)


def coerce_nested(obj: Any, where: str = "") -> None:
    """Replace every mapping held by a dataclass-typed field of ``obj`` with that dataclass (in place).

    ``where`` is ``obj``'s own dotted key ("" at the top), for the error messages.
    """
    hints = typing.get_type_hints(type(obj))
    for f in dataclasses.fields(obj):
        hint = hints.get(f.name)
        if isinstance(hint, type) and dataclasses.is_dataclass(hint):
            key = f"{where}.{f.name}" if where else f.name
            setattr(obj, f.name, config_from_mapping(hint, getattr(obj, f.name), key))


def config_from_mapping(cls: type, value: Any, where: str) -> Any:
    """An instance of dataclass ``cls`` from ``value`` (an instance, None for the defaults, or a mapping).

    Raises ValueError naming the dotted key of an unknown key or a value of the wrong type.
    """
    if isinstance(value, cls):
        return value
    if value is None:
        return cls()
    names = [f.name for f in dataclasses.fields(cls)]
    if not isinstance(value, Mapping):
        raise ValueError(f"{where} expects a mapping of {', '.join(names)}, got {type(value).__name__} {value!r}")
    hints = typing.get_type_hints(cls)
    kwargs: dict[str, Any] = {}
    for key, v in value.items():
        if key not in names:
            raise ValueError(f"{where}.{key}: unknown key; valid keys: {', '.join(names)}")
        kwargs[key] = checked_value(v, hints.get(key), f"{where}.{key}")
    return cls(**kwargs)


def checked_value(v: Any, hint: Any, where: str) -> Any:
    """``v`` for a field annotated ``hint``: ints become floats for float fields; ValueError on a wrong scalar type.

    A dataclass-typed field gets its dataclass (from a mapping); other annotations pass ``v`` through.
    """
    if isinstance(hint, type) and dataclasses.is_dataclass(hint):
        return config_from_mapping(hint, v, where)
    if hint not in _SCALARS:
        return v
    if hint is float and isinstance(v, int) and not isinstance(v, bool):
        return float(v)  # YAML and Hydra overrides write 0 for 0.0
    ok = isinstance(v, hint) and not (hint is int and isinstance(v, bool))
    if not ok:
        raise ValueError(f"{where} expects {hint.__name__}, got {type(v).__name__} {v!r}")
    return v
