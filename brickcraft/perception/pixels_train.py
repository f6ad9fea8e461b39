"""Fine-tune the U-Net with the paper designs' grey bricks in the colour palette (execution by pixels).

The committed segmenter (``weights/unet_seg.pt``) was trained on scenes whose brick colours exclude
``light_grey`` / ``dark_grey``, the castle's ground-floor colours; in the castle runs it misses the dark-grey
bricks and the visual post-condition rejects correct placements (docs/pixels.md). This fine-tunes that checkpoint
on scenes drawn from the palette plus the grey colours (``SceneConfig.colors``), with the same trainer:

    python -m brickcraft.perception.pixels_train --n-train 800 --epochs 4 --out brickcraft/perception/weights/unet_seg_grey.pt

and ``unet_seg_held.pt`` (the recipes' checkpoint) from it, weighting the held brick (the command is also stored
in the checkpoint's ``meta["command"]``):

    python -m brickcraft.perception.pixels_train --init brickcraft/perception/weights/unet_seg_grey.pt \
        --n-train 1000 --epochs 5 --lr 0.0005 --held-prob 0.95 --target-weight 4 --seed 4 --threads 1 \
        --out brickcraft/perception/weights/unet_seg_held.pt
"""

from __future__ import annotations

import argparse
import dataclasses
import os
import sys

from brickcraft.perception import scenes
from brickcraft.perception.unet_config import DEFAULT_CHECKPOINT, TrainConfig

EXTRA_COLORS = ("light_grey", "dark_grey")


def finetune(n_train: int, epochs: int, out: str, seed: int = 3, lr: float = 1e-3, threads: int = 2,
             init: str = str(DEFAULT_CHECKPOINT), held_prob: float = 0.85, target_weight: float = 3.0,
             n_val: int = 100) -> dict:
    """Fine-tune ``init`` on scenes whose colours include :data:`EXTRA_COLORS`; returns the trainer's metrics."""
    from brickcraft.perception import unet

    base = scenes.SceneConfig

    @dataclasses.dataclass
    class GreyScenes(base):  # the trainer builds its SceneConfig itself: give it the wider palette
        colors: tuple[str, ...] = (*base().colors, *EXTRA_COLORS)

    scenes.SceneConfig = GreyScenes
    try:
        d = TrainConfig()
        cfg = TrainConfig(n_train=n_train, n_val=n_val, epochs=epochs, seed=seed, lr=lr, threads=threads, out=out,
                          init=init, held_prob=held_prob, visual_detail="low",
                          class_weights=(*d.class_weights[:3], float(target_weight)))
        return unet.train_unet(cfg)
    finally:
        scenes.SceneConfig = base


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(prog="python -m brickcraft.perception.pixels_train")
    ap.add_argument("--n-train", type=int, default=800)
    ap.add_argument("--epochs", type=int, default=4)
    ap.add_argument("--seed", type=int, default=3)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--out", required=True)
    ap.add_argument("--init", default=str(DEFAULT_CHECKPOINT), help="checkpoint to fine-tune")
    ap.add_argument("--lr", type=float, default=1e-3)
    ap.add_argument("--held-prob", type=float, default=0.85, help="P(the hand holds a brick | near)")
    ap.add_argument("--target-weight", type=float, default=3.0, help="cross-entropy weight of the held brick")
    ap.add_argument("--n-val", type=int, default=100)
    a = ap.parse_args(argv)
    print(finetune(a.n_train, a.epochs, a.out, a.seed, lr=a.lr, threads=a.threads, init=a.init,
                   held_prob=a.held_prob, target_weight=a.target_weight, n_val=a.n_val))
    args = sys.argv[1:] if argv is None else list(argv)
    record_command(a.out, "python -m brickcraft.perception.pixels_train " + " ".join(args), a.init)


def record_command(path: str, command: str, init: str) -> None:
    """Store the command that produced the checkpoint (and its parent's meta) in the checkpoint's meta."""
    from brickcraft.perception.unet import load_checkpoint, save_checkpoint

    model, meta = load_checkpoint(path)
    try:
        _, parent = load_checkpoint(init)
    except FileNotFoundError:
        parent = {}
    meta["command"] = command
    meta["parent"] = {"file": os.path.basename(init), "meta": parent}
    save_checkpoint(model, path, meta=meta)


if __name__ == "__main__":
    main()
