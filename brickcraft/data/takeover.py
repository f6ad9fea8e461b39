"""DAgger-style takeover demonstrations: the learned policy drives, then the scripted expert takes over and is recorded.

Demonstrations from the look pose only show states the expert itself visits, so a network that drifts a few
millimetres, or starts its descent early, meets states no demonstration shows. Here the learned skill (a checkpoint
behind the look approach) runs the fine phase for a number of cycles drawn from the demonstration's seed, and stops
early when the held brick comes within a few millimetres of the target's stud tops (judged from simulator state: the
demonstrator's choice, not the policy's) or its controller leaves the approach. The scripted expert then plans from that very state
in its recovery mode (:class:`~brickcraft.skills.scripted.ScriptedConfig` ``recover_clearance_m``): straight on to the
studs when the brick is close to aligned, else a low lift, a move over the target and the descent. Only the expert's
cycles are recorded (:attr:`TakeoverPolicy.recording`), with the look window the approach kept, so a store of them
trains like any look store and can join one (``train.extra_stores``).

PRIVILEGED: the expert is the demonstrator; the learned part reads only its observations.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from brickcraft.sim.interface import Action, Observation, StepContext


class TakeoverPolicy:
    """``learned`` for up to ``cycles`` control cycles of the fine phase, then ``expert`` from wherever it got to.

    Args:
        learned: a non-privileged policy (``reset(ctx, obs)``, ``act``, ``done``, ``phase``, optional ``set_look``).
        expert: the scripted expert (``reset(ctx, obs, privileged)``), in recovery mode.
        cycles: how many cycles the learned policy drives at most (0: the expert from the start).
    """

    #: the execution layer passes the privileged handle (the expert needs it when it takes over)
    privileged: bool = True

    #: take over once the held brick's bottom is this close above the target's stud tops (m)
    touch_m: float = 0.003

    def __init__(self, learned: Any, expert: Any, cycles: int) -> None:
        if cycles < 0:
            raise ValueError(f"takeover: cycles must be >= 0, got {cycles}")
        self.learned = learned
        self.expert = expert
        self.cycles = int(cycles)
        self.learned_cycles = 0
        self.learned_phase = ""
        #: the held brick's x/y distance from the aligned pose when the expert took over (mm; privileged, a record)
        self.offset_mm: float | None = None
        self._ctx: StepContext | None = None
        self._priv: Any = None
        self._switched = False
        self._lost = False
        self._seated_z: float | None = None

    @property
    def views(self) -> tuple[str, ...]:
        return tuple(dict.fromkeys((*getattr(self.learned, "views", ()), *getattr(self.expert, "views", ()))))

    @property
    def perception(self) -> Any:
        """The learned policy's perception phases (it reads the situated manual until the takeover)."""
        return getattr(self.learned, "perception", None)

    @property
    def recording(self) -> bool:
        """True once the expert drives: a recorder keeps only those cycles (none when the brick was lost)."""
        return self._switched and not self._lost

    @property
    def label(self) -> Action | None:
        return getattr(self.expert, "label", None) if self._switched else None

    @property
    def phase(self) -> str:
        return getattr(self.expert if self._switched else self.learned, "phase", "")

    @property
    def done(self) -> bool:
        if self._lost:
            return True
        return bool(self.expert.done) if self._switched else bool(self.learned.done)

    def set_look(self, *args: Any) -> None:
        if hasattr(self.learned, "set_look"):
            self.learned.set_look(*args)

    def reset(self, ctx: StepContext, obs: Observation, privileged: Any) -> None:
        self._ctx, self._priv = ctx, privileged
        self._switched = self._lost = False
        self.learned_cycles = 0
        self.learned_phase = ""
        self.offset_mm = None
        self._seated_z = None
        self.learned.reset(ctx, obs)
        if self.cycles == 0:
            self._switch(obs)

    def _switch(self, obs: Observation) -> None:
        self._switched = True
        if self._priv.held_brick() is None:  # the learned part dropped it: nothing to recover from
            self._lost = True
            return
        self.expert.reset(self._ctx, obs, self._priv)
        self.offset_mm = getattr(self.expert, "recover_offset_mm", None)

    def _at_studs(self) -> bool:
        """Whether the held brick's bottom is within ``touch_m`` of the target's stud tops (privileged: the
        demonstrator decides when to take over): the last moment the expert can still correct without a press."""
        from brickcraft.sim.geometry import STUD_HEIGHT_M, brick_pose_m
        from brickcraft.skills.scripted import target_brick

        held = self._priv.held_brick()
        if held is None:
            return True
        if self._seated_z is None:  # the reference stays put while the learned part drives: once per step
            tgt = target_brick(self._ctx.step, self._priv)
            self._seated_z = float(brick_pose_m(tgt, self._priv.offset)[0][2])
        z = float(self._priv.brick_pose(held)[0][2])
        return z - self._seated_z < STUD_HEIGHT_M + self.touch_m

    def act(self, obs: Observation) -> Action:
        if not self._switched:
            if self.learned_cycles >= self.cycles or getattr(self.learned, "phase", "approach") != "approach" \
                    or self._at_studs():
                self.learned_phase = str(getattr(self.learned, "phase", ""))
                self._switch(obs)
            else:
                self.learned_cycles += 1
                return self.learned.act(obs)
        if self._lost:  # hold still; ``done`` ends the step
            p = np.asarray(obs.proprio.ee_pos_m, dtype=float)
            return Action(p, float(obs.commanded[1]) if obs.commanded is not None else 0.0, 1.0)
        return self.expert.act(obs)
