"""Saving matplotlib figures atomically: a reader never sees a half-written PNG."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from brickcraft.atomic import atomic_save


def save_figure(fig: Any, path: str | Path, close: bool = True, **savefig_kw: Any) -> Path:
    """Write ``fig`` to ``path`` through a hidden temporary in the same folder, then rename it into place.

    Args:
        fig: a matplotlib figure.
        path: destination (its folder is created; it gets the usual ``0666 & ~umask`` permissions).
        close: close the figure afterwards (also when saving fails).
        savefig_kw: passed to ``fig.savefig`` (``dpi``, ``bbox_inches``...).
    """
    path = Path(path)
    try:
        # the temporary keeps the suffix (matplotlib picks the format from it); no fsync: a picture is cheap
        # to redraw, and a plan writes one per step
        atomic_save(path, lambda tmp: fig.savefig(tmp, **savefig_kw), fsync=False)
    finally:
        if close:
            import matplotlib.pyplot as plt

            plt.close(fig)
    return path
