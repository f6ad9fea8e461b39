"""Training loop: AdamW + warmup/cosine LR, EMA, progress callback, loss-curve PNG, checkpoints, resume.

Every step's randomness (batch choice, crops, noise, diffusion steps) is seeded by ``(seed, step)``, so a run
resumed from a checkpoint continues exactly as the uninterrupted run would have.
"""

from __future__ import annotations

import logging
import math
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Iterable

import numpy as np
import torch

from .checkpoint import CheckpointConfigMismatch, read_checkpoint
from .config import config_diff, config_from_dict, config_to_dict
from .dataset import EpisodeDataset, SequenceSampler
from .policy import DiffusionPolicy
from brickcraft.viz.figures import save_figure

log = logging.getLogger(__name__)

ProgressFn = Callable[[int, int, float], None]
"""``progress(step_done, total_steps, loss)``, called after every optimisation step."""


@dataclass
class TrainConfig:
    """Optimisation settings.

    Attributes:
        steps: optimisation steps in total (a resumed run continues up to this).
        batch_size: samples per step.
        lr: peak AdamW learning rate; warmup is linear, then cosine decay to 0 at ``steps``.
        weight_decay, betas: AdamW.
        warmup_steps: linear warmup length.
        grad_clip: max gradient norm (0 = off).
        seed: seeds batch sampling, augmentation and noise (per step).
        checkpoint_every: write ``checkpoints/latest.pt`` every this many steps (0 = only at the end).
        plot_every: redraw ``loss_curve.png`` every this many steps (0 = only at the end).
        num_threads: torch intra-op threads (0 = leave torch's default).
        resize_images: resize the dataset's images to ``encoder.resize`` once before training.
    """

    steps: int = 20000
    batch_size: int = 64
    lr: float = 1e-4
    weight_decay: float = 1e-6
    betas: list[float] = field(default_factory=lambda: [0.95, 0.999])
    warmup_steps: int = 500
    grad_clip: float = 1.0
    seed: int = 0
    checkpoint_every: int = 1000
    plot_every: int = 1000
    num_threads: int = 0
    resize_images: bool = True


@dataclass
class TrainResult:
    """What a training run produced."""

    checkpoint: Path
    steps: int
    losses: list[float]
    loss_curve_png: Path
    samples_per_s: float


def lr_factor(step: int, warmup: int, total: int) -> float:
    """Multiplier of the peak LR at ``step``: linear warmup then half-cosine to 0 at ``total``."""
    if warmup > 0 and step < warmup:
        return (step + 1) / warmup
    span = max(1, total - warmup)
    progress = min(1.0, (step - warmup) / span)
    return 0.5 * (1.0 + math.cos(math.pi * progress))


def save_loss_curve(losses: list[float], path: Path, title: str = "diffusion policy training") -> Path:
    """Plot per-step losses (and a moving average) to a PNG, atomically."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    path.parent.mkdir(parents=True, exist_ok=True)
    fig, ax = plt.subplots(figsize=(6, 3.5), dpi=100)
    steps = np.arange(1, len(losses) + 1)
    ax.plot(steps, losses, lw=0.5, alpha=0.4, label="loss")
    if len(losses) >= 5:
        k = max(5, len(losses) // 50)
        smooth = np.convolve(losses, np.ones(k) / k, mode="valid")
        ax.plot(steps[k - 1:], smooth, lw=1.5, label=f"mean of {k}")
    ax.set_yscale("log")
    ax.set_xlabel("step")
    ax.set_ylabel("epsilon MSE")
    ax.set_title(title)
    ax.legend()
    fig.tight_layout()
    return save_figure(fig, path)


def _step_generators(seed: int, step: int) -> tuple[np.random.Generator, torch.Generator]:
    return np.random.default_rng([seed, step]), torch.Generator().manual_seed(seed * 1_000_003 + step)


def train_policy(policy: DiffusionPolicy, dataset: EpisodeDataset, cfg: TrainConfig, out_dir: str | Path,
                 progress: ProgressFn | None = None, resume_from: str | Path | None = None,
                 wrap_steps: Callable[[range], Iterable[int]] | None = None,
                 on_checkpoint: Callable[[int, DiffusionPolicy, Path], None] | None = None) -> TrainResult:
    """Train ``policy`` on ``dataset``; write checkpoints and the loss curve under ``out_dir``.

    Args:
        policy: a fresh policy (normalizers are fitted here) or the one to resume into.
        dataset: episodes; images are resized to ``encoder.resize`` once when ``cfg.resize_images``.
        cfg: optimisation settings.
        out_dir: gets ``checkpoints/latest.pt``, ``policy.pt`` (final) and ``loss_curve.png``.
        progress: called after every step with (step_done, total, loss).
        resume_from: a ``latest.pt`` written by an earlier call; its config and data signature must match.
        wrap_steps: wraps the step range (e.g. a progress-bar iterator such as ``ctx.progress``).
        on_checkpoint: called after each periodic checkpoint with (step, policy, path) (e.g. small rollouts).

    Returns:
        :class:`TrainResult`.
    """
    out_dir = Path(out_dir)
    ckpt_dir = out_dir / "checkpoints"
    if cfg.num_threads > 0:
        torch.set_num_threads(cfg.num_threads)
    pcfg = policy.config
    if pcfg.use_goal and not dataset.has_goal:
        raise ValueError("variant 'gi_dp' trains on goal images, but some episodes have no 'goal_rgb'")
    data_sig = dataset.signature()
    if cfg.resize_images:
        dataset = dataset.resized(pcfg.encoder.resize)
    sampler = SequenceSampler(dataset, pcfg.obs_horizon, pcfg.pred_horizon)
    optimizer = torch.optim.AdamW(policy.nets.parameters(), lr=cfg.lr, betas=tuple(cfg.betas),
                                  weight_decay=cfg.weight_decay)
    schedule = torch.optim.lr_scheduler.LambdaLR(
        optimizer, lambda s: lr_factor(s, cfg.warmup_steps, cfg.steps))
    losses: list[float] = []
    start = 0
    if resume_from is not None:
        start, losses = _resume(policy, optimizer, schedule, Path(resume_from), data_sig, cfg)
        log.info("resumed from %s at step %d", resume_from, start)
    else:
        chunks, now = sampler.all_action_chunks()
        framed = policy.to_policy_frame(chunks, now).reshape(-1, pcfg.action_dim)
        policy.fit_normalizers(framed, dataset.all_proprio(), data_signature=data_sig)

    def extra(step: int) -> dict:
        return {"step": step, "losses": list(losses), "optimizer": optimizer.state_dict(),
                "lr_schedule": schedule.state_dict(), "train_config": config_to_dict(cfg),
                "num_samples": len(sampler)}

    latest = ckpt_dir / "latest.pt"
    curve = out_dir / "loss_curve.png"
    steps: Iterable[int] = range(start, cfg.steps)
    if wrap_steps is not None:
        steps = wrap_steps(steps)  # type: ignore[arg-type]
    policy.train()
    t0, done, hook_s = time.perf_counter(), 0, 0.0
    for step in steps:
        rng, gen = _step_generators(cfg.seed, step)
        batch = sampler.batch(rng.integers(0, len(sampler), cfg.batch_size))
        loss = policy.compute_loss(batch, generator=gen)
        optimizer.zero_grad(set_to_none=True)
        loss.backward()
        if cfg.grad_clip > 0:
            torch.nn.utils.clip_grad_norm_(policy.nets.parameters(), cfg.grad_clip)
        optimizer.step()
        schedule.step()
        policy.update_ema()
        losses.append(float(loss.detach()))
        done += 1
        if progress is not None:
            progress(step + 1, cfg.steps, losses[-1])
        if cfg.checkpoint_every and (step + 1) % cfg.checkpoint_every == 0 and step + 1 < cfg.steps:
            policy.save_checkpoint(latest, extra(step + 1))
            if on_checkpoint is not None:
                h0 = time.perf_counter()
                on_checkpoint(step + 1, policy, latest)
                hook_s += time.perf_counter() - h0  # rollouts are not training time
                policy.train()
        if cfg.plot_every and (step + 1) % cfg.plot_every == 0:
            save_loss_curve(losses, curve)
    elapsed = time.perf_counter() - t0 - hook_s
    final_step = max(start, cfg.steps)
    policy.save_checkpoint(latest, extra(final_step))
    final = policy.save_checkpoint(out_dir / "policy.pt", extra(final_step))
    save_loss_curve(losses, curve)
    policy.eval()
    rate = done * cfg.batch_size / elapsed if done and elapsed > 0 else 0.0
    return TrainResult(checkpoint=final, steps=final_step, losses=losses, loss_curve_png=curve, samples_per_s=rate)


def _resume(policy: DiffusionPolicy, optimizer: torch.optim.Optimizer, schedule: torch.optim.lr_scheduler.LRScheduler,
            path: Path, data_sig: str, cfg: TrainConfig) -> tuple[int, list[float]]:
    payload = read_checkpoint(path)
    # a field added after the checkpoint was written takes its default (how that run was trained)
    stored = config_to_dict(config_from_dict(type(policy.config), payload["config"]))
    diff = config_diff(stored, config_to_dict(policy.config))
    if diff:
        raise CheckpointConfigMismatch(path, diff)
    if payload.get("data_signature") != data_sig:
        raise ValueError(f"cannot resume from {path}: it was trained on other data (data signature "
                         f"{payload.get('data_signature')!r}, this dataset {data_sig!r})")
    extra = payload["extra"]
    old_train = config_from_dict(TrainConfig, extra["train_config"])
    changed = {k: v for k, v in config_diff(config_to_dict(old_train), config_to_dict(cfg)).items()
               if k not in ("steps", "checkpoint_every", "plot_every", "num_threads")}
    if changed:
        log.warning("resuming %s with changed training settings: %s", path, changed)
    policy.load_state_dict(payload["state_dict"])
    policy.data_signature = payload["data_signature"]
    optimizer.load_state_dict(extra["optimizer"])
    schedule.load_state_dict(extra["lr_schedule"])
    return int(extra["step"]), list(extra["losses"])
