"""A small U-Net segmenter in plain torch: workspace RGB -> {background, structure, gripper, target}.

Trained on randomized scenes of the simulated world (:mod:`brickcraft.perception.scenes`) with labels from the
segmentation buffer, the analogue of the paper's fine-tuned YOLOv8-seg. The committed checkpoint
(``weights/unet_seg.pt``) is small (< 5 MB). Train with ``python -m brickcraft.perception.unet --help`` or the
``segmentation.train_unet`` stage (``recipes/train_segmenter.yaml``).
"""

from __future__ import annotations

import argparse
import json
import os
import time
from dataclasses import asdict
from pathlib import Path
from typing import Callable

import numpy as np
import torch
from torch import nn
from torch.nn import functional as F

from brickcraft.atomic import atomic_path
from brickcraft.checkpoint_io import UNET, UNET_FORMAT, CheckpointError, kind_of, load_payload
from brickcraft.perception.types import EntityMasks
from brickcraft.paths import portable_path
from brickcraft.perception.unet_config import DEFAULT_CHECKPOINT, TrainConfig

NUM_CLASSES = 4


class _Block(nn.Module):
    def __init__(self, cin: int, cout: int) -> None:
        super().__init__()
        self.net = nn.Sequential(nn.Conv2d(cin, cout, 3, padding=1, bias=False), nn.BatchNorm2d(cout),
                                 nn.ReLU(inplace=True), nn.Conv2d(cout, cout, 3, padding=1, bias=False),
                                 nn.BatchNorm2d(cout), nn.ReLU(inplace=True))

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return self.net(x)


class UNet(nn.Module):
    """Encoder-decoder with skip connections.

    Args:
        channels: feature widths per level, e.g. (16, 32, 64); each level after the first halves the resolution.
        num_classes: output classes.
    Input float[B,3,H,W] in [0, 1] (H, W divisible by 2 ** (levels - 1)); output logits float[B,C,H,W].
    """

    def __init__(self, channels: tuple[int, ...] = (16, 32, 64), num_classes: int = NUM_CLASSES) -> None:
        super().__init__()
        self.channels = tuple(int(c) for c in channels)
        self.enc = nn.ModuleList()
        cin = 3
        for c in self.channels:
            self.enc.append(_Block(cin, c))
            cin = c
        self.up = nn.ModuleList()
        self.dec = nn.ModuleList()
        for c_skip in reversed(self.channels[:-1]):
            self.up.append(nn.Conv2d(cin, c_skip, 1))
            self.dec.append(_Block(2 * c_skip, c_skip))
            cin = c_skip
        self.head = nn.Conv2d(cin, num_classes, 1)
        self.register_buffer("mean", torch.tensor([0.5, 0.5, 0.5]).view(1, 3, 1, 1))
        self.register_buffer("std", torch.tensor([0.25, 0.25, 0.25]).view(1, 3, 1, 1))

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        x = (x - self.mean) / self.std
        skips = []
        for i, blk in enumerate(self.enc):
            if i > 0:
                x = F.max_pool2d(x, 2)
            x = blk(x)
            skips.append(x)
        for up, dec, skip in zip(self.up, self.dec, reversed(skips[:-1])):
            x = F.interpolate(x, size=skip.shape[-2:], mode="bilinear", align_corners=False)
            x = dec(torch.cat([up(x), skip], dim=1))
        return self.head(x)


def to_tensor(rgb: np.ndarray) -> torch.Tensor:
    """uint8[...,H,W,3] -> float[B,3,H,W] in [0, 1]."""
    a = np.asarray(rgb)
    if a.ndim == 3:
        a = a[None]
    return torch.from_numpy(np.ascontiguousarray(a)).permute(0, 3, 1, 2).float().div_(255.0)


def save_checkpoint(model: UNet, path: str | os.PathLike, meta: dict | None = None) -> None:
    """Atomic save of weights + architecture (+ meta) to ``path``."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    state = {k: v.detach().to(torch.float16) if v.is_floating_point() else v for k, v in model.state_dict().items()}
    # Meta as plain JSON types, so that loading with weights_only=True accepts it.
    meta = json.loads(json.dumps(meta or {}, default=lambda o: o.item() if hasattr(o, "item") else str(o)))
    blob = {"format": UNET_FORMAT, "channels": list(model.channels), "num_classes": NUM_CLASSES, "state_dict": state,
            "meta": meta}
    with atomic_path(path) as tmp:
        torch.save(blob, tmp)


def load_checkpoint(path: str | os.PathLike = DEFAULT_CHECKPOINT) -> tuple[UNet, dict]:
    """Load a checkpoint written by :func:`save_checkpoint`; returns (model in eval mode, meta).

    Raises:
        CheckpointError: naming the file, for a missing (``CheckpointNotFound``), empty or non-torch file, a
            checkpoint of another kind (e.g. a diffusion policy's), or weights that do not fit the architecture
            the file declares. Only tensors and plain values are read (``weights_only=True``).
    """
    path = Path(path)
    blob = load_payload(path, UNET, hint="train one: python -m brickcraft.perception.unet")
    # the committed weights predate the format tag: a U-Net is also recognised by its architecture keys
    if blob.get("format", UNET_FORMAT) != UNET_FORMAT or not {"channels", "state_dict"} <= blob.keys():
        raise CheckpointError(path, f"this is {kind_of(blob)}", UNET)
    try:
        channels = tuple(int(c) for c in blob["channels"])
        model = UNet(channels, int(blob.get("num_classes", NUM_CLASSES)))
        model.load_state_dict({k: v.float() if v.is_floating_point() else v for k, v in blob["state_dict"].items()})
    except (RuntimeError, ValueError, TypeError, KeyError, AttributeError) as exc:
        first = str(exc).strip().splitlines()[0][:200] if str(exc).strip() else type(exc).__name__
        raise CheckpointError(path, f"its weights do not fit the U-Net it declares ({first})", UNET) from None
    model.eval()
    meta = blob.get("meta", {})
    return model, dict(meta) if isinstance(meta, dict) else {}


class UNetSegmenter:
    """Callable segmenter: ``UNetSegmenter(path)(rgb uint8[H,W,3]) -> EntityMasks``.

    Args:
        checkpoint: path of the weights (default: the committed one).
        threads: torch intra-op threads for inference (None: leave torch's setting).
    """

    def __init__(self, checkpoint: str | os.PathLike | None = None, threads: int | None = None) -> None:
        self.model, self.meta = load_checkpoint(checkpoint or DEFAULT_CHECKPOINT)
        if threads is not None:
            torch.set_num_threads(int(threads))

    @torch.inference_mode()
    def predict_labels(self, rgb: np.ndarray) -> np.ndarray:
        """int64[H,W] (or [B,H,W]) class labels."""
        x = to_tensor(rgb)
        lab = self.model(x).argmax(1).numpy()
        return lab[0] if np.asarray(rgb).ndim == 3 else lab

    def __call__(self, rgb: np.ndarray) -> EntityMasks:
        return EntityMasks.from_labels(self.predict_labels(rgb))


# --- training ----------------------------------------------------------------------------------------------------
def _augment(x: torch.Tensor, g: torch.Generator) -> torch.Tensor:
    b = x.shape[0]
    gain = 0.8 + 0.4 * torch.rand(b, 1, 1, 1, generator=g)
    tint = 0.95 + 0.1 * torch.rand(b, 3, 1, 1, generator=g)
    noise = 0.02 * torch.randn(x.shape, generator=g)
    return (x * gain * tint + noise).clamp_(0.0, 1.0)


def evaluate_iou(predict: Callable[[np.ndarray], np.ndarray], rgb: np.ndarray, labels: np.ndarray) -> dict:
    """Per-class IoU over a whole set (pixels pooled) and per-image medians.

    Args:
        predict: uint8[B,H,W,3] -> int labels [B,H,W].
        rgb: uint8[N,H,W,3]; labels: int[N,H,W].
    """
    pred = np.concatenate([predict(rgb[i:i + 64]) for i in range(0, len(rgb), 64)])
    out = {}
    for k, name in ((1, "structure"), (2, "gripper"), (3, "target")):
        gt, pm = labels == k, pred == k
        inter = np.count_nonzero(gt & pm)
        union = np.count_nonzero(gt | pm)
        out[f"iou_{name}"] = inter / union if union else float("nan")
        per = [np.count_nonzero(g & p) / np.count_nonzero(g | p) for g, p in zip(gt, pm) if (g | p).any()]
        out[f"iou_{name}_median"] = float(np.median(per)) if per else float("nan")
    return out


def train_unet(cfg: TrainConfig, progress: Callable | None = None, log: Callable[[str], None] = print) -> dict:
    """Generate scenes, train, evaluate on held-out scenes, save the checkpoint; returns the metrics."""
    from brickcraft.perception.scenes import SceneConfig, generate_dataset

    torch.manual_seed(cfg.seed)
    torch.set_num_threads(int(cfg.threads))
    t0 = time.time()
    scfg = SceneConfig(width=cfg.size, height=cfg.size, held_prob=cfg.held_prob, visual_detail=cfg.visual_detail)
    xtr, ytr = generate_dataset(cfg.n_train, cfg.seed, scfg)
    xva, yva = generate_dataset(cfg.n_val, cfg.seed + 1_000_003, scfg)
    log(f"rendered {len(xtr)} + {len(xva)} scenes in {time.time() - t0:.0f} s")
    if cfg.init:
        model, _ = load_checkpoint(cfg.init)
        log(f"fine-tuning from {cfg.init}")
    else:
        model = UNet(tuple(cfg.channels))
    opt = torch.optim.AdamW(model.parameters(), lr=cfg.lr, weight_decay=cfg.weight_decay)
    steps_per_epoch = int(np.ceil(len(xtr) / cfg.batch))
    sched = torch.optim.lr_scheduler.OneCycleLR(opt, max_lr=cfg.lr, total_steps=cfg.epochs * steps_per_epoch)
    wts = torch.tensor(cfg.class_weights, dtype=torch.float32)
    g = torch.Generator().manual_seed(cfg.seed)
    xt = to_tensor(xtr)
    yt = torch.from_numpy(ytr.astype(np.int64))
    epochs = range(cfg.epochs)
    if progress is not None:
        epochs = progress(epochs, total=cfg.epochs, desc="train unet")
    for ep in epochs:
        model.train()
        perm = torch.randperm(len(xt), generator=g)
        tot = 0.0
        for i in range(0, len(xt), cfg.batch):
            idx = perm[i:i + cfg.batch]
            logits = model(_augment(xt[idx], g))
            loss = F.cross_entropy(logits, yt[idx], weight=wts)
            opt.zero_grad(set_to_none=True)
            loss.backward()
            opt.step()
            sched.step()
            tot += float(loss.detach()) * len(idx)
        log(f"epoch {ep + 1}/{cfg.epochs} loss {tot / len(xt):.4f} ({time.time() - t0:.0f} s)")
    model.eval()

    @torch.inference_mode()
    def predict(rgb: np.ndarray) -> np.ndarray:
        return model(to_tensor(rgb)).argmax(1).numpy()

    metrics = evaluate_iou(predict, xva, yva)
    metrics.update(train_s=round(time.time() - t0, 1), n_train=cfg.n_train, n_val=cfg.n_val)
    train_meta = {k: (list(v) if isinstance(v, tuple) else v) for k, v in asdict(cfg).items() if k != "out"}
    if train_meta.get("init"):
        train_meta["init"] = portable_path(train_meta["init"])  # no machine folders in checkpoints
    save_checkpoint(model, cfg.out, meta={"train": train_meta,
                                          "val": metrics})
    log(json.dumps(metrics))
    return metrics


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description="Train the perception U-Net on randomized world scenes.")
    d = TrainConfig()
    for f in ("n_train", "n_val", "size", "epochs", "batch", "seed", "threads"):
        ap.add_argument(f"--{f.replace('_', '-')}", type=int, default=getattr(d, f))
    ap.add_argument("--lr", type=float, default=d.lr)
    ap.add_argument("--out", default=d.out)
    ap.add_argument("--init", default="", help="fine-tune from this checkpoint")
    ap.add_argument("--held-prob", type=float, default=d.held_prob)
    ap.add_argument("--target-weight", type=float, default=d.class_weights[3])
    ap.add_argument("--visual-detail", default=d.visual_detail, choices=["full", "low"])
    a = ap.parse_args(argv)
    cfg = TrainConfig(**{k: getattr(a, k) for k in ("n_train", "n_val", "size", "epochs", "batch", "seed",
                                                    "threads", "lr", "out", "init", "held_prob",
                                                    "visual_detail")},
                      class_weights=(*d.class_weights[:3], a.target_weight))
    train_unet(cfg)


if __name__ == "__main__":
    main()
