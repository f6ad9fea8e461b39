"""The tau-conditioned diffusion policy (and its GI-DP variant): training loss and action-chunk inference."""

from __future__ import annotations

import warnings
from pathlib import Path
from typing import Any, Mapping, Sequence

import numpy as np
import torch
import torch.nn.functional as F
from torch import nn

from brickcraft.skills.proprio import ProprioView

from .conditioning import ObservationConditioner, proprio_features, quat_xyzw_to_yaw
from .config import DiffusionPolicyConfig
from .ema import EMA
from .model import ConditionalUnet1D
from .normalizer import MinMaxNormalizer
from .scheduler import DDIMScheduler
from .target_head import TargetHead, augment_views

IMAGE_KEYS = ("ws_rgb", "wrist_rgb", "zoom_rgb", "goal_rgb")


class DiffusionPolicy(nn.Module):
    """Observation (2 steps) -> chunk of future actions, by DDIM denoising with a FiLM-conditioned 1D U-Net.

    Actions are ``float[A]`` = ee_pos_m(3), yaw_rad(1), gripper(1) by default. With ``action_frame: relative``
    (default) the network's targets are position and yaw relative to the end-effector pose of the current
    observation step (:meth:`to_policy_frame`); every public method takes and returns world-frame actions. The predicted sequence
    covers steps ``t - obs_horizon + 1 ... t - obs_horizon + pred_horizon``; ``predict_action`` returns the
    ``action_horizon`` steps starting at the current step ``t``.

    Attributes:
        config: the validated :class:`DiffusionPolicyConfig`.
        nets: ``obs`` (:class:`ObservationConditioner`) and ``unet`` (:class:`ConditionalUnet1D`), trained.
        ema: :class:`EMA` of ``nets`` (used for inference) or None.
        action_normalizer, proprio_normalizer: min-max normalizers (buffers, in the state_dict).
        data_signature: signature of the data the normalizers were fitted on ("" until fitted).
    """

    def __init__(self, config: DiffusionPolicyConfig | None = None) -> None:
        super().__init__()
        self.config = (config or DiffusionPolicyConfig()).validate()
        cfg = self.config
        with torch.random.fork_rng(devices=[]):
            torch.manual_seed(cfg.seed)
            obs = ObservationConditioner(cfg)
            unet = ConditionalUnet1D(cfg.action_dim, obs.cond_dim, list(cfg.unet.down_dims), cfg.unet.kernel_size,
                                     cfg.unet.n_groups, cfg.unet.step_embed_dim)
            nets = {"obs": obs, "unet": unet}
            if cfg.target_head.enabled:
                nets["target"] = TargetHead(cfg.target_head)
        self.nets = nn.ModuleDict(nets)
        self.action_normalizer = MinMaxNormalizer(cfg.action_dim, soft=list(cfg.action_soft_m) or None,
                                                  centre=list(cfg.action_soft_centre_m) or None)
        self.proprio_normalizer = MinMaxNormalizer(cfg.proprio_dim)
        e = cfg.ema
        self.ema = EMA(self.nets, e.inv_gamma, e.power, e.min_decay, e.max_decay, e.update_after_step) \
            if e.enabled else None
        s = cfg.scheduler
        self.scheduler = DDIMScheduler(s.num_train_steps, s.num_inference_steps, s.clip_sample, s.eta)
        self.data_signature = ""
        self.checkpoint_extra: dict[str, Any] = {}
        self._noise = torch.Generator().manual_seed(cfg.seed)
        #: frozen TorchScript traces of the inference U-Net per batch size (None: eager; see freeze_for_inference)
        self._frozen_unets: dict[int, torch.jit.ScriptModule] | None = None

    def freeze_for_inference(self, enabled: bool = True) -> None:
        """Sample through a frozen TorchScript trace of the inference U-Net (one per batch size, made on first use)
        with oneDNN convolutions, instead of the eager module.

        The chunks are the same up to float rounding (about 1e-6 in normalized units); on one core a four-sample
        chunk takes about 40 % less time (``recipes/bench_policy.yaml`` times both). The trace holds a copy of
        the weights as they are at its first use, so it is for a policy that is no longer trained:
        :meth:`compute_loss` drops the traces.
        """
        if not enabled:
            self._frozen_unets = None
        elif self._frozen_unets is None:  # already frozen: keep the traces made so far
            self._frozen_unets = {}

    def _sampling_unet(self, unet: nn.Module, shape: tuple[int, int, int], cond: torch.Tensor):
        """The U-Net callable the sampler runs for chains ``float[shape]`` under ``cond``, and whether oneDNN is on."""
        if self._frozen_unets is None:
            # as before the traces: oneDNN off for the eager module (then measured faster for its tiny convolutions)
            return unet, False
        k = int(shape[0])
        if k not in self._frozen_unets:
            x, t = torch.zeros(shape), torch.zeros(k, dtype=torch.long)  # example inputs of the trace
            # torch 2.13 marks TorchScript deprecated but keeps it; the pinned version is what runs here. The trace
            # is of fixed shapes (one per batch size), which is what its shape warnings are about.
            with torch.no_grad(), warnings.catch_warnings():
                warnings.simplefilter("ignore", DeprecationWarning)
                warnings.simplefilter("ignore", torch.jit.TracerWarning)
                traced = torch.jit.trace(unet, (x, t, cond), check_trace=False)
                self._frozen_unets[k] = torch.jit.freeze(traced.eval())
        return self._frozen_unets[k], True

    def _denoise(self, unet: nn.Module, cond: torch.Tensor, k: int, generator: torch.Generator,
                 noise_scale: float | Sequence[float] = 1.0) -> torch.Tensor:
        """``k`` DDIM chains ``float[k, pred_horizon, A]`` (normalized) conditioned on ``cond: float[k, G]``."""
        cfg = self.config
        shape = (k, cfg.pred_horizon, cfg.action_dim)
        mkldnn = torch.backends.mkldnn.enabled
        try:
            torch.backends.mkldnn.enabled = True
            net, use_mkldnn = self._sampling_unet(unet, shape, cond)
            torch.backends.mkldnn.enabled = use_mkldnn
            return self.scheduler.sample(lambda x_t, t: net(x_t, t, cond), shape, generator=generator,
                                         noise_scale=noise_scale)
        finally:
            torch.backends.mkldnn.enabled = mkldnn

    def set_inference_steps(self, steps: int = 0) -> None:
        """Sample with ``steps`` DDIM steps from now on (0: the config's ``scheduler.num_inference_steps``); the
        trained network is the same, only the sampling schedule is coarser or finer."""
        s = self.config.scheduler
        n = int(steps) or int(s.num_inference_steps)
        if not 1 <= n <= s.num_train_steps:
            raise ValueError(f"inference steps must be in [1, {s.num_train_steps}] (or 0 = the config's), got {steps}")
        self.scheduler = DDIMScheduler(s.num_train_steps, n, s.clip_sample, s.eta)

    # ----------------------------------------------------------------------------------------------- frames
    @staticmethod
    def _base_pose(proprio_raw: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """EE position ``float[..., 3]`` and yaw ``float[...]`` (rad) of raw proprio ``float[..., 11]``."""
        p = ProprioView(np.asarray(proprio_raw, dtype=np.float64))
        return p.ee_pos_m, quat_xyzw_to_yaw(p.ee_quat_xyzw)

    def to_policy_frame(self, action: np.ndarray, proprio_now: np.ndarray) -> np.ndarray:
        """World-frame ``action: float[B, T, A]`` -> the network's frame, given the current raw proprio ``[B, 11]``.

        ``relative``: xyz minus the current EE position, yaw minus the current EE yaw (wrapped to [-pi, pi));
        other dimensions unchanged. ``absolute``: unchanged. ``absolute_pos``: only the yaw made relative.
        """
        a = np.array(action, dtype=np.float64, copy=True)
        if self.config.action_frame == "absolute":
            return a.astype(np.float32)
        pos, yaw = self._base_pose(proprio_now)
        if self.config.action_frame == "relative":
            a[..., :3] -= pos[..., None, :]
        a[..., 3] = (a[..., 3] - yaw[..., None] + np.pi) % (2 * np.pi) - np.pi
        return a.astype(np.float32)

    def from_policy_frame(self, action: np.ndarray, proprio_now: np.ndarray) -> np.ndarray:
        """Inverse of :meth:`to_policy_frame`: the network's ``float[B, T, A]`` -> world-frame actions."""
        a = np.array(action, dtype=np.float64, copy=True)
        if self.config.action_frame == "absolute":
            return a.astype(np.float32)
        pos, yaw = self._base_pose(proprio_now)
        if self.config.action_frame == "relative":
            a[..., :3] += pos[..., None, :]
        a[..., 3] = (a[..., 3] + yaw[..., None] + np.pi) % (2 * np.pi) - np.pi
        return a.astype(np.float32)

    # ----------------------------------------------------------------------------------------------- data
    def fit_normalizers(self, actions: np.ndarray, proprio_raw: np.ndarray, data_signature: str = "") -> None:
        """Fit min-max ranges on training actions ``float[N, A]`` *in the policy frame* (for ``relative``:
        :meth:`to_policy_frame` of the training chunks) and raw ``proprio: float[N, 11]``."""
        actions = np.asarray(actions, dtype=np.float32).reshape(-1, self.config.action_dim)
        self.action_normalizer.fit(actions)
        self.proprio_normalizer.fit(proprio_features(proprio_raw, self.config.proprio_rotation))
        self.data_signature = data_signature

    def _obs_tensors(self, obs: Mapping[str, Any]) -> dict[str, torch.Tensor]:
        """Batched raw observation arrays -> tensors the conditioner takes (proprio converted + normalized)."""
        out: dict[str, torch.Tensor] = {}
        for key in IMAGE_KEYS:
            if key in obs and obs[key] is not None:
                arr = torch.as_tensor(np.asarray(obs[key]))
                if arr.dtype != torch.uint8:
                    raise TypeError(f"obs[{key!r}] must be uint8 RGB, got {arr.dtype}")
                out[key] = arr
        feats = proprio_features(np.asarray(obs["proprio"]), self.config.proprio_rotation)
        out["proprio"] = self.proprio_normalizer.normalize(torch.from_numpy(feats))
        if "tau" in obs and obs["tau"] is not None:
            out["tau"] = torch.as_tensor(np.asarray(obs["tau"]), dtype=torch.long)
        return out

    # ----------------------------------------------------------------------------------------------- training
    def compute_loss(self, batch: Mapping[str, Any], generator: torch.Generator | None = None) -> torch.Tensor:
        """Epsilon-prediction MSE on a batch (scalar tensor with grad through ``nets``).

        ``batch``: ``ws_rgb, wrist_rgb: uint8[B, To, H, W, 3]``, ``proprio: float[B, To, 11]`` (raw),
        ``action: float[B, Tp, A]`` (raw), ``tau: int[B, 6]`` (brickcraft), ``goal_rgb: uint8[B, H, W, 3]`` (gi_dp).
        """
        cfg = self.config
        if self._frozen_unets:
            self._frozen_unets.clear()  # traces hold the weights of their first use; training changes them
        raw = np.asarray(batch["action"])
        if raw.shape[1:] != (cfg.pred_horizon, cfg.action_dim):
            raise ValueError(f"batch['action'] must be [B, {cfg.pred_horizon}, {cfg.action_dim}], "
                             f"got {tuple(raw.shape)}")
        action = torch.from_numpy(self.to_policy_frame(raw, np.asarray(batch["proprio"])[:, -1]))
        x0 = self.action_normalizer.normalize(action)
        cond = self.nets["obs"](self._obs_tensors(batch), generator=generator)
        b = x0.shape[0]
        noise = torch.randn(x0.shape, generator=generator)
        t = torch.randint(0, self.scheduler.num_train_steps, (b,), generator=generator)
        x_t = self.scheduler.add_noise(x0, noise, t)
        loss = F.mse_loss(self.nets["unet"](x_t, t, cond), noise)
        if cfg.target_head.enabled:
            loss = loss + cfg.target_head.loss_weight * self._target_loss(batch, generator)
        return loss

    def _target_loss(self, batch: Mapping[str, Any], generator: torch.Generator | None) -> torch.Tensor:
        """The target head's loss on the first ``target_head.batch`` samples' top views, augmented (labels alike)."""
        th = self.config.target_head
        missing = [k for k in ("ref_xy_m", "ref_cond") if k not in batch]
        if missing:
            raise KeyError(f"target_head needs batch{missing} (float[B, 2] and float[B, 4]; train on "
                           f"look_frame='target')")
        n = min(th.batch, len(batch["ref_xy_m"]))
        views, labels, cond = augment_views(np.asarray(batch["zoom_rgb"])[:n, -1], np.asarray(batch["ref_xy_m"])[:n],
                                            np.asarray(batch["ref_cond"])[:n], th.max_shift_px, th.m_per_px, generator)
        return self.nets["target"].loss(torch.from_numpy(np.ascontiguousarray(views)), torch.from_numpy(cond),
                                        torch.from_numpy(labels))

    def update_ema(self) -> None:
        """Blend the current weights into the EMA (call after each optimiser step)."""
        if self.ema is not None:
            self.ema.update(self.nets)

    # ----------------------------------------------------------------------------------------------- inference
    def inference_nets(self) -> nn.ModuleDict:
        """The weights used at inference: the EMA average when enabled."""
        return self.ema.averaged if self.ema is not None else self.nets  # type: ignore[return-value]

    @torch.inference_mode()
    def predict_reference_xy_m(self, top_rgb: np.ndarray, cond: np.ndarray) -> np.ndarray:
        """The target head's reference centre ``float[2]`` (m) relative to the centre of one top view
        ``uint8[H,W,3]``, given its ``cond: float[4]`` (:func:`.target_head.reference_cond`; inference weights;
        ValueError without a target head)."""
        if not self.config.target_head.enabled:
            raise ValueError("predict_reference_xy_m: this policy has no target head (target_head.enabled is false)")
        head = self.inference_nets()["target"]
        was = head.training
        head.eval()
        try:
            view = torch.as_tensor(np.asarray(top_rgb, dtype=np.uint8)[None])
            c = torch.as_tensor(np.asarray(cond, dtype=np.float32).reshape(1, -1))
            return head(view, c)[0].numpy().astype(np.float64)
        finally:
            head.train(was)

    @torch.inference_mode()
    def predict_action_sequence(self, obs: Mapping[str, Any], seed: int | None = None) -> np.ndarray:
        """Full denoised sequence ``float32[B, pred_horizon, A]`` (world frame, raw units) for a batched observation."""
        cfg = self.config
        nets = self.inference_nets()
        was_training = nets.training
        nets.eval()
        try:
            gen = self._noise if seed is None else torch.Generator().manual_seed(int(seed))
            cond = nets["obs"](self._obs_tensors(obs))
            x = self._denoise(nets["unet"], cond, int(cond.shape[0]), gen)
            seq = self.action_normalizer.unnormalize(x).numpy()
            return self.from_policy_frame(seq, np.asarray(obs["proprio"])[:, -1])
        finally:
            nets.train(was_training)

    @torch.inference_mode()
    def predict_action_samples(self, obs: Mapping[str, Any], num_samples: int, seed: int | None = None,
                               noise_scale: float | Sequence[float] = 1.0) -> np.ndarray:
        """``num_samples`` chunks ``float32[K, action_horizon, A]`` for one (unbatched) observation.

        ``noise_scale`` scales the initial noise (sampling temperature; one number or one per action dimension;
        see ``DDIMScheduler.sample``).

        The observation is encoded once and the K chains are denoised as one batch from independent noise, so K
        samples cost one encoder pass plus a K-wide U-Net batch (``LearnedPolicy`` takes their per-step median).
        """
        cfg = self.config
        k = int(num_samples)
        if k < 1:
            raise ValueError(f"num_samples must be >= 1, got {num_samples}")
        batched = {key: (None if v is None else np.asarray(v)[None]) for key, v in obs.items()}
        nets = self.inference_nets()
        was_training = nets.training
        nets.eval()
        try:
            gen = self._noise if seed is None else torch.Generator().manual_seed(int(seed))
            cond = nets["obs"](self._obs_tensors(batched)).repeat(k, 1)
            x = self._denoise(nets["unet"], cond, k, gen, noise_scale)
            seq = self.action_normalizer.unnormalize(x).numpy()
            now = np.repeat(np.asarray(batched["proprio"])[:, -1], k, axis=0)
            seq = self.from_policy_frame(seq, now)
        finally:
            nets.train(was_training)
        start = cfg.obs_horizon - 1
        return seq[:, start:start + cfg.action_horizon]

    def predict_action(self, obs: Mapping[str, Any], seed: int | None = None) -> np.ndarray:
        """The action chunk to execute: ``float32[action_horizon, A]`` (or ``[B, action_horizon, A]`` if batched).

        ``obs``: ``ws_rgb, wrist_rgb: uint8[To, H, W, 3]``, ``proprio: float[To, 11]`` (raw, oldest first),
        ``tau: int[6]`` (brickcraft) and ``goal_rgb: uint8[H, W, 3]`` (gi_dp); a leading batch axis is allowed.
        ``seed`` fixes the initial noise; None draws from the policy's own stream (seeded by ``config.seed``).
        """
        proprio = np.asarray(obs["proprio"])
        batched = proprio.ndim == 3
        if not batched:
            obs = {k: (None if v is None else np.asarray(v)[None]) for k, v in obs.items()}
        seq = self.predict_action_sequence(obs, seed=seed)
        start = self.config.obs_horizon - 1
        chunk = seq[:, start:start + self.config.action_horizon]
        return chunk if batched else chunk[0]

    # ----------------------------------------------------------------------------------------------- checkpoints
    def save_checkpoint(self, path: str | Path, extra: dict[str, Any] | None = None) -> Path:
        """Atomically write a checkpoint that alone rebuilds this policy (see :mod:`.checkpoint`)."""
        from .checkpoint import save_checkpoint

        return save_checkpoint(self, path, extra)

    @classmethod
    def load_checkpoint(cls, path: str | Path, expect_config: DiffusionPolicyConfig | dict | None = None
                        ) -> "DiffusionPolicy":
        """Rebuild a policy from a checkpoint; refuses one whose config differs from ``expect_config``."""
        from .checkpoint import load_checkpoint

        return load_checkpoint(path, expect_config)
