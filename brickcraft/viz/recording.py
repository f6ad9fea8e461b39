"""Run recordings: rerun `.rrd` files with cameras, bricks in 3D, plan steps, actions and wrist force.

Each Recorder owns its own RecordingStream, so several recordings (or process-pool workers) never share
global rerun state. The stream is written to a hidden temporary beside the final file (see
:mod:`brickcraft.atomic`) and moved into place by :meth:`Recorder.close`: a reader never sees a truncated
``run.rrd``, a recording left by an exception in a ``with`` block is removed, and one of a killed process is a
hidden temporary naming its pid that :func:`brickcraft.atomic.sweep_stale` removes.
"""

from __future__ import annotations

import contextlib
import os
from pathlib import Path
from typing import Iterable, Sequence

import numpy as np

from brickcraft.atomic import FILE_MODE, temp_path


class Recorder:
    """Writes one `.rrd` file; every method is a no-op when ``path`` is None.

    Args:
        path: output `.rrd` path, or None to record nothing.
        app_id: rerun application id.
        recording_id: stable id (e.g. recipe + seed) so re-runs are comparable.
    """

    def __init__(self, path: str | Path | None, app_id: str = "brickcraft", recording_id: str | None = None) -> None:
        self.path = Path(path) if path is not None else None
        self._rec = None
        self._frame = 0
        if self.path is None:
            return
        import rerun as rr

        self._rr = rr
        self.path.parent.mkdir(parents=True, exist_ok=True)
        # Write to a hidden temporary; close() renames, so a killed run never leaves a truncated run.rrd.
        self._tmp = temp_path(self.path)
        self._rec = rr.RecordingStream(app_id, recording_id=recording_id)
        try:
            self._rec.save(str(self._tmp))
        except BaseException:
            self._rec = None
            self._remove_tmp()
            raise

    @property
    def enabled(self) -> bool:
        return self._rec is not None

    def set_frame(self, frame: int, sim_time_s: float | None = None) -> None:
        """Move the recording's clocks: control-cycle index and simulated time."""
        self._frame = frame
        if not self._rec:
            return
        self._rec.set_time("frame", sequence=frame)
        if sim_time_s is not None:
            self._rec.set_time("sim_time", duration=float(sim_time_s))

    def image(self, entity: str, rgb: np.ndarray) -> None:
        """Log an RGB image ``uint8[H,W,3]`` (or a bool/float mask ``[H,W]``)."""
        if not self._rec:
            return
        arr = np.asarray(rgb)
        if arr.dtype == bool:
            arr = arr.astype(np.uint8) * 255
        self._rec.log(entity, self._rr.Image(arr))

    def bricks(self, entity: str, centers_m: Sequence[Sequence[float]], half_sizes_m: Sequence[Sequence[float]],
               quats_xyzw: Sequence[Sequence[float]] | None = None, colors: Sequence[Sequence[int]] | None = None,
               labels: Sequence[str] | None = None) -> None:
        """Log bricks as 3D boxes (world frame, metres)."""
        if not self._rec:
            return
        kwargs = {}
        if quats_xyzw is not None:
            kwargs["quaternions"] = [self._rr.Quaternion(xyzw=q) for q in quats_xyzw]
        self._rec.log(entity, self._rr.Boxes3D(centers=centers_m, half_sizes=half_sizes_m, colors=colors,
                                               labels=labels, **kwargs))

    def scalars(self, prefix: str, values: dict[str, float] | Iterable[tuple[str, float]]) -> None:
        """Log named scalars under ``prefix/`` (actions, wrist force, scores)."""
        if not self._rec:
            return
        items = values.items() if isinstance(values, dict) else values
        for name, v in items:
            self._rec.log(f"{prefix}/{name}", self._rr.Scalars([float(v)]))

    def text(self, entity: str, text: str) -> None:
        """Log a text entry (the plan step, a failure reason)."""
        if not self._rec:
            return
        self._rec.log(entity, self._rr.TextLog(text))

    def _disconnect(self) -> None:
        rec, self._rec = self._rec, None
        rec.flush()
        try:
            rec.disconnect()
        except Exception:  # older SDKs have no disconnect; flush already wrote everything
            pass

    def _remove_tmp(self) -> None:
        with contextlib.suppress(OSError):
            os.unlink(self._tmp)

    def close(self) -> None:
        """Flush and move the recording into place (with the usual file permissions)."""
        if not self._rec:
            return
        try:
            self._disconnect()
            os.chmod(self._tmp, FILE_MODE)
            os.replace(self._tmp, self.path)
        except BaseException:
            self._remove_tmp()
            raise

    def abort(self) -> None:
        """Stop recording and remove the unfinished file (nothing is left at ``path``)."""
        if not self._rec:
            return
        try:
            self._disconnect()
        finally:
            self._remove_tmp()

    def __enter__(self) -> "Recorder":
        return self

    def __exit__(self, exc_type: object, *exc: object) -> None:
        if exc_type is None:
            self.close()
        else:  # an interrupted recording is not an artifact
            self.abort()


def recorded_entities(path: str | Path) -> set[str]:
    """Entity paths stored in an `.rrd` file (used to check a recording is readable and complete)."""
    from rerun.chunk import RrdReader

    return {str(chunk.entity_path) for chunk in RrdReader(str(path)).stream()}
