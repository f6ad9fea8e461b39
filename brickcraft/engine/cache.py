"""Content-addressed cache of stage outputs.

Key = SHA-256 over (stage name, stage version, resolved config, digests of the inputs). An entry is one file
``<cache_dir>/<key[:2]>/<key>.pkl``: a header (magic, payload length, payload SHA-256) followed by the pickled
outputs. Writes go to a temporary name in the same folder, are fsynced, then ``os.replace``d into place, so a
process killed mid-write leaves at most a stray ``*.tmp`` file; a reader also re-checks length and checksum, so a
torn or truncated entry is never trusted (it is reported and ignored).
"""

from __future__ import annotations

import dataclasses
import hashlib
import logging
import os
import pickle
import tempfile
from pathlib import Path
from typing import Any, Mapping

from brickcraft.engine.digest import UndigestableError, digest

MAGIC = b"BCCACHE1"
_HEADER_LEN = len(MAGIC) + 8 + 32
log = logging.getLogger("brickcraft.cache")


def _umask() -> int:
    old = os.umask(0)
    os.umask(old)
    return old


_FILE_MODE = 0o666 & ~_umask()


def cache_key(stage_name: str, version: str, config: Any, inputs: Mapping[str, Any], seed: int | None = None,
              salt: Any = None) -> str:
    """The cache key of one stage call.

    Args:
        seed: included for stages whose outputs depend on ``ctx.seed``.
        salt: the stage's ``cache_salt()`` (e.g. the content of a file its config names).

    Raises:
        UndigestableError: when the config or an input has no content digest (the call is uncacheable).
    """
    cfg = dataclasses.asdict(config) if dataclasses.is_dataclass(config) and not isinstance(config, type) else config
    parts = [stage_name, str(version), digest(cfg), f"seed={seed}", f"salt={digest(salt)}"]
    for port in sorted(inputs):
        try:
            parts.append(f"{port}={digest(inputs[port])}")
        except UndigestableError as exc:
            raise UndigestableError(f"input {port!r}: {exc}") from None
    return hashlib.sha256("\n".join(parts).encode()).hexdigest()


def _write_all(fd: int, data: bytes) -> None:
    """Write ``data`` fully to ``fd`` (one place a test can interrupt to simulate a kill mid-write)."""
    view = memoryview(data)
    while view:
        n = os.write(fd, view[: 1 << 20])
        view = view[n:]


def atomic_write_bytes(path: Path, data: bytes) -> None:
    """Write ``data`` to ``path`` atomically: temp file in the same folder, fsync, ``os.replace``."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        os.fchmod(fd, _FILE_MODE)
        _write_all(fd, data)
        os.fsync(fd)
    except BaseException:
        os.close(fd)
        _unlink(tmp)
        raise
    os.close(fd)
    try:
        os.replace(tmp, path)
    except BaseException:
        _unlink(tmp)
        raise


def atomic_write_text(path: Path, text: str) -> None:
    """Text version of :func:`atomic_write_bytes` (UTF-8)."""
    atomic_write_bytes(path, text.encode("utf-8"))


def _unlink(p: str | Path) -> None:
    try:
        os.unlink(p)
    except OSError:
        pass


class Cache:
    """A folder of cached stage outputs.

    Args:
        root: the cache folder (the engine uses ``outputs/.cache`` unless the recipe sets ``cache_dir``).
    """

    def __init__(self, root: str | Path) -> None:
        self.root = Path(root)

    def path(self, key: str) -> Path:
        return self.root / key[:2] / f"{key}.pkl"

    def get(self, key: str) -> Any:
        """The stored value for ``key``, or None when absent, incomplete or corrupt."""
        p = self.path(key)
        try:
            blob = p.read_bytes()
        except FileNotFoundError:
            return None
        except OSError as exc:
            log.warning("cache entry %s unreadable (%s); recomputing", p.name, exc)
            return None
        if len(blob) < _HEADER_LEN or blob[: len(MAGIC)] != MAGIC:
            log.warning("cache entry %s is incomplete (no valid header); ignored", p.name)
            return None
        n = int.from_bytes(blob[len(MAGIC): len(MAGIC) + 8], "little")
        checksum = blob[len(MAGIC) + 8: _HEADER_LEN]
        payload = blob[_HEADER_LEN:]
        if len(payload) != n or hashlib.sha256(payload).digest() != checksum:
            log.warning("cache entry %s is incomplete or corrupt (checksum mismatch); ignored", p.name)
            return None
        try:
            value = pickle.loads(payload)
        except Exception as exc:  # a class that moved or changed shape since the entry was written
            log.warning("cache entry %s cannot be unpickled (%s); recomputing", p.name, exc)
            return None
        return value

    def put(self, key: str, value: Any) -> bool:
        """Store ``value`` under ``key``; returns False (and logs why) when it cannot be pickled."""
        try:
            payload = pickle.dumps(value, protocol=pickle.HIGHEST_PROTOCOL)
        except Exception as exc:
            log.warning("outputs not cached (cannot pickle: %s)", exc)
            return False
        header = MAGIC + len(payload).to_bytes(8, "little") + hashlib.sha256(payload).digest()
        atomic_write_bytes(self.path(key), header + payload)
        return True
