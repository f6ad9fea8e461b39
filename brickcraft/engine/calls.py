"""Stages called through their ports by another stage's code: the phases of a closed loop.

A loop that runs a phase every control cycle (segment, track, overlay, ...) names the phase's stage in its
config (``{_stage_: <registered name>, **fields}``, a recipe's config group) and calls it as a function.
:func:`resolve_call` checks, before anything runs, that the stage fits where it is called: every required
input among the ports the caller offers, every output the caller reads given (:func:`ports.fit_problems`).
:class:`StageCall` is the picklable callable; each call passes only the offered inputs the stage declares.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Mapping

from brickcraft.engine.context import make_context
from brickcraft.engine.errors import ConfigKeyError, ValidationError, did_you_mean, listing
from brickcraft.engine.plugins import registry
from brickcraft.engine.ports import describe_ports, fit_problems
from brickcraft.engine.stage import Stage
from brickcraft.engine.validate import build_config


@dataclass
class StageCall:
    """The registered stage ``stage`` with its Config instance ``config``, called as ``call(**offered)``.

    Picklable: the instance is rebuilt from the name in each process (a plugin's stage too, where its entry
    point is installed). One instance per StageCall, reused across calls, as in a loop body.
    """

    stage: str
    config: Any

    def __post_init__(self) -> None:
        self._bind()

    def _bind(self) -> None:
        cls = registry()[self.stage]
        self._inst = cls(self.config)
        self._inputs = frozenset(cls.inputs)
        self._ctx = make_context(self.stage)

    def __getstate__(self) -> dict[str, Any]:
        return {"stage": self.stage, "config": self.config}

    def __setstate__(self, state: dict[str, Any]) -> None:
        self.stage, self.config = state["stage"], state["config"]
        self._bind()

    @property
    def inputs(self) -> frozenset[str]:
        """The stage's input ports (the offered inputs it is given)."""
        return self._inputs

    def __call__(self, **offered: Any) -> dict[str, Any]:
        return self._inst.run(self._ctx, **{k: v for k, v in offered.items() if k in self._inputs})


def problems(cls: type[Stage], offers: Mapping[str, Any], needs: Mapping[str, Any]) -> list[tuple[str, str]]:
    """``(port, problem)`` pairs that keep ``cls`` from being called with ``offers`` for ``needs``."""
    return fit_problems(cls.inputs, cls.optional_inputs, cls.outputs, offers, needs)


def fitting(kind: str, offers: Mapping[str, Any], needs: Mapping[str, Any]) -> list[str]:
    """Registered ``<kind>.*`` stages that fit (any other registered stage that fits may be selected too)."""
    return sorted(n for n, cls in registry().items() if n.startswith(kind + ".") and not problems(cls, offers, needs))


def resolve_call(kind: str, spec: Mapping[str, Any], offers: Mapping[str, Any],
                 needs: Mapping[str, Any]) -> StageCall:
    """The :class:`StageCall` of an option dict (``_stage_`` + the stage's Config fields) for phase ``kind``.

    A bare option name (``color``) means ``<kind>.color``. Nothing is imported by name: only registered stages.

    Raises:
        ConfigKeyError: keyed ``<kind>`` (unknown stage; ports that do not fit, naming each port and what would
            fit) or ``<kind>.<key>`` (an unknown or mistyped config key), so that validation reports it as
            ``config.<kind>...`` of the node whose config holds the option.
    """
    spec = dict(spec)
    name = str(spec.pop("_stage_", "") or "")
    reg = registry()
    if name not in reg and f"{kind}.{name}" in reg:
        name = f"{kind}.{name}"
    if name not in reg:
        raise ConfigKeyError(kind, f"unknown stage {name!r}{did_you_mean(name, reg)}; stages that fit the {kind} "
                             f"phase: {listing(fitting(kind, offers, needs))} (brickcraft stages lists all)")
    cls = reg[name]
    bad = problems(cls, offers, needs)
    if bad:
        what = "; ".join(f"{port}: {msg}" for port, msg in bad)
        raise ConfigKeyError(kind, f"stage {name!r} does not fit the {kind} phase ({what}); the loop offers "
                             f"{describe_ports(offers)} and reads {describe_ports(needs)}: select a stage with "
                             f"such ports (e.g. {listing(fitting(kind, offers, needs))}), or declare them on "
                             "yours (every required input among the offered ones, the read outputs)")
    errors: list[ValidationError] = []
    config = build_config(cls, spec, kind, errors)
    if config is None:
        e = errors[0]
        if e.where.startswith("config."):
            field = e.where.removeprefix("config.")
            raise ConfigKeyError(f"{kind}.{field}", f"{field!r} of {name}: {e.message}")
        raise ConfigKeyError(kind, f"{name}: {e.message}")
    return StageCall(name, config)
