"""Benchmark: training samples/s and inference ms per action chunk, for the ``small`` and ``resnet18`` encoders.

Run ``python -m brickcraft.skills.diffusion.bench [--configs small resnet18] [--train-iters 5] [--infer-iters 20]``.
Inputs are random (speed does not depend on content); images come at the encoder's resize resolution, as
:func:`train_policy` pre-resizes the dataset once. Wall-clock and process CPU time are both reported: on a
shared machine the wall clock includes time the process waited for a core; with ``--threads 1`` the CPU time is
close to what an idle core would take.
"""

from __future__ import annotations

import argparse
import json
import platform
import statistics
import time
from dataclasses import dataclass, asdict
from typing import Any

import numpy as np
import torch

from brickcraft.atomic import atomic_write_text

from .config import DiffusionPolicyConfig, resnet18_config, small_config
from .policy import DiffusionPolicy

DEFAULT_BATCH = {"small": 64, "resnet18": 8}


@dataclass
class BenchResult:
    """One configuration's numbers."""

    config: str
    image_px: int
    batch_size: int
    train_samples_per_s: float
    train_step_ms: float
    infer_ms_median: float
    infer_ms_mean: float
    infer_ms_p90: float
    infer_cpu_ms_median: float
    train_cpu_samples_per_s: float
    params_million: float
    threads: int


def _config(name: str) -> DiffusionPolicyConfig:
    if name == "small":
        return small_config()
    if name == "resnet18":
        return resnet18_config()
    raise ValueError(f"unknown benchmark config {name!r} (small | resnet18)")


def _random_batch(cfg: DiffusionPolicyConfig, b: int, rng: np.random.Generator) -> dict[str, np.ndarray]:
    px, to = cfg.encoder.resize, cfg.obs_horizon
    quat = np.tile([1.0, 0.0, 0.0, 0.0], (b, to, 1))
    proprio = np.concatenate([rng.normal(size=(b, to, 3)), quat, rng.uniform(size=(b, to, 1)),
                              rng.normal(size=(b, to, 3))], axis=-1)
    batch = {"ws_rgb": rng.integers(0, 256, (b, to, px, px, 3), dtype=np.uint8),
             "wrist_rgb": rng.integers(0, 256, (b, to, px, px, 3), dtype=np.uint8),
             "proprio": proprio, "action": rng.normal(size=(b, cfg.pred_horizon, cfg.action_dim)),
             "tau": np.tile([2, 0, 0, 0, 1, 0], (b, 1))}
    if cfg.use_goal:
        batch["goal_rgb"] = rng.integers(0, 256, (b, px, px, 3), dtype=np.uint8)
    if getattr(cfg, "use_zoom", False):
        batch["zoom_rgb"] = rng.integers(0, 256, (b, to, px, px, 3), dtype=np.uint8)
    return batch


def bench_config(name: str, batch_size: int | None = None, train_iters: int = 5, infer_iters: int = 20,
                 seed: int = 0, down_dims: list[int] | None = None) -> BenchResult:
    """Time ``train_iters`` optimisation steps (after one warm-up) and ``infer_iters`` action chunks."""
    cfg = _config(name)
    if down_dims:
        cfg.unet.down_dims = list(down_dims)
        cfg.validate()
    b = batch_size or DEFAULT_BATCH[name]
    rng = np.random.default_rng(seed)
    policy = DiffusionPolicy(cfg)
    batch = _random_batch(cfg, b, rng)
    policy.fit_normalizers(batch["action"].reshape(-1, cfg.action_dim), batch["proprio"].reshape(-1, 11))
    opt = torch.optim.AdamW(policy.nets.parameters(), lr=1e-4)
    policy.train()
    gen = torch.Generator().manual_seed(seed)
    times, cpu_times = [], []
    for i in range(train_iters + 1):
        t0, c0 = time.perf_counter(), time.process_time()
        loss = policy.compute_loss(batch, generator=gen)
        opt.zero_grad(set_to_none=True)
        loss.backward()
        opt.step()
        policy.update_ema()
        if i:  # the first step warms up allocators and kernels
            times.append(time.perf_counter() - t0)
            cpu_times.append(time.process_time() - c0)
    step_s = statistics.median(times)
    obs = {k: v[0] for k, v in batch.items() if k != "action"}
    policy.eval()
    lat, cpu_lat = [], []
    for i in range(infer_iters + 2):
        t0, c0 = time.perf_counter(), time.process_time()
        policy.predict_action(obs)
        if i >= 2:
            lat.append((time.perf_counter() - t0) * 1000)
            cpu_lat.append((time.process_time() - c0) * 1000)
    lat.sort()
    params = sum(p.numel() for p in policy.nets.parameters()) / 1e6
    return BenchResult(config=name, image_px=cfg.encoder.crop, batch_size=b, train_samples_per_s=b / step_s,
                       train_step_ms=step_s * 1000, infer_ms_median=statistics.median(lat),
                       infer_ms_mean=statistics.fmean(lat), infer_ms_p90=lat[int(0.9 * (len(lat) - 1))],
                       infer_cpu_ms_median=statistics.median(cpu_lat),
                       train_cpu_samples_per_s=b / statistics.median(cpu_times),
                       params_million=params, threads=torch.get_num_threads())


def bench_checkpoint_inference(path: str, samples: list[int] | tuple[int, ...] = (1, 4), iters: int = 30,
                               threads: int = 1, seed: int = 0,
                               denoise_steps: list[int] | tuple[int, ...] = (0,),
                               trace: list[bool] | tuple[bool, ...] = (True,)) -> list[dict[str, Any]]:
    """Inference ms per action chunk of a trained checkpoint, for each ``samples`` count, each DDIM step count
    (``denoise_steps``; 0 = the checkpoint's) and each U-Net mode (``trace``: True = the frozen TorchScript trace
    the closed loop runs by default, ``DiffusionPolicy.freeze_for_inference``; False = the eager module), measured
    interleaved.

    ``samples = k`` encodes the observation once and denoises ``k`` chunks as one batch, then takes their per-step
    median (what ``LearnedPolicy`` does). Rounds alternate between the counts so that machine noise hits them alike; wall-clock and
    process CPU medians are reported.
    """
    from .checkpoint import load_checkpoint

    if threads > 0:
        torch.set_num_threads(threads)
    policies = {}  # one loaded copy per U-Net mode, so that each keeps its traces
    for tr in dict.fromkeys(bool(t) for t in trace):
        policies[tr] = load_checkpoint(path)
        policies[tr].freeze_for_inference(tr)
    cfg = next(iter(policies.values())).config
    rng = np.random.default_rng(seed)
    one = {k: v[0] for k, v in _random_batch(cfg, 1, rng).items() if k != "action"}
    one["proprio"][:, :3] = 0.0
    if not cfg.use_tau:
        one.pop("tau")
    runs = [(k, int(n), bool(tr)) for tr in trace for n in denoise_steps for k in samples]
    wall: dict[tuple, list[float]] = {r: [] for r in runs}
    cpu: dict[tuple, list[float]] = {r: [] for r in runs}
    for i in range(iters + 2):  # the first rounds also make the traces (one per batch size)
        for k, n, tr in runs:
            policy = policies[tr]
            policy.set_inference_steps(n)
            t0, c0 = time.perf_counter(), time.process_time()
            if k == 1:
                policy.predict_action(one)
            else:
                np.median(policy.predict_action_samples(one, k), axis=0)
            if i >= 2:  # warm-up rounds
                wall[(k, n, tr)].append((time.perf_counter() - t0) * 1000)
                cpu[(k, n, tr)].append((time.process_time() - c0) * 1000)
    default = int(cfg.scheduler.num_inference_steps)
    rows = []
    for k, n, tr in runs:
        w = wall[(k, n, tr)]
        rows.append({"samples": k, "denoise_steps": n or default, "trace": tr, "infer_ms_median": statistics.median(w),
                     "infer_ms_p90": sorted(w)[int(0.9 * (len(w) - 1))],
                     "infer_cpu_ms_median": statistics.median(cpu[(k, n, tr)]), "iters": iters,
                     "threads": torch.get_num_threads(), "image_px": cfg.encoder.resize, "variant": cfg.variant})
    return rows


def _write_json(path: str, data: Any) -> None:
    atomic_write_text(path, json.dumps(data, indent=2))


def main(argv: list[str] | None = None) -> list[BenchResult]:
    """CLI entry point; prints a markdown table (and writes ``--json`` if given)."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--configs", nargs="+", default=["small", "resnet18"])
    ap.add_argument("--train-iters", type=int, default=5)
    ap.add_argument("--infer-iters", type=int, default=20)
    ap.add_argument("--threads", type=int, default=0, help="torch threads (0 = torch default)")
    ap.add_argument("--down-dims", type=int, nargs="+", default=None, help="override unet.down_dims")
    ap.add_argument("--json", default="", help="also write the results to this JSON file")
    args = ap.parse_args(argv)
    if args.threads > 0:
        torch.set_num_threads(args.threads)
    results = [bench_config(c, train_iters=args.train_iters, infer_iters=args.infer_iters, down_dims=args.down_dims)
               for c in args.configs]
    print(f"torch {torch.__version__}, {torch.get_num_threads()} threads, {platform.processor() or platform.machine()}")
    print(f"unet.down_dims override: {args.down_dims}" if args.down_dims else "default unet.down_dims")
    print("| config | px | batch | train samples/s (per CPU-s) | train step ms | infer ms/chunk median (mean, p90) "
          "| infer CPU ms/chunk | params M |")
    print("|---|---|---|---|---|---|---|---|")
    for r in results:
        print(f"| {r.config} | {r.image_px} | {r.batch_size} | {r.train_samples_per_s:.1f} "
              f"({r.train_cpu_samples_per_s:.1f}) | {r.train_step_ms:.0f} | {r.infer_ms_median:.1f} "
              f"({r.infer_ms_mean:.1f}, {r.infer_ms_p90:.1f}) | {r.infer_cpu_ms_median:.1f} | {r.params_million:.2f} |")
    if args.json:
        _write_json(args.json, [asdict(r) for r in results])
    return results


if __name__ == "__main__":
    main()
