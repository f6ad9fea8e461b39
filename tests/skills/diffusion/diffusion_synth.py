"""Tiny policy configs and synthetic episodes for the diffusion-policy tests (helpers, not tests)."""

from __future__ import annotations

import numpy as np

from brickcraft.skills.diffusion import DiffusionPolicyConfig, EncoderConfig, TauConfig, UNetConfig

IMG = 24


def tiny_config(**overrides) -> DiffusionPolicyConfig:
    """A policy small enough to train a few hundred steps in seconds (same code path as the real ones)."""
    cfg = DiffusionPolicyConfig(
        encoder=EncoderConfig(name="small", resize=IMG, crop=IMG, shift_px=2, feature_dim=16, channels=[8, 16],
                              strides=[2, 2], keypoints=8),
        tau=TauConfig(max_offset=4, embed_dim=8, hidden_dim=32, out_dim=32),
        unet=UNetConfig(down_dims=[32, 64], kernel_size=3, n_groups=4, step_embed_dim=16),
        **overrides)
    return cfg.validate()


def yaw_quat(yaw: np.ndarray) -> np.ndarray:
    """Gripper pointing down (roll = pi) turned by ``yaw`` about +z, as xyzw quaternions ``[..., 4]``."""
    half = yaw / 2
    # q = Rz(yaw) * Rx(pi) = (cos(h) i + sin(h) j + 0 k, 0) in xyzw.
    return np.stack([np.cos(half), np.sin(half), np.zeros_like(half), np.zeros_like(half)], axis=-1)


def synthetic_episode(tau: list[int], steps: int = 20, seed: int = 0, goal: bool = False,
                      tau_only: bool = False) -> dict:
    """An episode whose actions depend only on tau: the EE moves from a fixed start by 2 cm per tau_x unit,
    rises by tau_z + 1 layers, turns by tau_theta quarter turns and closes the gripper halfway. ``y`` is constant
    (a constant action dimension). Images carry no tau information (random texture, same for every tau).

    ``tau_only``: the action is the final pose at every step and the proprio is noise, so tau is the only
    information about the action."""
    rng = np.random.default_rng(seed)
    s = np.linspace(0.0, 1.0, steps)[:, None]
    tx, _, tz, tth = tau[:4]
    start = np.array([0.40, 0.00, 0.10])
    delta = np.array([0.02 * tx, 0.0, 0.0192 * (tz + 1)])
    pos = start + s * delta
    yaw = (s[:, 0] * tth * np.pi / 2).astype(np.float64)
    grip = (s[:, 0] > 0.5).astype(np.float64)
    action = np.concatenate([pos, yaw[:, None], grip[:, None]], axis=1)
    if tau_only:
        action = np.repeat(action[-1:], steps, axis=0)
        pos = start + rng.normal(0, 0.01, pos.shape)
        yaw, grip = rng.normal(0, 0.1, steps), rng.uniform(0, 1, steps)
    proprio = np.concatenate([pos + rng.normal(0, 1e-3, pos.shape), yaw_quat(yaw), grip[:, None],
                              rng.normal(0, 0.1, (steps, 3))], axis=1)
    ws = rng.integers(0, 255, (steps, IMG, IMG, 3), dtype=np.uint8)
    wrist = rng.integers(0, 255, (steps, IMG, IMG, 3), dtype=np.uint8)
    ep = {"ws_rgb": ws, "wrist_rgb": wrist, "proprio": proprio, "action": action, "tau": np.array(tau)}
    if goal:
        ep["goal_rgb"] = np.full((IMG, IMG, 3), 40 * (tx + 4), dtype=np.uint8)
    return ep


TAU_A = [2, 0, 0, 0, 1, 0]
TAU_B = [-2, 0, 1, 1, 0, 1]


def obs_from_episode(ep: dict, current: int, obs_horizon: int = 2) -> dict:
    """The observation at step ``current`` (oldest first, edge-padded)."""
    idx = np.clip(np.arange(current - obs_horizon + 1, current + 1), 0, len(ep["action"]) - 1)
    obs = {"ws_rgb": ep["ws_rgb"][idx], "wrist_rgb": ep["wrist_rgb"][idx], "proprio": ep["proprio"][idx],
           "tau": ep["tau"]}
    if "goal_rgb" in ep:
        obs["goal_rgb"] = ep["goal_rgb"]
    return obs
