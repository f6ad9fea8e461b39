"""Per-cycle episode recording: buffer the 10 Hz observations and actions, then write them to an EpisodeStore.

A control loop calls :meth:`EpisodeRecorder.add` once per cycle with what it observed *before* acting and the
action it sent; :meth:`EpisodeRecorder.finalize` stacks the buffers and writes one episode.
:class:`RecordingPolicy` wraps any policy of the simulator's runner (``reset`` / ``act`` / ``done``) so that
``brickcraft.execution.trial.run_skill_trial`` renders both cameras every cycle and every cycle is recorded, with
ground-truth masks from the workspace segmentation buffer.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from brickcraft.data.store import EpisodeStore
from brickcraft.skills.zoom import DEFAULT_SIZE, mask_centroid_px, noisy_centre, wrist_zoom, zoom_crop

_OBJ_MASK = (1 << 24) - 1


def body_mask(seg: np.ndarray, bodies) -> np.ndarray:
    """bool[H,W]: pixels of any of ``bodies`` in a PyBullet segmentation buffer (plain or object+link encoded)."""
    s = np.asarray(seg, dtype=np.int64)
    obj = np.where(s >= 0, s & _OBJ_MASK, -1)
    ids = np.asarray([int(b) for b in bodies if b is not None], dtype=np.int64)
    return np.isin(obj, ids) if ids.size else np.zeros(s.shape, dtype=bool)


def _rgb(x: Any) -> np.ndarray:
    return np.asarray(getattr(x, "rgb", x), dtype=np.uint8)


class EpisodeRecorder:
    """Buffers one episode's synchronized 10 Hz steps.

    Args:
        workspace: name of the workspace view in ``frames``.
        wrist: name of the wrist view in ``frames``.
    """

    def __init__(self, workspace: str = "workspace", wrist: str = "wrist") -> None:
        self.views = (workspace, wrist)
        self._steps: dict[str, list] = {}

    def __len__(self) -> int:
        return len(self._steps.get("action", []))

    def clear(self) -> None:
        """Drop everything recorded so far."""
        self._steps = {}

    def add(self, frames: dict[str, Any], proprio: Any, action: Any,
            masks: dict[str, np.ndarray] | None = None, extra: dict[str, np.ndarray] | None = None) -> None:
        """Record one cycle.

        Args:
            frames: view name -> ``Frame`` (or ``uint8[H,W,3]``) for the workspace and wrist views.
            proprio: a ``brickcraft.sim.world.Proprio`` or ``float[11]`` (ee_pos_m, ee_quat_xyzw, gripper_m, force_n).
            action: a ``brickcraft.sim.world.Action`` or ``float[5]`` (pos_m xyz, yaw_rad, gripper).
            masks: optional ``mask_ref`` / ``mask_str`` / ``mask_grip`` / ``mask_tgt`` bool[H,W].
            extra: more per-step arrays by key (e.g. ``zoom_rgb`` uint8[H,W,3]).
        """
        ws, wr = self.views
        missing = [v for v in self.views if v not in frames]
        if missing:
            raise KeyError(f"EpisodeRecorder.add: frames lack view(s) {missing} (have {sorted(frames)})")
        p = np.asarray(proprio.as_array() if hasattr(proprio, "as_array") else proprio, dtype=np.float32)
        a = np.asarray(action.as_array() if hasattr(action, "as_array") else action, dtype=np.float32)
        if p.shape != (11,) or a.shape != (5,):
            raise ValueError(f"EpisodeRecorder.add: proprio must be float[11] and action float[5], got "
                             f"{list(p.shape)} and {list(a.shape)}")
        row = {"ws_rgb": _rgb(frames[ws]), "wrist_rgb": _rgb(frames[wr]), "proprio": p, "action": a,
               "ee_pos_m": p[:3], "gripper": p[7], "wrist_force_n": p[8:11]}
        if masks:
            row.update({k: np.asarray(v, dtype=bool) for k, v in masks.items()})
        if extra:
            row.update({k: np.asarray(v) for k, v in extra.items()})
        if self._steps and set(row) != set(self._steps):
            raise ValueError(f"EpisodeRecorder.add: fields changed mid-episode: {sorted(row)} vs {sorted(self._steps)}")
        for k, v in row.items():
            self._steps.setdefault(k, []).append(v)

    def arrays(self, tau) -> dict[str, np.ndarray]:
        """The stacked per-step arrays plus ``tau`` int[6]."""
        if not self._steps:
            raise ValueError("EpisodeRecorder: nothing recorded")
        out = {k: np.stack(v) for k, v in self._steps.items()}
        out["tau"] = np.asarray(tau, dtype=np.int64).reshape(6)
        return out

    def finalize(self, store: EpisodeStore, episode: int, tau, info: dict[str, Any]) -> dict:
        """Write the episode into ``store``; returns its index entry and clears the buffers."""
        entry = store.write_episode(episode, self.arrays(tau), info)
        self.clear()
        return entry


class RecordingPolicy:
    """Wraps a runner policy: asks for both views each cycle and records (observation, action, GT masks).

    Args:
        policy: the wrapped policy (``reset(ctx, obs[, privileged])``, ``act(obs)``, ``done``, optional ``phase``).
        recorder: where cycles go.
        masks: record ground-truth masks from the workspace segmentation buffer.
        zoom: record ``zoom_rgb`` too, the crop of view ``workspace_hi`` (``zoom`` x the workspace resolution)
            centred on the reference (:mod:`brickcraft.skills.zoom`): here the ground-truth reference mask's
            centroid in the first frame plus N(0, ``zoom_noise_px``); 0 = no zoom view.
        seed: seeds that centring noise.
        zoom_source: ``wrist``: ``zoom_rgb`` is the fixed window of the 2x hand camera instead
            (:func:`~brickcraft.skills.zoom.wrist_zoom`; no centring); ``look``: the window the wrapped
            :class:`~brickcraft.skills.look.LookApproachPolicy` kept (``look_rgb``), and ``look_xy_m``.
    """

    def __init__(self, policy: Any, recorder: EpisodeRecorder, masks: bool = True, zoom: int = 0,
                 seed: int = 0, zoom_noise_px: float = 1.0, zoom_source: str = "workspace") -> None:
        self.policy = policy
        self.recorder = recorder
        self.masks = masks
        self.zoom = int(zoom)
        self.zoom_noise_px = float(zoom_noise_px)
        self.rng = np.random.default_rng(seed)
        self.zoom_source = zoom_source
        hi = {"wrist": ("wrist_hi",), "workspace": ("workspace_hi",)}.get(zoom_source, ()) if self.zoom else ()
        self.views = tuple(dict.fromkeys((*recorder.views, *getattr(policy, "views", ()), *hi)))
        self._ids: dict[str, list] = {}
        self._centre: np.ndarray | None = None

    @property
    def done(self) -> bool:
        return self.policy.done

    @property
    def phase(self) -> str:
        return getattr(self.policy, "phase", "")

    @property
    def perception(self) -> Any:
        """The wrapped policy's perception phases (the coarse approach's servo needs ``M_ref``), if any."""
        return getattr(self.policy, "perception", None)

    #: PRIVILEGED: the recorded ground-truth masks come from simulator body ids (so the run reports it)
    privileged: bool = True

    def reset(self, ctx, obs, privileged) -> None:
        if getattr(self.policy, "privileged", False):
            self.policy.reset(ctx, obs, privileged)
        else:
            self.policy.reset(ctx, obs)
        step, world = ctx.step, privileged.world
        b = world.bodies
        self._ids = {"mask_ref": [b.get(step.ref.id)] if step.ref is not None else [],
                     "mask_str": [b[x.id] for x in step.before if x.id in b],
                     "mask_grip": [world.robot.body],
                     "mask_tgt": [b.get(step.tgt.id)]}
        self._centre = None
        if self.zoom and self.zoom_source == "workspace":
            frame = obs.frames[self.recorder.views[0]]
            ref = body_mask(frame.seg, self._ids["mask_ref"])
            c = mask_centroid_px(ref)
            if c is None:  # the reference is hidden: the image centre (the policy has no better guess either)
                c = np.array([frame.rgb.shape[1] / 2.0, frame.rgb.shape[0] / 2.0])
            self._centre = noisy_centre(c, self.rng, self.zoom_noise_px)

    def act(self, obs):
        action = self.policy.act(obs)
        if not getattr(self.policy, "handed_over", True):  # the coarse approach's carry: not the expert's skill
            return action
        if not getattr(self.policy, "recording", True):  # a takeover's learned cycles (data.takeover)
            return action
        masks = None
        if self.masks:
            seg = obs.frames[self.recorder.views[0]].seg
            masks = {k: body_mask(seg, ids) for k, ids in self._ids.items()}
            masks["mask_ref"] &= masks["mask_str"]
        # a DART expert executes a perturbed action but labels the planned one: record the label
        label = getattr(self.policy, "label", None)
        extra = None
        if self.zoom and self.zoom_source == "look":  # kept by the look approach at its hand-over
            # the pose the window was taken at: a takeover's first recorded cycle is elsewhere (data.takeover)
            extra = {"zoom_rgb": self.policy.look_rgb,
                     "look_xy_m": np.asarray(self.policy.look_xy_m, dtype=np.float32),
                     "look_pose": np.asarray(self.policy.look_pose, dtype=np.float32)}
        elif self.zoom and self.zoom_source == "wrist":
            extra = {"zoom_rgb": wrist_zoom(obs.frames["wrist_hi"].rgb, obs.frames["wrist"].rgb.shape[0])}
        elif self.zoom:
            extra = {"zoom_rgb": zoom_crop(obs.frames["workspace_hi"].rgb, self._centre, self.zoom, DEFAULT_SIZE)}
        self.recorder.add(obs.frames, obs.proprio, label if label is not None else action, masks, extra)
        return action
