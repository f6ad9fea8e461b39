"""Torch-free settings of the U-Net segmenter (importable without loading torch)."""

from __future__ import annotations

from dataclasses import dataclass
from brickcraft.paths import weights_dir

#: The committed checkpoint.
DEFAULT_CHECKPOINT = weights_dir("perception") / "unet_seg.pt"


@dataclass
class UNetOptions:
    """How the U-Net segmenter runs (``segmentation=unet``: the stage and the perception pipeline).

    Attributes:
        checkpoint: weights path or a file name in ``brickcraft/perception/weights/`` ("" = the committed one).
        threads: torch intra-op threads.
        fill_holes_px: fill background holes up to this many pixels enclosed by the structure mask (0: off).
    """

    checkpoint: str = ""
    threads: int = 1
    fill_holes_px: int = 40


@dataclass
class TrainConfig:
    """U-Net training settings.

    Attributes:
        n_train, n_val: randomized scenes for training and held-out validation (different seeds).
        size: image size (square).
        channels: network widths.
        epochs, batch, lr, weight_decay: optimisation.
        class_weights: cross-entropy weights (background, structure, gripper, target).
        seed: data and init seed; validation scenes use ``seed + 1_000_003``.
        threads: torch threads for training.
        out: checkpoint path.
        init: start from this checkpoint's weights ("" = random init; fine-tuning).
        held_prob: probability that the hand holds a brick in a training scene (given it is near).
        visual_detail: the world's visual meshes for the scenes (``full`` or ``low``).
    """

    n_train: int = 1500
    n_val: int = 200
    size: int = 96
    channels: tuple[int, ...] = (16, 32, 64)
    epochs: int = 12
    batch: int = 32
    lr: float = 3e-3
    weight_decay: float = 1e-4
    class_weights: tuple[float, ...] = (0.5, 1.0, 1.0, 2.0)
    seed: int = 0
    threads: int = 2
    out: str = str(DEFAULT_CHECKPOINT)
    init: str = ""
    held_prob: float = 0.75
    visual_detail: str = "full"
