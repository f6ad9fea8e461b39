"""A per-step picture sheet: reference render, observation, aligned M_ref, situated manual (side by side).

The manual a person could follow too: ``step_sheet(...)`` returns one uint8[H, 4W(+gaps), 3] image;
``save_png`` writes it atomically.
"""

from __future__ import annotations

import os
from pathlib import Path

import cv2
import numpy as np

from brickcraft.atomic import atomic_write_bytes
from brickcraft.perception.types import Grounding, SituatedManual, VisualReference


def _tint(rgb: np.ndarray, mask: np.ndarray, color=(0, 255, 255), alpha: float = 0.55) -> np.ndarray:
    out = rgb.astype(np.float32).copy()
    out[mask] = (1 - alpha) * out[mask] + alpha * np.asarray(color, np.float32)
    return out.astype(np.uint8)


def step_sheet(ref: VisualReference, observed_rgb: np.ndarray, grounding: Grounding, manual: SituatedManual,
               scale: int = 3, gap: int = 4) -> np.ndarray:
    """Four panels: rendered reference (M*_ref tinted), observation, observation with M_ref tinted (red when
    the grounding failed), situated manual; each upscaled ``scale`` times (nearest)."""
    obs = np.asarray(observed_rgb, dtype=np.uint8)
    panels = [_tint(ref.rgb, ref.mask_ref), obs,
              _tint(obs, grounding.mask_ref, (0, 255, 255) if grounding.ok else (255, 0, 0)), manual.rgb]
    h = max(p.shape[0] for p in panels)
    row = []
    for i, p in enumerate(panels):
        if p.shape[0] != h:
            p = cv2.resize(p, (int(p.shape[1] * h / p.shape[0]), h), interpolation=cv2.INTER_NEAREST)
        row.append(p)
        if i < len(panels) - 1:
            row.append(np.full((h, gap, 3), 255, np.uint8))
    sheet = np.concatenate(row, axis=1)
    return cv2.resize(sheet, None, fx=scale, fy=scale, interpolation=cv2.INTER_NEAREST) if scale > 1 else sheet


def save_png(path: str | os.PathLike, rgb: np.ndarray) -> Path:
    """Write an RGB image as PNG atomically (hidden temporary, then rename; the usual permissions)."""
    path = Path(path)
    ok, buf = cv2.imencode(".png", cv2.cvtColor(np.ascontiguousarray(rgb), cv2.COLOR_RGB2BGR))
    if not ok:
        raise ValueError(f"could not encode PNG for {path}")
    return atomic_write_bytes(path, buf.tobytes(), fsync=False)
