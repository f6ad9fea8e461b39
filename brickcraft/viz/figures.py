"""Saving matplotlib figures atomically: a reader never sees a half-written PNG."""

from __future__ import annotations

import os
import tempfile
from pathlib import Path
from typing import Any


def save_figure(fig: Any, path: str | Path, close: bool = True, **savefig_kw: Any) -> Path:
    """Write ``fig`` to ``path`` through a temporary file in the same folder, then rename it into place.

    Args:
        fig: a matplotlib figure.
        path: destination (its folder is created).
        close: close the figure afterwards (also when saving fails).
        savefig_kw: passed to ``fig.savefig`` (``dpi``, ``bbox_inches``...).
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.stem}.", suffix=path.suffix or ".png", dir=path.parent)
    os.close(fd)
    try:
        fig.savefig(tmp, **savefig_kw)
        os.chmod(tmp, 0o644)  # mkstemp makes 0600 files
        os.replace(tmp, path)
    finally:
        if close:
            import matplotlib.pyplot as plt

            plt.close(fig)
        if os.path.exists(tmp):
            os.unlink(tmp)
    return path
