"""The part every controller-driven skill shares: chunks of commands executed through the ordered rules.

A :class:`ControlledPolicy` owns a :class:`~brickcraft.skills.controller.base.Controller`; its subclasses say
only how a chunk of commands (float[n, 5]: x, y, z in metres, yaw in radians, gripper 0..1) is made -- by the
diffusion network (:class:`~brickcraft.skills.learned.LearnedPolicy`) or by a straight descent
(:class:`~brickcraft.skills.null_policy.NullPolicy`) -- so the controls run exactly the learned skill's loop.
"""

from __future__ import annotations

from collections import deque
from typing import Callable

import numpy as np

from brickcraft.sim.interface import Action
from brickcraft.skills.controller.base import Controller
from brickcraft.skills.proprio import ProprioView


class ControlledPolicy:
    """Protocol properties read from the controller, and the queue of the current chunk.

    Subclasses set ``self.controller`` and call :meth:`_clear_queue` in ``reset``.
    """

    controller: Controller

    def __init__(self) -> None:
        self._queue: deque[np.ndarray] = deque()
        self.chunks = 0

    @property
    def done(self) -> bool:
        return self.controller.state.done

    @property
    def phase(self) -> str:
        """The controller's ``approach`` ... ``retreat`` (or ``lost``)."""
        return self.controller.state.phase

    @property
    def cycles(self) -> int:
        """Cycles of the current skill execution."""
        return self.controller.state.cycle

    @property
    def aborted(self) -> bool:
        """The current skill execution ended by the grasp-loss abort."""
        return self.controller.state.aborted

    @property
    def rule_counts(self) -> dict[str, int]:
        """Cycles in which each active controller rule changed the command, in the current skill execution."""
        return self.controller.counts

    def _clear_queue(self) -> None:
        self._queue.clear()
        self.chunks = 0

    def _next_action(self, view: ProprioView, make_chunk: Callable[[], np.ndarray], execute: int) -> Action:
        """The next queued command (a new chunk of which the first ``execute`` run when the queue is empty),
        shaped by the controller rules."""
        if not self._queue:
            self._queue.extend(np.asarray(make_chunk(), dtype=np.float64)[:execute])
            self.chunks += 1
        a = self._queue.popleft()
        action = Action(np.asarray(a[:3], dtype=float), float(a[3]), float(np.clip(a[4], 0.0, 1.0)))
        self.controller.apply(action, view)
        return action
