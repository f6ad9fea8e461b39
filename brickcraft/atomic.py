"""Atomic file writes: the one place every artifact writer goes through.

A file is written under a hidden temporary name in its own folder (``.<name>.tmp-<pid>-<random><suffix>``),
flushed, given the usual permissions (``0o666`` less the process umask, as ``open`` would give; ``mkstemp``
alone gives 0600) and then ``os.replace``d onto its final name. A reader therefore sees the old file or the
new one, never half of one. A writer that raises removes its temporary; one killed outright (SIGKILL) leaves a
hidden temporary that names its process, which :func:`sweep_stale` removes once that process is gone.

This module sits below every layer (it imports nothing from brickcraft) so that any package may use it.
"""

from __future__ import annotations

import contextlib
import os
import re
import secrets
from pathlib import Path
from typing import Any, Callable, Iterator, Union

PathLike = Union[str, "os.PathLike[str]"]

_STALE = re.compile(r"^\..+\.tmp-(\d+)-[0-9a-f]{8}")


def _umask() -> int:
    old = os.umask(0)
    os.umask(old)
    return old


FILE_MODE = 0o666 & ~_umask()


def temp_path(path: PathLike) -> Path:
    """A hidden temporary name beside ``path`` that keeps its suffix (writers such as OpenCV pick the format
    from it) and names this process (so a sweeper can tell a live writer from a dead one)."""
    p = Path(path)
    return p.with_name(f".{p.name}.tmp-{os.getpid()}-{secrets.token_hex(4)}{p.suffix}")


def _remove(p: Path) -> None:
    with contextlib.suppress(OSError):
        os.unlink(p)


@contextlib.contextmanager
def atomic_path(path: PathLike, *, fsync: bool = True) -> Iterator[Path]:
    """Yield a temporary path to write to; on success it replaces ``path`` atomically.

    For writers that take a file name (``np.savez``, ``torch.save``, ``cv2.imwrite``, ``fig.savefig``). The
    parent folder is created. On any exception the temporary is removed and ``path`` is left untouched.
    """
    final = Path(path)
    final.parent.mkdir(parents=True, exist_ok=True)
    tmp = temp_path(final)
    try:
        yield tmp
        if not tmp.exists():
            raise FileNotFoundError(f"the writer produced no file for {final}")
        os.chmod(tmp, FILE_MODE)
        if fsync:
            fd = os.open(tmp, os.O_RDONLY)
            try:
                os.fsync(fd)
            finally:
                os.close(fd)
        os.replace(tmp, final)
    except BaseException:
        _remove(tmp)
        raise


def atomic_write_bytes(path: PathLike, data: bytes, *, fsync: bool = True) -> Path:
    """Write ``data`` to ``path`` atomically and return the path."""
    with atomic_path(path, fsync=fsync) as tmp:
        with open(tmp, "wb") as fh:
            view = memoryview(data)
            while view:  # chunked so a test can interrupt between chunks
                n = fh.write(view[: 1 << 20])
                view = view[n:]
            fh.flush()
    return Path(path)


def atomic_write_text(path: PathLike, text: str, *, fsync: bool = True) -> Path:
    """UTF-8 text version of :func:`atomic_write_bytes`."""
    return atomic_write_bytes(path, text.encode("utf-8"), fsync=fsync)


def atomic_save(path: PathLike, write: Callable[[Path], Any], *, fsync: bool = True) -> Path:
    """Call ``write(tmp_path)`` and move the result onto ``path`` atomically (see :func:`atomic_path`)."""
    with atomic_path(path, fsync=fsync) as tmp:
        write(tmp)
    return Path(path)


def atomic_savez(path: PathLike, compressed: bool = True, **arrays: Any) -> Path:
    """``np.savez[_compressed]`` to ``path`` atomically (the temporary keeps the ``.npz`` suffix)."""
    import numpy as np

    def write(tmp: Path) -> None:
        with open(tmp, "wb") as fh:
            (np.savez_compressed if compressed else np.savez)(fh, **arrays)

    return atomic_save(path, write)


def pid_alive(pid: int) -> bool:
    """Whether process ``pid`` runs (a zombie, dead but not yet reaped by its parent, counts as gone)."""
    if pid == os.getpid():
        return True
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    try:
        with open(f"/proc/{pid}/stat", "rb") as f:
            state = f.read().rsplit(b")", 1)[1].split()[0]
    except (OSError, IndexError):
        return True  # no /proc (macOS): trust kill(0)
    return state not in (b"Z", b"X")


def sweep_stale(folder: PathLike, recursive: bool = False) -> list[Path]:
    """Remove hidden temporaries (see :func:`temp_path`) left in ``folder`` by processes that no longer run.

    Returns the removed paths. Temporaries of live processes (another run writing there now) are kept.
    """
    root = Path(folder)
    if not root.is_dir():
        return []
    removed = []
    for p in (root.rglob(".*.tmp-*") if recursive else root.glob(".*.tmp-*")):
        m = _STALE.match(p.name)
        if m and p.is_file() and not pid_alive(int(m.group(1))):
            _remove(p)
            removed.append(p)
    return removed
