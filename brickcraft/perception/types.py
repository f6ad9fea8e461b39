"""Artifacts passed between the perception stages.

Every mask is ``bool[H,W]`` in the pixel grid of the image it belongs to; every image is ``uint8[H,W,3]`` RGB.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


class PerceptionError(RuntimeError):
    """Raised by a policy or grounding stage when perception fails (the runner classifies it ``perception``)."""


#: Names of the segmentation classes, in label order (0 is background).
CLASS_NAMES: tuple[str, ...] = ("background", "structure", "gripper", "target")


def _as_mask(a: np.ndarray | None, shape: tuple[int, int] | None, what: str) -> np.ndarray:
    if a is None:
        if shape is None:
            raise ValueError(f"{what}: need an array or a shape")
        return np.zeros(shape, dtype=bool)
    a = np.asarray(a)
    if a.ndim != 2:
        raise ValueError(f"{what}: expected a 2-D mask, got shape {a.shape}")
    return a.astype(bool, copy=False)


@dataclass
class EntityMasks:
    """Masks of the entities the situated manual is about.

    Attributes:
        structure: bool[H,W], the bricks standing on the baseplate.
        gripper: bool[H,W], fingers and visible arm links.
        target: bool[H,W], the brick held by the gripper.
        reference: bool[H,W] or None; the reference brick, once grounded (alignment / tracking fill it).
    """

    structure: np.ndarray
    gripper: np.ndarray
    target: np.ndarray
    reference: np.ndarray | None = None

    def __post_init__(self) -> None:
        self.structure = _as_mask(self.structure, None, "EntityMasks.structure")
        shape = self.structure.shape
        self.gripper = _as_mask(self.gripper, shape, "EntityMasks.gripper")
        self.target = _as_mask(self.target, shape, "EntityMasks.target")
        for name in ("gripper", "target"):
            if getattr(self, name).shape != shape:
                raise ValueError(f"EntityMasks.{name} has shape {getattr(self, name).shape}, structure {shape}")
        if self.reference is not None:
            self.reference = _as_mask(self.reference, shape, "EntityMasks.reference")
            if self.reference.shape != shape:
                raise ValueError(f"EntityMasks.reference has shape {self.reference.shape}, structure {shape}")

    @property
    def shape(self) -> tuple[int, int]:
        return self.structure.shape  # type: ignore[return-value]

    @staticmethod
    def empty(shape: tuple[int, int]) -> "EntityMasks":
        z = np.zeros(shape, dtype=bool)
        return EntityMasks(z, z.copy(), z.copy())

    @staticmethod
    def from_labels(labels: np.ndarray) -> "EntityMasks":
        """From an int label image (0 background, 1 structure, 2 gripper, 3 target)."""
        labels = np.asarray(labels)
        return EntityMasks(labels == 1, labels == 2, labels == 3)

    def to_labels(self) -> np.ndarray:
        """int64[H,W] label image; where classes overlap, target wins over gripper over structure."""
        lab = np.zeros(self.shape, dtype=np.int64)
        lab[self.structure] = 1
        lab[self.gripper] = 2
        lab[self.target] = 3
        return lab

    def highlight(self) -> np.ndarray:
        """bool[H,W] union of what the situated manual keeps bright: reference, gripper, target."""
        out = self.gripper | self.target
        if self.reference is not None:
            out = out | self.reference
        return out


@dataclass
class Grounding:
    """Result of aligning the rendered reference onto the observation.

    Attributes:
        warp: float32[2,3] affine map from rendered (nominal camera) pixels to observed pixels.
        mask_ref: bool[H,W] reference-brick mask in the observed image.
        score: IoU of the warped rendered structure mask with the observed one (valid pixels only).
        ok: True when the alignment converged and passed the sanity checks.
        reason: why it is not ok (empty when ok).
    """

    warp: np.ndarray
    mask_ref: np.ndarray
    score: float
    ok: bool
    reason: str = ""
    mask_str: np.ndarray | None = None  # bool[H,W], the rendered structure warped into the observation


@dataclass
class VisualReference:
    """The rendered expected state of one plan step from the nominal workspace camera.

    Attributes:
        rgb: uint8[H,W,3], the structure before the target brick is added.
        mask_str: bool[H,W], all bricks of that structure.
        mask_ref: bool[H,W], the reference brick (empty when the reference is the baseplate).
        rgb_after: uint8[H,W,3], the structure with the target brick in place.
        mask_str_after: bool[H,W], all bricks after the step.
        mask_tgt_after: bool[H,W], the target brick in its place after the step.
        step_id: the plan step this renders.
        brick_masks: brick id -> bool[H,W] visible pixels of each brick before the step (per-brick checks).
        alt_after: misplacement name (``x+1``, ``y-1``, ...) -> (mask_str_after, mask_tgt_after) of the after-state
            with the target moved by that many studs: the post-condition's ranking check (the designed pose
            must fit the observation about as well as the best of these).
        height_str: float32[H,W] height (world z, m) of every pixel of the before-render (NaN: nothing hit);
            None when not rendered (a reference pickled before heights existed).
        height_after: float32[H,W] the same of the after-render (the post-condition's depth check,
            :mod:`brickcraft.perception.depth_check`).
        depth_str, depth_after: float32[H,W] the renders' depth (m along the view axis).
        alt_depth: misplacement name -> float32[H,W] depth of that after-state (the depth ranking along y).
    """

    rgb: np.ndarray
    mask_str: np.ndarray
    mask_ref: np.ndarray
    rgb_after: np.ndarray | None = None
    mask_str_after: np.ndarray | None = None
    mask_tgt_after: np.ndarray | None = None
    step_id: int | str = 0
    brick_masks: dict[str, np.ndarray] = field(default_factory=dict)
    alt_after: dict[str, tuple[np.ndarray, np.ndarray]] = field(default_factory=dict)
    height_str: np.ndarray | None = None
    height_after: np.ndarray | None = None
    depth_str: np.ndarray | None = None
    depth_after: np.ndarray | None = None
    alt_depth: dict[str, np.ndarray] = field(default_factory=dict)


@dataclass
class SituatedManual:
    """The policy's view: the workspace image with the entities of the current step spotlit.

    Attributes:
        rgb: uint8[H,W,3] overlaid image.
        highlight: bool[H,W] the pixels kept at full brightness.
        style: overlay name (``dim``, ``bbox``, ``none``).
        mask_ref: bool[H,W] the grounding's reference-brick mask (the alignment's ``M_ref``) in this frame; set on
            the manual of the grounding frame only (None on tracked frames). A perception output, no ground truth.
    """

    rgb: np.ndarray
    highlight: np.ndarray
    style: str = "dim"
    mask_ref: np.ndarray | None = None


@dataclass
class Condition:
    """A checked pre- or post-condition.

    Attributes:
        ok: the condition holds.
        score: the number the decision was made on (higher is better).
        reason: a short human-readable explanation.
        details: extra numbers (IoUs) for logs and metrics.
    """

    ok: bool
    score: float
    reason: str = ""
    details: dict = field(default_factory=dict)


def iou(a: np.ndarray, b: np.ndarray, valid: np.ndarray | None = None) -> float:
    """Intersection over union of two bool masks, optionally over ``valid`` pixels only; 1.0 when both empty."""
    a = np.asarray(a, dtype=bool)
    b = np.asarray(b, dtype=bool)
    if valid is not None:
        a = a & valid
        b = b & valid
    union = np.count_nonzero(a | b)
    if union == 0:
        return 1.0
    return float(np.count_nonzero(a & b)) / float(union)
