"""The zoom view: a high-resolution crop of the workspace camera centred on the grounded reference brick.

At 96 px the workspace camera sees about 3.4 mm per pixel at the structure, while a brick engages only within
3 mm. The world renders the same (jittered, uncalibrated) camera a second time at ``factor`` times the resolution
(view ``workspace_hi``, :class:`~brickcraft.sim.config.WorldConfig` ``hi_factor``); the learned skill crops a
``size`` x ``size`` window of it around the reference: the centroid of the alignment's ``M_ref`` in the 96-px
situated manual, fixed for the skill execution. The crop is therefore centred by pixels, not by calibration: a
camera that is off by a few millimetres or degrees moves the reference and the held brick together in the image,
and their offset in the crop (about 1.1 mm per pixel at ``factor`` 3) is what placing the brick needs.

Demonstrations record the same crop (``zoom_rgb``), centred on the ground-truth reference mask's centroid in the
first frame plus a small Gaussian offset (the alignment's centring error; :func:`noisy_centre`).

The *wrist* zoom (``zoom_source: wrist``, :func:`wrist_zoom`) is a fixed window of the hand camera rendered at 2x
(view ``wrist_hi``): the camera is rigid on the hand, so the window just beyond the held brick, where the studs
below it appear, is fixed calibration (``WRIST_ZOOM_CENTRE_PX``) and needs no grounding.
"""

from __future__ import annotations

import numpy as np

#: the default magnification of ``workspace_hi`` over ``workspace``
DEFAULT_FACTOR = 3
#: side of the crop (pixels of ``workspace_hi``)
DEFAULT_SIZE = 96


#: zoom sources: the workspace camera centred on the grounded reference, or the fixed wrist window
ZOOM_SOURCES = ("workspace", "wrist")
#: the wrist zoom's window centre (u, v) in base-resolution wrist pixels: beyond the held brick's image, where the
#: brick below it appears at the seating (measured on hover demonstrations of the 96-px wrist camera)
WRIST_ZOOM_CENTRE_PX = (48.0, 40.0)


def wrist_zoom(wrist_hi: np.ndarray, base_px: int = 96, size: int = DEFAULT_SIZE) -> np.ndarray:
    """uint8[size,size,3]: the fixed window of the 2x wrist view ``wrist_hi`` (``2 * base_px`` square) around
    :data:`WRIST_ZOOM_CENTRE_PX` (scaled from a ``base_px`` wrist image)."""
    img = np.asarray(wrist_hi, dtype=np.uint8)
    factor = max(1, int(round(img.shape[0] / float(base_px))))
    centre = np.asarray(WRIST_ZOOM_CENTRE_PX, dtype=float) * base_px / 96.0
    return zoom_crop(img, centre, factor, size)


def mask_centroid_px(mask: np.ndarray) -> np.ndarray | None:
    """float[2] ``(u, v)`` centroid of ``mask: bool[H,W]`` in continuous pixel coordinates (pixel (i, j) spans
    u in [j, j+1), v in [i, i+1)); None for an empty mask."""
    ii, jj = np.nonzero(np.asarray(mask, dtype=bool))
    if ii.size == 0:
        return None
    return np.array([jj.mean() + 0.5, ii.mean() + 0.5])


def noisy_centre(centre_px: np.ndarray, rng: np.random.Generator, std_px: float = 1.0) -> np.ndarray:
    """``centre_px`` plus N(0, ``std_px``) per axis (pixels of the base-resolution image)."""
    return np.asarray(centre_px, dtype=float) + rng.normal(0.0, float(std_px), 2)


def zoom_crop(image_hi: np.ndarray, centre_px: np.ndarray, factor: int = DEFAULT_FACTOR,
              size: int = DEFAULT_SIZE) -> np.ndarray:
    """uint8[size,size,3]: the window of ``image_hi`` (``factor`` x the base resolution) centred on
    ``centre_px`` (``(u, v)`` in base-resolution pixels); outside the image the edge pixels repeat."""
    img = np.asarray(image_hi, dtype=np.uint8)
    if img.ndim != 3 or img.shape[2] != 3:
        raise ValueError(f"zoom_crop: image must be uint8[H,W,3], got {img.shape}")
    if factor < 1 or size < 1:
        raise ValueError(f"zoom_crop: factor and size must be >= 1, got {factor}, {size}")
    cu, cv = (np.asarray(centre_px, dtype=float) * factor)
    left, top = int(round(cu - size / 2.0)), int(round(cv - size / 2.0))
    rows = np.clip(np.arange(top, top + size), 0, img.shape[0] - 1)
    cols = np.clip(np.arange(left, left + size), 0, img.shape[1] - 1)
    return np.ascontiguousarray(img[rows][:, cols])
