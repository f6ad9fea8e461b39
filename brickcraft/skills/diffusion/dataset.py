"""Episode dataset the policy trains on, and fixed-length sequence sampling with edge padding.

An episode is a dict of arrays (T = number of 10 Hz control steps):

==============  ======================  ===========================================================
key             dtype / shape           meaning
==============  ======================  ===========================================================
``ws_rgb``      ``uint8[T, H, W, 3]``   workspace view: the situated manual (brickcraft) or raw (gi_dp)
``wrist_rgb``   ``uint8[T, H, W, 3]``   wrist camera
``proprio``     ``float[T, 11]``        ee_pos_m(3), ee_quat_xyzw(4), gripper(1), wrist_force_N(3)
``action``      ``float[T, 5]``         commanded ee_pos_m(3), yaw_rad(1), gripper(1) at step t
``tau``         ``int[6]``              tx, ty, tz, ttheta, ref_is_2x4, tgt_is_2x4
``zoom_rgb``    ``uint8[T, H, W, 3]``   optional: 3x crop of the workspace camera around the reference (use_zoom)
``goal_rgb``    ``uint8[H, W, 3]``      optional: rendered goal image of the step (gi_dp)
``ref_xy_m``    ``float[2]``            optional: the target head's label, m (:mod:`.target_head`)
``ref_cond``    ``float[4]``            optional: the target head's condition (the reference's colour, shape)
==============  ======================  ===========================================================
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Iterable

import numpy as np

from .encoders import resize_square_uint8

REQUIRED_KEYS = ("ws_rgb", "wrist_rgb", "proprio", "action", "tau")


def _check_episode(i: int, ep: dict[str, Any]) -> None:
    missing = [k for k in REQUIRED_KEYS if k not in ep]
    if missing:
        raise ValueError(f"episode {i}: missing keys {missing} (needs {list(REQUIRED_KEYS)})")
    t = len(ep["action"])
    if t == 0:
        raise ValueError(f"episode {i}: empty (0 steps)")
    for key in ("ws_rgb", "wrist_rgb", "zoom_rgb"):
        if key not in ep:
            continue
        arr = ep[key]
        if arr.dtype != np.uint8 or arr.ndim != 4 or arr.shape[-1] != 3 or len(arr) != t:
            raise ValueError(f"episode {i}: {key} must be uint8[T={t}, H, W, 3], got {arr.dtype}{list(arr.shape)}")
    if ep["proprio"].ndim != 2 or len(ep["proprio"]) != t:
        raise ValueError(f"episode {i}: proprio must be float[T={t}, D], got {list(ep['proprio'].shape)}")
    if ep["action"].ndim != 2:
        raise ValueError(f"episode {i}: action must be float[T, A], got {list(ep['action'].shape)}")
    if np.asarray(ep["tau"]).shape != (6,):
        raise ValueError(f"episode {i}: tau must be int[6], got shape {np.asarray(ep['tau']).shape}")
    for key, n in (("ref_xy_m", 2), ("ref_cond", 4)):
        if key in ep and np.asarray(ep[key]).shape != (n,):
            raise ValueError(f"episode {i}: {key} must be float[{n}], got shape {np.asarray(ep[key]).shape}")
    goal = ep.get("goal_rgb")
    if goal is not None and (goal.dtype != np.uint8 or goal.ndim != 3 or goal.shape[-1] != 3):
        raise ValueError(f"episode {i}: goal_rgb must be uint8[H, W, 3], got {goal.dtype}{list(goal.shape)}")


@dataclass
class EpisodeDataset:
    """A list of episodes (dicts of arrays, see the module docstring); ``dropped``: what its source left out and
    why (one dict per episode, for the training log and the checkpoint)."""

    episodes: list[dict[str, Any]]
    dropped: list[dict[str, Any]] = field(default_factory=list)

    def __post_init__(self) -> None:
        if not self.episodes:
            raise ValueError("EpisodeDataset needs at least one episode")
        for i, ep in enumerate(self.episodes):
            _check_episode(i, ep)

    def __len__(self) -> int:
        return len(self.episodes)

    @property
    def num_steps(self) -> int:
        """Total control steps over all episodes."""
        return sum(len(ep["action"]) for ep in self.episodes)

    @property
    def has_goal(self) -> bool:
        """Whether every episode carries a goal image."""
        return all(ep.get("goal_rgb") is not None for ep in self.episodes)

    def all_actions(self) -> np.ndarray:
        """``float[N, A]``, every step of every episode (for the normalizer)."""
        return np.concatenate([np.asarray(ep["action"], dtype=np.float64) for ep in self.episodes])

    def all_proprio(self) -> np.ndarray:
        """``float[N, D]``, every step of every episode (for the normalizer)."""
        return np.concatenate([np.asarray(ep["proprio"], dtype=np.float64) for ep in self.episodes])

    def signature(self) -> str:
        """Hash of the episode count, lengths, image shapes, actions, proprio and tau (not the pixels)."""
        h = hashlib.sha256()
        for ep in self.episodes:
            h.update(repr((len(ep["action"]), ep["ws_rgb"].shape[1:], ep["wrist_rgb"].shape[1:])).encode())
            for key in ("action", "proprio", "tau") + tuple(k for k in ("ref_xy_m", "ref_cond") if k in ep):
                h.update(np.ascontiguousarray(np.asarray(ep[key], dtype=np.float64)).tobytes())
        return h.hexdigest()[:16]

    def resized(self, size: int) -> "EpisodeDataset":
        """A copy with every image resized to ``size x size`` (INTER_AREA), done once instead of per batch.

        Arrays already at that size are kept as they are (no copy).
        """
        out = []
        for ep in self.episodes:
            new = dict(ep)
            for key in ("ws_rgb", "wrist_rgb", "zoom_rgb"):
                if key in ep:
                    new[key] = resize_square_uint8(ep[key], size)
            if ep.get("goal_rgb") is not None:
                new["goal_rgb"] = resize_square_uint8(ep["goal_rgb"][None], size)[0]
            out.append(new)
        return EpisodeDataset(out, dropped=list(self.dropped))

    @classmethod
    def from_npz(cls, paths: Iterable[str | Path]) -> "EpisodeDataset":
        """One episode per ``.npz`` file holding the keys above."""
        episodes = []
        for p in paths:
            with np.load(p) as data:
                episodes.append({k: data[k] for k in data.files})
        return cls(episodes)


class SequenceSampler:
    """Every step of every episode as the "current" step of a training sample.

    A sample with current step ``c`` has observations ``c - To + 1 .. c`` and actions
    ``c - To + 1 .. c - To + Tp``; indices outside the episode repeat its first / last step (edge padding).

    Args:
        dataset: the episodes.
        obs_horizon: To.
        pred_horizon: Tp.
    """

    def __init__(self, dataset: EpisodeDataset, obs_horizon: int, pred_horizon: int) -> None:
        self.dataset, self.obs_horizon, self.pred_horizon = dataset, obs_horizon, pred_horizon
        self.index = np.array([(e, c) for e, ep in enumerate(dataset.episodes) for c in range(len(ep["action"]))],
                              dtype=np.int64)  # [N, 2] (episode, current step)

    def __len__(self) -> int:
        return len(self.index)

    def sample(self, i: int) -> dict[str, np.ndarray]:
        """Sample ``i``: ``ws_rgb, wrist_rgb [To, H, W, 3]``, ``proprio [To, D]``, ``action [Tp, A]``, ``tau [6]``
        (and ``goal_rgb [H, W, 3]``)."""
        e, c = self.index[i]
        ep = self.dataset.episodes[e]
        t = len(ep["action"])
        start = c - self.obs_horizon + 1
        steps = np.clip(np.arange(start, start + self.pred_horizon), 0, t - 1)
        obs_steps = steps[:self.obs_horizon]
        out = {"ws_rgb": ep["ws_rgb"][obs_steps], "wrist_rgb": ep["wrist_rgb"][obs_steps],
               "proprio": np.asarray(ep["proprio"], dtype=np.float32)[obs_steps],
               "action": np.asarray(ep["action"], dtype=np.float32)[steps],
               "tau": np.asarray(ep["tau"], dtype=np.int64)}
        if ep.get("goal_rgb") is not None:
            out["goal_rgb"] = ep["goal_rgb"]
        if "zoom_rgb" in ep:
            out["zoom_rgb"] = ep["zoom_rgb"][obs_steps]
        for key in ("ref_xy_m", "ref_cond"):
            if key in ep:
                out[key] = np.asarray(ep[key], dtype=np.float32)
        return out

    def all_action_chunks(self) -> tuple[np.ndarray, np.ndarray]:
        """Every sample's action chunk ``float32[N, Tp, A]`` and its current-step raw proprio ``float32[N, D]``
        (what a relative-frame normalizer is fitted on), without loading any image."""
        chunks, now = [], []
        for ep in self.dataset.episodes:
            act = np.asarray(ep["action"], dtype=np.float32)
            pro = np.asarray(ep["proprio"], dtype=np.float32)
            t = len(act)
            cur = np.arange(t)
            steps = np.clip(cur[:, None] - self.obs_horizon + 1 + np.arange(self.pred_horizon)[None], 0, t - 1)
            chunks.append(act[steps])
            now.append(pro[cur])
        return np.concatenate(chunks), np.concatenate(now)

    def batch(self, indices: Iterable[int]) -> dict[str, np.ndarray]:
        """Stack samples into a batch (a leading B axis on every key)."""
        samples = [self.sample(int(i)) for i in indices]
        return {k: np.stack([s[k] for s in samples]) for k in samples[0]}
