"""Fine-tune the U-Net with the paper designs' grey bricks in the colour palette (execution by pixels).

The committed segmenter (``weights/unet_seg.pt``) was trained on scenes whose brick colours exclude
``light_grey`` / ``dark_grey``, the castle's ground-floor colours; in the castle runs it misses the dark-grey
bricks and the visual post-condition rejects correct placements (docs/pixels.md). This fine-tunes that checkpoint
on scenes drawn from the palette plus the grey colours (``SceneConfig.colors``), with the same trainer:

    python -m brickcraft.perception.pixels_train --n-train 800 --epochs 4 --out brickcraft/perception/weights/unet_seg_grey.pt
"""

from __future__ import annotations

import argparse
import dataclasses

from brickcraft.perception import scenes
from brickcraft.perception.unet_config import DEFAULT_CHECKPOINT, TrainConfig

EXTRA_COLORS = ("light_grey", "dark_grey")


def finetune(n_train: int, epochs: int, out: str, seed: int = 3, lr: float = 1e-3, threads: int = 2,
             init: str = str(DEFAULT_CHECKPOINT)) -> dict:
    """Fine-tune ``init`` on scenes whose colours include :data:`EXTRA_COLORS`; returns the trainer's metrics."""
    from brickcraft.perception import unet

    base = scenes.SceneConfig

    @dataclasses.dataclass
    class GreyScenes(base):  # the trainer builds its SceneConfig itself: give it the wider palette
        colors: tuple[str, ...] = (*base().colors, *EXTRA_COLORS)

    scenes.SceneConfig = GreyScenes
    try:
        d = TrainConfig()
        cfg = TrainConfig(n_train=n_train, n_val=100, epochs=epochs, seed=seed, lr=lr, threads=threads, out=out,
                          init=init, held_prob=0.85, visual_detail="low",
                          class_weights=(*d.class_weights[:3], 3.0))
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
    a = ap.parse_args(argv)
    print(finetune(a.n_train, a.epochs, a.out, a.seed, threads=a.threads))


if __name__ == "__main__":
    main()
