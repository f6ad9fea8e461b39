"""The global condition: image features, proprioception and the task encoding tau (or a goal image).

Condition layout (``float[B, G]``)::

    [ws_feat(t-1), wrist_feat(t-1), proprio(t-1), ws_feat(t), wrist_feat(t), proprio(t)]  (obs_horizon = 2)
    + tau_emb(32)        for variant brickcraft
    + goal_feat          for variant gi_dp (no tau; the workspace view is the raw frame, not a situated manual)
"""

from __future__ import annotations

import numpy as np
import torch
from torch import nn

from brickcraft.skills.proprio import ProprioView

from .config import DiffusionPolicyConfig, TauConfig
from .encoders import ImageEncoder

TAU_DIM = 6
"""tau = (tx, ty, tz, ttheta, ref_is_2x4, tgt_is_2x4)."""


def quat_xyzw_to_yaw(quat: np.ndarray) -> np.ndarray:
    """Yaw (rad) about +z of unit quaternions ``float[..., 4]`` (x, y, z, w): atan2(R[1,0], R[0,0])."""
    x, y, z, w = (quat[..., i] for i in range(4))
    return np.arctan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))


def proprio_features(raw: np.ndarray, rotation: str = "yaw") -> np.ndarray:
    """Raw proprio ``float[..., 11]`` (:data:`~brickcraft.skills.proprio.PROPRIO_LAYOUT`) -> network
    features ``float32[..., 9 or 11]``.

    ``yaw`` replaces the quaternion by (sin yaw, cos yaw) (no double-cover ambiguity); ``quat`` keeps it
    (sign-canonicalised to w >= 0). Position, gripper opening and wrist force pass through in that order.
    """
    p = ProprioView(np.asarray(raw, dtype=np.float64))  # raises on a wrong width
    quat = p.ee_quat_xyzw
    if rotation == "yaw":
        yaw = quat_xyzw_to_yaw(quat)
        rot = np.stack([np.sin(yaw), np.cos(yaw)], axis=-1)
    elif rotation == "quat":
        rot = np.where(quat[..., 3:4] < 0, -quat, quat)
    else:
        raise ValueError(f"proprio rotation must be 'yaw' or 'quat', got {rotation!r}")
    parts = [p.ee_pos_m, rot, p.field("gripper_opening_m"), p.wrist_force_n]
    return np.concatenate(parts, axis=-1).astype(np.float32)


class TauEncoder(nn.Module):
    """``long[B, 6]`` tau -> ``float[B, out_dim]``: one embedding table per component, concatenated, then an MLP."""

    def __init__(self, cfg: TauConfig) -> None:
        super().__init__()
        m = cfg.max_offset
        self.max_offset = m
        sizes = [2 * m + 1] * 3 + [4, 2, 2]
        self.tables = nn.ModuleList([nn.Embedding(n, cfg.embed_dim) for n in sizes])
        self.mlp = nn.Sequential(nn.Linear(TAU_DIM * cfg.embed_dim, cfg.hidden_dim), nn.Mish(),
                                 nn.Linear(cfg.hidden_dim, cfg.out_dim))
        self.out_dim = cfg.out_dim

    def indices(self, tau: torch.Tensor) -> torch.Tensor:
        """Table indices of ``tau: long[B, 6]``; raises ValueError on values out of range."""
        if tau.dim() != 2 or tau.shape[1] != TAU_DIM:
            raise ValueError("tau must be int[B, 6] (tx, ty, tz, ttheta, ref_is_2x4, tgt_is_2x4), "
                             f"got {tuple(tau.shape)}")
        tau = tau.long()
        m = self.max_offset
        off = tau[:, :3]
        if (off.abs() > m).any():
            raise ValueError(f"tau offsets {off.tolist()} exceed tau.max_offset={m}")
        flags = tau[:, 4:]
        if ((flags != 0) & (flags != 1)).any():
            raise ValueError(f"tau shape flags must be 0 or 1, got {flags.tolist()}")
        return torch.cat([off + m, (tau[:, 3:4] % 4), flags], dim=1)

    def forward(self, tau: torch.Tensor) -> torch.Tensor:
        idx = self.indices(tau)
        parts = [table(idx[:, i]) for i, table in enumerate(self.tables)]
        return self.mlp(torch.cat(parts, dim=-1))


class ObservationConditioner(nn.Module):
    """Builds the U-Net's global condition from an observation batch.

    Separate encoder instances for the workspace view (situated manual), the wrist view and (GI-DP) the goal.
    """

    def __init__(self, cfg: DiffusionPolicyConfig) -> None:
        super().__init__()
        self.cfg = cfg
        self.ws_encoder = ImageEncoder(cfg.encoder) if cfg.use_workspace else None
        self.wrist_encoder = ImageEncoder(cfg.encoder)
        self.zoom_encoder = ImageEncoder(cfg.encoder) if getattr(cfg, "use_zoom", False) else None
        self.goal_encoder = ImageEncoder(cfg.encoder) if cfg.use_goal else None
        self.tau_encoder = TauEncoder(cfg.tau) if cfg.use_tau else None
        views = 1 + int(bool(cfg.use_workspace)) + int(self.zoom_encoder is not None)
        per_step = cfg.encoder.feature_dim * views + cfg.proprio_dim
        self.cond_dim = per_step * cfg.obs_horizon
        if self.tau_encoder is not None:
            self.cond_dim += self.tau_encoder.out_dim
        if self.goal_encoder is not None:
            self.cond_dim += cfg.encoder.feature_dim

    def forward(self, obs: dict[str, torch.Tensor], generator: torch.Generator | None = None) -> torch.Tensor:
        """``obs``: ``ws_rgb, wrist_rgb: uint8[B, To, H, W, 3]``, ``proprio: float[B, To, P]`` (normalized),
        ``tau: long[B, 6]`` (brickcraft), ``goal_rgb: uint8[B, H, W, 3]`` (gi_dp) -> ``float[B, cond_dim]``."""
        to = self.cfg.obs_horizon
        proprio = obs["proprio"]
        b = proprio.shape[0]
        if proprio.shape[1:] != (to, self.cfg.proprio_dim):
            raise ValueError(f"proprio must be [B, {to}, {self.cfg.proprio_dim}], got {tuple(proprio.shape)}")
        feats = []
        if self.ws_encoder is not None:
            feats.append(self._encode_steps(self.ws_encoder, obs, "ws_rgb", b, generator))
        feats.append(self._encode_steps(self.wrist_encoder, obs, "wrist_rgb", b, generator))
        if self.zoom_encoder is not None:
            if "zoom_rgb" not in obs:
                raise KeyError("use_zoom needs obs['zoom_rgb'] (uint8[To, H, W, 3] per sample)")
            feats.append(self._encode_steps(self.zoom_encoder, obs, "zoom_rgb", b, generator))
        feats.append(proprio.float())
        cond = [torch.cat(feats, dim=-1).reshape(b, -1)]
        if self.tau_encoder is not None:
            if "tau" not in obs:
                raise KeyError("variant 'brickcraft' needs obs['tau'] (int[6] per sample)")
            cond.append(self.tau_encoder(obs["tau"]))
        if self.goal_encoder is not None:
            if "goal_rgb" not in obs:
                raise KeyError("variant 'gi_dp' needs obs['goal_rgb'] (uint8[H, W, 3] per sample)")
            cond.append(self.goal_encoder(obs["goal_rgb"], generator=generator))
        return torch.cat(cond, dim=-1)

    def _encode_steps(self, encoder: ImageEncoder, obs: dict[str, torch.Tensor], key: str, b: int,
                      generator: torch.Generator | None) -> torch.Tensor:
        images = obs[key]
        to = self.cfg.obs_horizon
        if images.dim() != 5 or images.shape[:2] != (b, to) or images.shape[-1] != 3:
            raise ValueError(f"obs[{key!r}] must be uint8[B={b}, {to}, H, W, 3], got {tuple(images.shape)}")
        flat = images.reshape(b * to, *images.shape[2:])
        return encoder(flat, group=to, generator=generator).reshape(b, to, -1)
