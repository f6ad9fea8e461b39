"""Mask tracking over control cycles: keeps {M_ref, M_grip, M_tgt} current while the arm moves.

The camera and the structure stand still during a step, so the grounded reference mask stays where alignment
put it; what changes is what covers it. Every tracker therefore reports ``M_ref = M_ref(grounded) minus the
current gripper / held-brick pixels`` and differs in how it keeps the gripper and target masks:

* ``reseg``: segment every frame and associate the new blobs with the previous masks by overlap, else by
  centroid distance (drops spurious blobs far from where the entity was).
* ``flow``: propagate the previous masks with DIS optical flow (backward warp of the masks), re-seeding from
  the segmenter every ``reseed_every`` frames (and whenever a mask vanishes).
* ``oracle``: the simulator's segmentation buffer every frame (needs the ids).
* ``sam2`` (optional, not a dependency): SAM 2's image predictor prompted every frame with a box around each
  previous mask (gripper, held brick), re-seeding from the segmenter like ``flow``. Runs only when the ``sam2``
  package is importable and its checkpoint exists locally; otherwise :func:`sam2_unavailable` names what is
  missing and the stage / pipeline config refuses the option before the run.
"""

from __future__ import annotations

import dataclasses
import importlib.util
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Iterable

import cv2
import numpy as np

from brickcraft.paths import weights_dir
from brickcraft.perception.segmentation import segment_oracle
from brickcraft.perception.types import EntityMasks

Segmenter = Callable[[np.ndarray], EntityMasks]


@dataclass
class TrackConfig:
    """Tracking settings.

    Attributes:
        max_jump_px: a blob without overlap is kept only if its centroid lies this close to the previous one.
        min_area_px: blobs smaller than this are noise.
        reseed_every: ``flow``: re-segment every this many frames (0: never after the first).
        flow_preset: ``flow``: DIS preset (``ultrafast``, ``fast``, ``medium``).
        flow_finest_scale: ``flow``: DIS finest pyramid level (0 = full resolution; the presets' default of 2
            is too coarse for 96-px images).
        clip_ref_to_structure: also intersect M_ref with the current structure mask (when one is segmented):
            trims what a slightly-off warp spills past the brick's silhouette.
    """

    max_jump_px: float = 12.0
    min_area_px: int = 3
    reseed_every: int = 5
    flow_preset: str = "ultrafast"
    clip_ref_to_structure: bool = True
    flow_finest_scale: int = 0


def associate(new: np.ndarray, prev: np.ndarray | None, max_jump_px: float, min_area_px: int,
              reacquire: bool = True) -> np.ndarray:
    """Keep the blobs of ``new`` that continue ``prev``.

    A blob continues the previous mask when it overlaps it (dilated by 1 px) or, failing any overlap, when it
    is the blob nearest to the previous centroid within ``max_jump_px``. With no previous mask every blob of
    at least ``min_area_px`` is kept. When nothing continues, ``reacquire`` keeps the largest blob (the entity
    moved farther than expected) instead of returning an empty mask.
    """
    n, lab, stats, cents = cv2.connectedComponentsWithStats(new.astype(np.uint8), connectivity=8)
    if n <= 1:
        return np.zeros(new.shape, dtype=bool)
    big = stats[1:, cv2.CC_STAT_AREA] >= min_area_px
    ids = np.arange(1, n)[big]
    if ids.size == 0:
        return np.zeros(new.shape, dtype=bool)
    if prev is None or not prev.any():
        return np.isin(lab, ids)
    grown = cv2.dilate(prev.astype(np.uint8), np.ones((3, 3), np.uint8)) > 0
    hit = np.unique(lab[grown & (lab > 0)])
    hit = hit[np.isin(hit, ids)]
    if hit.size:
        return np.isin(lab, hit)
    ys, xs = np.nonzero(prev)
    c = np.array([xs.mean(), ys.mean()])
    d = np.linalg.norm(cents[ids] - c, axis=1)
    j = int(np.argmin(d))
    if d[j] <= max_jump_px:
        return lab == ids[j]
    if reacquire:
        return lab == ids[int(np.argmax(stats[ids, cv2.CC_STAT_AREA]))]
    return np.zeros(new.shape, dtype=bool)


class _Base:
    """Shared state: the grounded reference mask and the last masks."""

    name = "base"

    def __init__(self, cfg: TrackConfig | None = None) -> None:
        self.cfg = cfg or TrackConfig()
        self.ref0: np.ndarray | None = None
        self.masks: EntityMasks | None = None
        self.frame_index = 0

    def reset(self, rgb: np.ndarray, mask_ref: np.ndarray, masks: EntityMasks | None = None) -> EntityMasks:
        """Start a step: the grounded ``mask_ref`` and (optionally) the masks segmented on this frame."""
        self.ref0 = np.asarray(mask_ref, dtype=bool).copy()
        self.frame_index = 0
        self.masks = self._first(rgb, masks)
        return self._finish(self.masks)

    def _first(self, rgb: np.ndarray, masks: EntityMasks | None) -> EntityMasks:
        raise NotImplementedError

    def _finish(self, m: EntityMasks) -> EntityMasks:
        if self.ref0 is None:
            raise RuntimeError(f"tracker {self.name!r}: call reset() with the grounded mask first")
        ref = self.ref0 & ~(m.gripper | m.target)
        if self.cfg.clip_ref_to_structure and m.structure.any():
            ref &= m.structure
        out = EntityMasks(m.structure, m.gripper, m.target, ref)
        self.masks = out
        return out

    def update(self, rgb: np.ndarray, seg: np.ndarray | None = None) -> EntityMasks:
        """Masks for the next frame."""
        raise NotImplementedError


class ResegTracker(_Base):
    """Segment every frame, associate by overlap / centroid."""

    name = "reseg"

    def __init__(self, segmenter: Segmenter, cfg: TrackConfig | None = None) -> None:
        super().__init__(cfg)
        self.segmenter = segmenter

    def _first(self, rgb, masks):
        return masks if masks is not None else self.segmenter(rgb)

    def update(self, rgb: np.ndarray, seg: np.ndarray | None = None) -> EntityMasks:
        self.frame_index += 1
        new = self.segmenter(rgb)
        prev = self.masks
        c = self.cfg
        grip = associate(new.gripper, prev.gripper if prev else None, c.max_jump_px, c.min_area_px)
        tgt = associate(new.target, prev.target if prev else None, c.max_jump_px, c.min_area_px)
        return self._finish(EntityMasks(new.structure, grip, tgt))


_DIS_PRESETS = {"ultrafast": cv2.DISOPTICAL_FLOW_PRESET_ULTRAFAST, "fast": cv2.DISOPTICAL_FLOW_PRESET_FAST,
                "medium": cv2.DISOPTICAL_FLOW_PRESET_MEDIUM}


class FlowTracker(_Base):
    """DIS optical-flow mask propagation with periodic re-seeding from a segmenter."""

    name = "flow"

    def __init__(self, segmenter: Segmenter | None = None, cfg: TrackConfig | None = None) -> None:
        super().__init__(cfg)
        self.segmenter = segmenter
        preset = _DIS_PRESETS.get(self.cfg.flow_preset)
        if preset is None:
            raise ValueError(f"flow tracker: unknown DIS preset {self.cfg.flow_preset!r}; known: "
                             f"{', '.join(_DIS_PRESETS)}")
        self.dis = cv2.DISOpticalFlow_create(preset)
        self.dis.setFinestScale(int(self.cfg.flow_finest_scale))
        self.prev_gray: np.ndarray | None = None
        self._grid: tuple[np.ndarray, np.ndarray] | None = None

    def _first(self, rgb, masks):
        self.prev_gray = cv2.cvtColor(np.ascontiguousarray(rgb), cv2.COLOR_RGB2GRAY)
        if masks is None:
            if self.segmenter is None:
                raise ValueError("flow tracker: reset() needs masks when no segmenter is given")
            masks = self.segmenter(rgb)
        return masks

    def _warp(self, mask: np.ndarray, flow: np.ndarray) -> np.ndarray:
        if not mask.any():
            return mask
        h, w = mask.shape
        if self._grid is None or self._grid[0].shape != (h, w):
            gx, gy = np.meshgrid(np.arange(w, dtype=np.float32), np.arange(h, dtype=np.float32))
            self._grid = (gx, gy)
        gx, gy = self._grid
        out = cv2.remap(mask.astype(np.uint8), gx + flow[..., 0], gy + flow[..., 1], cv2.INTER_NEAREST,
                        borderMode=cv2.BORDER_CONSTANT, borderValue=0)
        return out > 0

    def update(self, rgb: np.ndarray, seg: np.ndarray | None = None) -> EntityMasks:
        self.frame_index += 1
        gray = cv2.cvtColor(np.ascontiguousarray(rgb), cv2.COLOR_RGB2GRAY)
        prev = self.masks
        reseed = self.segmenter is not None and (
            (self.cfg.reseed_every > 0 and self.frame_index % self.cfg.reseed_every == 0)
            or not prev.gripper.any())
        if reseed:
            new = self.segmenter(rgb)
            c = self.cfg
            grip = associate(new.gripper, prev.gripper, c.max_jump_px, c.min_area_px)
            tgt = associate(new.target, prev.target, c.max_jump_px, c.min_area_px)
            m = EntityMasks(new.structure, grip, tgt)
        else:
            # Flow from the current frame back to the previous one: cur(x) ~ prev(x + f(x)).
            flow = self.dis.calc(gray, self.prev_gray, None)
            m = EntityMasks(prev.structure, self._warp(prev.gripper, flow), self._warp(prev.target, flow))
        self.prev_gray = gray
        return self._finish(m)


class OracleTracker(_Base):
    """Ground-truth masks from the segmentation buffer every frame."""

    name = "oracle"

    def __init__(self, structure_ids: Iterable, gripper_ids: Iterable, target_ids: Iterable = (),
                 ref_id: int | None = None, cfg: TrackConfig | None = None) -> None:
        super().__init__(cfg)
        self.ids = (list(structure_ids), list(gripper_ids), list(target_ids))
        self.ref_id = ref_id

    def _first(self, rgb, masks):
        return masks if masks is not None else EntityMasks.empty(np.asarray(rgb).shape[:2])

    def update(self, rgb: np.ndarray, seg: np.ndarray | None = None) -> EntityMasks:
        if seg is None:
            raise ValueError("oracle tracker: update() needs the segmentation buffer (seg=...)")
        self.frame_index += 1
        m = segment_oracle(seg, *self.ids)
        if self.ref_id is not None:
            self.ref0 = np.asarray(seg) == int(self.ref_id)
        return self._finish(m)


# --- SAM 2 (optional) -----------------------------------------------------------------------------------------
#: Where ``checkpoint: ""`` looks for the SAM 2 weights (not committed: download them there).
SAM2_DEFAULT_CHECKPOINT = weights_dir("perception") / "sam2.1_hiera_tiny.pt"
SAM2_DEFAULT_MODEL_CFG = "configs/sam2.1/sam2.1_hiera_t.yaml"
SAM2_INSTALL = "pip install 'git+https://github.com/facebookresearch/sam2.git'"
SAM2_WEIGHTS_URL = "https://dl.fbaipublicfiles.com/segment_anything_2/092824/sam2.1_hiera_tiny.pt"


def sam2_checkpoint_path(checkpoint: str = "") -> Path:
    """The SAM 2 weights file ``checkpoint`` names ("" = :data:`SAM2_DEFAULT_CHECKPOINT`)."""
    return Path(checkpoint).expanduser() if checkpoint else SAM2_DEFAULT_CHECKPOINT


def sam2_unavailable(checkpoint: str = "", model_cfg: str = SAM2_DEFAULT_MODEL_CFG) -> str | None:
    """Why the ``sam2`` tracker cannot run here (one message naming everything missing and the fix), or None.

    Checks, without importing it, that the ``sam2`` package is installed, that its model config ``model_cfg``
    exists (a path, or a name inside the package, as ``sam2.build_sam.build_sam2`` resolves it) and that the
    checkpoint file exists.
    """
    problems = []
    spec = importlib.util.find_spec("sam2")
    if spec is None:
        problems.append(f"the optional package 'sam2' is not installed (install it: {SAM2_INSTALL})")
    elif model_cfg and not Path(model_cfg).is_file():
        roots = [Path(p) for p in (spec.submodule_search_locations or ())]
        name = model_cfg if model_cfg.endswith(".yaml") else model_cfg + ".yaml"
        if not any((r / name).is_file() for r in roots):
            problems.append(f"model_cfg {model_cfg!r} is neither a file nor a config of the installed sam2 package "
                            f"(e.g. {SAM2_DEFAULT_MODEL_CFG!r})")
    ckpt = sam2_checkpoint_path(checkpoint)
    if not ckpt.is_file():
        problems.append(f"its weights {str(ckpt)!r} do not exist (download {SAM2_WEIGHTS_URL} there, or set "
                        f"tracking.checkpoint to a local SAM 2 checkpoint and tracking.model_cfg to its config)")
    if not problems:
        return None
    return "tracking.sam2 cannot run: " + "; ".join(problems) + \
        ". SAM 2 is optional: tracking=flow (default), reseg or oracle need nothing extra."


def load_sam2_predictor(checkpoint: str = "", model_cfg: str = SAM2_DEFAULT_MODEL_CFG, device: str = "cpu"):
    """``sam2.sam2_image_predictor.SAM2ImagePredictor`` for the local weights (imports ``sam2`` here only).

    Raises:
        RuntimeError: :func:`sam2_unavailable`'s message when the package, config or weights are missing.
    """
    why = sam2_unavailable(checkpoint, model_cfg)
    if why:
        raise RuntimeError(why)
    from sam2.build_sam import build_sam2  # noqa: PLC0415 (optional dependency)
    from sam2.sam2_image_predictor import SAM2ImagePredictor  # noqa: PLC0415

    model = build_sam2(model_cfg, str(sam2_checkpoint_path(checkpoint)), device=device)
    return SAM2ImagePredictor(model)


class Sam2Tracker(_Base):
    """SAM 2 promptable segmentation as a tracker: every frame, each previous gripper / held-brick mask becomes
    a box prompt (grown by ``max_jump_px``) for SAM 2's image predictor; blobs are associated as in ``reseg``;
    the segmenter re-seeds every ``reseed_every`` frames and whenever the gripper mask vanishes. The structure
    mask is the last segmented one (the structure stands still during a step).

    Args:
        predictor: an object with ``set_image(rgb)`` and ``predict(box=..., multimask_output=False) -> (masks,
            scores, logits)`` (SAM 2's ``SAM2ImagePredictor``; :func:`load_sam2_predictor` builds it).
        segmenter: masks for the first frame (when ``reset`` gets none) and for re-seeding.
    """

    name = "sam2"

    def __init__(self, predictor, segmenter: Segmenter | None = None, cfg: TrackConfig | None = None) -> None:
        super().__init__(cfg)
        self.predictor = predictor
        self.segmenter = segmenter

    def _first(self, rgb, masks):
        if masks is None:
            if self.segmenter is None:
                raise ValueError("sam2 tracker: reset() needs masks when no segmenter is given")
            masks = self.segmenter(rgb)
        return masks

    def _box(self, mask: np.ndarray) -> np.ndarray:
        ys, xs = np.nonzero(mask)
        m = float(self.cfg.max_jump_px)
        h, w = mask.shape
        return np.array([max(0.0, xs.min() - m), max(0.0, ys.min() - m), min(w - 1.0, xs.max() + m),
                         min(h - 1.0, ys.max() + m)], dtype=np.float32)

    def _prompted(self, prev: np.ndarray) -> np.ndarray:
        if not prev.any():
            return prev
        masks, _, _ = self.predictor.predict(box=self._box(prev), multimask_output=False)
        new = np.asarray(masks)[0] > 0.5 if np.asarray(masks).ndim == 3 else np.asarray(masks) > 0.5
        c = self.cfg
        return associate(new, prev, c.max_jump_px, c.min_area_px, reacquire=False)

    def update(self, rgb: np.ndarray, seg: np.ndarray | None = None) -> EntityMasks:
        self.frame_index += 1
        prev = self.masks
        c = self.cfg
        reseed = self.segmenter is not None and (
            (c.reseed_every > 0 and self.frame_index % c.reseed_every == 0) or not prev.gripper.any())
        if reseed:
            new = self.segmenter(rgb)
            m = EntityMasks(new.structure, associate(new.gripper, prev.gripper, c.max_jump_px, c.min_area_px),
                            associate(new.target, prev.target, c.max_jump_px, c.min_area_px))
        else:
            self.predictor.set_image(np.ascontiguousarray(rgb))
            grip = self._prompted(prev.gripper)
            tgt = self._prompted(prev.target) & ~grip
            m = EntityMasks(prev.structure, grip, tgt)
        return self._finish(m)


def make_tracker(kind: str, segmenter: Segmenter | None = None, cfg: TrackConfig | None = None,
                 sam2: dict | None = None, **oracle_ids) -> _Base:
    """Build a tracker by name (``reseg``, ``flow``, ``oracle``, ``sam2``).

    ``sam2``: ``{"checkpoint", "model_cfg", "device"}`` for the optional SAM 2 tracker (or ``{"predictor": obj}``).
    """
    if kind == "sam2":
        opts = dict(sam2 or {})
        pred = opts.pop("predictor", None)
        if pred is None:
            pred = load_sam2_predictor(**opts)
        return Sam2Tracker(pred, segmenter, cfg)
    if kind == "reseg":
        if segmenter is None:
            raise ValueError("reseg tracker needs a segmenter")
        return ResegTracker(segmenter, cfg)
    if kind == "flow":
        return FlowTracker(segmenter, cfg)
    if kind == "oracle":
        return OracleTracker(cfg=cfg, **oracle_ids)
    raise ValueError(f"unknown tracker {kind!r}; known: reseg, flow, oracle, sam2")


def track_config(opts: TrackConfig) -> TrackConfig:
    """The plain :class:`TrackConfig` part of a tracker's options (:class:`TrackOptions`, :class:`Sam2Options`)."""
    return TrackConfig(**{f.name: getattr(opts, f.name) for f in dataclasses.fields(TrackConfig)})


@dataclass
class TrackOptions(TrackConfig):
    """Tracker settings (``tracking=reseg|flow|oracle``): :class:`TrackConfig` plus the segmenter that the
    stand-alone tracking stage re-segments with (``segmenter``: unet | color, ``checkpoint``: its U-Net weights);
    the perception pipeline ignores those two and re-segments with its ``segmentation`` option."""

    segmenter: str = "unet"
    checkpoint: str = ""


@dataclass
class Sam2Options(TrackConfig):
    """The optional SAM 2 tracker (``tracking=sam2``): ``checkpoint`` = SAM 2 weights ("" = ``weights/
    sam2.1_hiera_tiny.pt``, not committed), ``model_cfg``, ``device``; ``segmenter`` / ``segmenter_checkpoint``:
    what the tracking stage re-seeds with (the pipeline uses its ``segmentation`` option instead); the rest as
    :class:`TrackConfig`. Missing package or weights fail the config (so validation refuses the recipe)."""

    checkpoint: str = ""
    model_cfg: str = SAM2_DEFAULT_MODEL_CFG
    device: str = "cpu"
    segmenter: str = "unet"
    segmenter_checkpoint: str = ""

    def __post_init__(self) -> None:
        why = sam2_unavailable(self.checkpoint, self.model_cfg)
        if why:
            raise ValueError(why)
