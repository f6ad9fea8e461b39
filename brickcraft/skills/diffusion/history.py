"""Rolling observation history for closed-loop control: the last ``obs_horizon`` frames, edge-padded at start."""

from __future__ import annotations

from collections import deque
from typing import Any

import numpy as np


class ObservationHistory:
    """Keeps the newest ``obs_horizon`` steps and builds the observation dict ``predict_action`` takes.

    Before ``obs_horizon`` steps have been pushed, the oldest slots repeat the first step (as in training).

    Args:
        obs_horizon: number of steps in an observation.
        tau: ``int[6]`` task encoding (brickcraft), or None.
        goal_rgb: ``uint8[H, W, 3]`` goal image (gi_dp), or None.
    """

    def __init__(self, obs_horizon: int = 2, tau: Any = None, goal_rgb: np.ndarray | None = None) -> None:
        self.obs_horizon = obs_horizon
        self.tau = None if tau is None else np.asarray(tau, dtype=np.int64)
        self.goal_rgb = goal_rgb
        self._steps: deque[tuple] = deque(maxlen=obs_horizon)

    def reset(self, tau: Any = None, goal_rgb: np.ndarray | None = None) -> None:
        """Forget the frames (new skill execution); optionally set a new tau / goal."""
        self._steps.clear()
        if tau is not None:
            self.tau = np.asarray(tau, dtype=np.int64)
        if goal_rgb is not None:
            self.goal_rgb = goal_rgb

    def push(self, ws_rgb: np.ndarray, wrist_rgb: np.ndarray, proprio: np.ndarray,
             zoom_rgb: np.ndarray | None = None) -> None:
        """Add one step: ``uint8[H, W, 3]`` views, raw ``float[11]`` proprio and the optional zoom view."""
        self._steps.append((ws_rgb, wrist_rgb, np.asarray(proprio, dtype=np.float64), zoom_rgb))

    def __len__(self) -> int:
        return len(self._steps)

    def observation(self) -> dict[str, np.ndarray]:
        """``ws_rgb, wrist_rgb [To, H, W, 3]``, ``proprio [To, 11]`` (+ ``tau``, ``goal_rgb`` when set)."""
        if not self._steps:
            raise RuntimeError("ObservationHistory.observation() before any push()")
        steps = list(self._steps)
        steps = [steps[0]] * (self.obs_horizon - len(steps)) + steps
        obs: dict[str, np.ndarray] = {"ws_rgb": np.stack([s[0] for s in steps]),
                                      "wrist_rgb": np.stack([s[1] for s in steps]),
                                      "proprio": np.stack([s[2] for s in steps])}
        if all(s[3] is not None for s in steps):
            obs["zoom_rgb"] = np.stack([s[3] for s in steps])
        if self.tau is not None:
            obs["tau"] = self.tau
        if self.goal_rgb is not None:
            obs["goal_rgb"] = self.goal_rgb
        return obs
