"""The controller's frame: what a rule sees (signals, shared state, the step) and the ordered loop that runs them.

A rule shapes the network's command of one 10 Hz cycle in place. The :class:`Controller` runs its rules in list
order on every command, so a rule sees the command as the rules before it left it. All rules of one skill
execution share one :class:`ControllerState` (the release, the contact seen so far, the phase, done).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar, Sequence

from brickcraft.sim.interface import Action
from brickcraft.skills.proprio import ProprioView


@dataclass
class SignalsConfig:
    """Shared readings of the observation: when the gripper counts as closed, the brick as touching or pressing.

    Several rules read the same predicate, so a threshold is set once here (``policy.signals.<key>``).

    Attributes:
        open_below: a commanded gripper below this is open (the release); at or above it, closed.
        contact_n: wrist force z (N) at which the held brick counts as touching something.
        press_force_n: wrist force z (N) of a full press (the press phase, the force guard, the press timeout).
        contact_cycles: consecutive cycles of such a force that count as contact; a single-cycle spike is the held
            brick's inertia when a chunk starts with a fast move (up to ~14 N here), not contact.
    """

    open_below: float = 0.5
    contact_n: float = 3.0
    press_force_n: float = 10.0
    contact_cycles: int = 2

    def __post_init__(self) -> None:
        if not 0.0 < self.open_below < 1.0:
            raise ValueError(f"signals.open_below must be in (0, 1), got {self.open_below}")
        if self.contact_n < 0 or self.press_force_n < 0:
            raise ValueError(f"signals.contact_n and press_force_n must be >= 0, got {self.contact_n} / "
                             f"{self.press_force_n}")
        if self.contact_cycles < 1:
            raise ValueError(f"signals.contact_cycles must be >= 1, got {self.contact_cycles}")

    def touching(self, action: Action, p: ProprioView) -> bool:
        """Commanded closed and the wrist pushed up by at least ``contact_n``."""
        return action.gripper >= self.open_below and float(p.wrist_force_z_n) >= self.contact_n

    def pressing(self, action: Action, p: ProprioView) -> bool:
        """A full press: commanded closed and the wrist pushed up by at least ``press_force_n``."""
        return action.gripper >= self.open_below and float(p.wrist_force_z_n) >= self.press_force_n


@dataclass
class ControllerState:
    """What the rules of one skill execution share (fresh at every ``Controller.reset``).

    Attributes:
        cycle: learned cycles completed so far (the current one is ``cycle``, counted from 0).
        phase: ``approach`` -> ``press`` -> ``release`` -> ``retreat`` (``lost`` after a grasp-loss abort); the
            runner reads it for its grasp-loss and collision bookkeeping.
        done: the skill has ended.
        aborted: it ended by the grasp-loss abort.
        released_at: the cycle of the release (the first command to open), None before it.
        release_z_m: end-effector height at the release.
        touched: the held brick has been in contact (touching for ``contact_cycles`` cycles) at some point.
        touch_streak: consecutive touching cycles so far.
        yaw_cmd: the last commanded yaw (a rule that ends the skill holds it).
    """

    cycle: int = 0
    phase: str = ""
    done: bool = False
    aborted: bool = False
    released_at: int | None = None
    release_z_m: float = 0.0
    touched: bool = False
    touch_streak: int = 0
    yaw_cmd: float = 0.0

    @property
    def released(self) -> bool:
        """True from the release on."""
        return self.released_at is not None


@dataclass(frozen=True)
class RuleContext:
    """What a rule may know at ``reset``: the plan step's symbols (target brick, tau, designed layer).

    Attributes:
        step: the plan step (``PlanStep``: ``tgt``, ``ref``, ``tau``, ``before``, ``after``).
    """

    step: Any


class Rule:
    """One closed-loop rule: a small object with its own config, applied to every command in list order.

    Subclasses set ``name`` (the config key under ``policy.rules``), say in their docstring which observation
    fields they read, and override what they need: ``reset`` (per skill execution), ``preempt`` (before the
    network runs: return an Action to end the cycle with it, e.g. an abort) and ``apply`` (shape the network's
    command in place). ``count`` is the number of cycles in which the rule changed something.
    """

    name: ClassVar[str] = ""

    def __init__(self) -> None:
        self.count = 0

    def reset(self, ctx: RuleContext) -> None:
        """Forget the previous skill execution."""
        self.count = 0

    def preempt(self, p: ProprioView, state: ControllerState) -> Action | None:
        """An Action that replaces this cycle's network command (and every later rule), or None."""
        return None

    def apply(self, action: Action, p: ProprioView, state: ControllerState) -> None:
        """Shape ``action`` (this cycle's command) in place."""


class Controller:
    """The ordered rules around the network's output, with their shared state.

    Args:
        rules: the rules in the order they apply.
        signals: the shared contact readings (the touch state every rule may read is kept here).
    """

    def __init__(self, rules: Sequence[Rule], signals: SignalsConfig) -> None:
        names = [r.name for r in rules]
        if len(set(names)) != len(names):
            raise ValueError(f"controller: a rule appears twice in {names}")
        self.rules: tuple[Rule, ...] = tuple(rules)
        self.signals = signals
        self.state = ControllerState()

    @property
    def names(self) -> tuple[str, ...]:
        """The rules' names in order."""
        return tuple(r.name for r in self.rules)

    @property
    def counts(self) -> dict[str, int]:
        """Cycles in which each rule changed something, in this skill execution."""
        return {r.name: r.count for r in self.rules}

    def rule(self, name: str) -> Rule:
        """The rule called ``name`` (KeyError when it is not in the list, e.g. switched off)."""
        for r in self.rules:
            if r.name == name:
                return r
        raise KeyError(f"controller: no rule {name!r} (active: {', '.join(self.names)})")

    def reset(self, ctx: RuleContext, yaw_rad: float) -> None:
        """A new skill execution starting with the tool at ``yaw_rad``."""
        self.state = ControllerState(phase="approach", yaw_cmd=float(yaw_rad))
        for r in self.rules:
            r.reset(ctx)

    def preempt(self, p: ProprioView) -> Action | None:
        """Before the network runs: the first rule's replacement action, if any rule ends the cycle early."""
        for r in self.rules:
            action = r.preempt(p, self.state)
            if action is not None:
                return action
        return None

    def apply(self, action: Action, p: ProprioView) -> None:
        """Run every rule on this cycle's command (in place), then count the cycle."""
        st = self.state
        st.yaw_cmd = float(action.yaw_rad)
        self._observe_touch(action, p)
        for r in self.rules:
            r.apply(action, p, st)
        st.cycle += 1

    def _observe_touch(self, action: Action, p: ProprioView) -> None:
        # on the network's own gripper vote, before any rule changed it; frozen from the release on
        st = self.state
        if st.released:
            return
        if self.signals.touching(action, p):
            st.touch_streak += 1
            st.touched = st.touched or st.touch_streak >= self.signals.contact_cycles
        else:
            st.touch_streak = 0
