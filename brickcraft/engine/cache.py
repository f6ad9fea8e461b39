"""Content-addressed cache of stage outputs, stored in formats that cannot run code.

Key = SHA-256 over (stage name, stage version, resolved config, digests of the inputs). An entry is one file
``<cache_dir>/<key[:2]>/<key>.entry``::

    b"BCCACHE2" | JSON length (8 bytes) | npz length (8 bytes) | SHA-256 of JSON + npz (32 bytes) | JSON | npz

The JSON holds the format name, the key, the value (outputs and replayed metrics, see
:mod:`brickcraft.engine.codec`) and the manifest of the files the node wrote into its run folder; the ``.npz``
part holds the arrays and is read with ``allow_pickle=False``. Those files are kept once by content under
``<cache_dir>/files/<sha[:2]>/<sha256>`` and hard-linked (or copied) into the run folder of a later hit.

Nothing in an entry is executed: no pickle is ever loaded (entries of the old ``.pkl`` format are ignored with a
warning), and objects are rebuilt only through codecs registered in the code. So a recipe may point
``cache_dir`` at any folder, even one shipped with the recipe: a crafted entry can at worst be a miss or give
values of the registered types, it cannot run code. An entry that does not decode (truncated, bad checksum,
bad JSON, an unknown type name, a missing or altered file) is a miss with a warning, never a crash.

Every file is written through :mod:`brickcraft.atomic` (hidden temporary, ``os.replace``), so a process killed
mid-write leaves at most a hidden temporary naming its pid, which a later write into that folder sweeps away.
"""

from __future__ import annotations

import dataclasses
import hashlib
import logging
import os
import re
import shutil
from dataclasses import dataclass, field
from pathlib import Path, PurePosixPath
from typing import Any, Iterable, Mapping

from brickcraft.atomic import atomic_path, atomic_write_bytes, atomic_write_text, sweep_stale, temp_path
from brickcraft.engine.codec import CodecError, decode, encode, load_arrays, parse_json, save_arrays, to_json
from brickcraft.engine.digest import UndigestableError, digest

__all__ = ["Cache", "CacheEntry", "CodecError", "FORMAT", "MAGIC", "atomic_write_bytes", "atomic_write_text",
           "cache_key"]

MAGIC = b"BCCACHE2"
FORMAT = "brickcraft-cache/2"
_HEADER_LEN = len(MAGIC) + 8 + 8 + 32
_HEX64 = re.compile(r"^[0-9a-f]{64}$")  # cache keys and file hashes
log = logging.getLogger("brickcraft.cache")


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


@dataclass
class CacheEntry:
    """A decoded cache entry.

    Attributes:
        value: the stored value.
        files: (path relative to the node's folder, SHA-256, size) of each file the node wrote.
        folder: the node had a run folder (recreated on a hit even when it holds no files).
    """

    value: Any
    files: list[tuple[str, str, int]] = field(default_factory=list)
    folder: bool = False


class EntryInvalid(Exception):
    """Raised inside :meth:`Cache.load` for an entry that must be ignored (the message says why)."""


def _safe_rel(rel: Any) -> str:
    """``rel`` when it is a plain relative path inside a folder (no ``..``, not absolute); else raise."""
    if type(rel) is not str or not rel or "\x00" in rel or "\\" in rel:
        raise EntryInvalid(f"bad file name {rel!r}")
    p = PurePosixPath(rel)
    if p.is_absolute() or any(part in ("", ".", "..") for part in p.parts) or str(p) != rel:
        raise EntryInvalid(f"file name {rel!r} leaves the node's folder")
    return rel


def _hash_file(path: Path) -> tuple[str, int]:
    h = hashlib.sha256()
    n = 0
    with open(path, "rb") as fh:
        while chunk := fh.read(1 << 20):
            h.update(chunk)
            n += len(chunk)
    return h.hexdigest(), n


def _is_temporary(name: str) -> bool:
    # hidden temporaries of brickcraft.atomic (``.<name>.tmp-<pid>-<hex>``) are never part of an artifact
    return name.startswith(".") and ".tmp-" in name


def snapshot(folder: Path) -> dict[str, tuple[int, int, int]]:
    """Relative path -> (mtime_ns, size, inode) of the regular files under ``folder`` ({} when absent)."""
    out: dict[str, tuple[int, int, int]] = {}
    if not folder.is_dir():
        return out
    for dirpath, dirnames, filenames in os.walk(folder):
        dirnames.sort()
        for name in sorted(filenames):
            if _is_temporary(name):
                continue
            p = Path(dirpath) / name
            try:
                st = p.lstat()
            except OSError:
                continue
            if not p.is_symlink() and os.path.isfile(p):
                out[p.relative_to(folder).as_posix()] = (st.st_mtime_ns, st.st_size, st.st_ino)
    return out


def changed_files(folder: Path, before: Mapping[str, tuple[int, int, int]]) -> list[str]:
    """Files under ``folder`` that are new or changed since ``before`` (a :func:`snapshot`)."""
    now = snapshot(folder)
    return [rel for rel, st in now.items() if before.get(rel) != st]


class Cache:
    """A folder of cached stage outputs.

    Args:
        root: the cache folder (the engine uses ``outputs/.cache`` unless the recipe sets ``cache_dir``; any
            folder is safe, see the module docstring).
    """

    def __init__(self, root: str | Path) -> None:
        self.root = Path(root)
        self._swept: set[Path] = set()

    def path(self, key: str) -> Path:
        """Where the entry of ``key`` lives."""
        return self.root / key[:2] / f"{key}.entry"

    def blob_path(self, sha: str) -> Path:
        """Where the file with content hash ``sha`` lives."""
        return self.root / "files" / sha[:2] / sha

    # ------------------------------------------------------------ reading
    def get(self, key: str) -> Any:
        """The stored value for ``key``, or None when absent or unusable (see :meth:`load`)."""
        entry = self.load(key)
        return None if entry is None else entry.value

    def load(self, key: str) -> CacheEntry | None:
        """The entry for ``key``: None when absent; None with a warning when it cannot be used."""
        p = self.path(key)
        try:
            blob = p.read_bytes()
        except FileNotFoundError:
            old = p.with_suffix(".pkl")
            if old.exists():
                log.warning("cache entry %s is in the old pickle format; ignored (never unpickled), recomputing",
                            old.name)
            return None
        except OSError as exc:
            log.warning("cache entry %s unreadable (%s); recomputing", p.name, exc)
            return None
        try:
            return self._decode(key, blob)
        except (EntryInvalid, CodecError) as exc:
            log.warning("cache entry %s ignored: %s; recomputing", p.name, exc)
            return None
        except Exception as exc:  # whatever a crafted entry provokes, it is only a miss
            log.warning("cache entry %s ignored: %s: %s; recomputing", p.name, type(exc).__name__, exc)
            return None

    def _decode(self, key: str, blob: bytes) -> CacheEntry:
        if len(blob) < _HEADER_LEN or blob[: len(MAGIC)] != MAGIC:
            raise EntryInvalid("not a brickcraft cache entry or incomplete (no valid header)")
        o = len(MAGIC)
        n_json = int.from_bytes(blob[o: o + 8], "little")
        n_npz = int.from_bytes(blob[o + 8: o + 16], "little")
        checksum = blob[o + 16: _HEADER_LEN]
        payload = blob[_HEADER_LEN:]
        if len(payload) != n_json + n_npz or hashlib.sha256(payload).digest() != checksum:
            raise EntryInvalid("incomplete or corrupt (checksum mismatch)")
        doc = parse_json(payload[:n_json])
        if not isinstance(doc, dict) or doc.get("format") != FORMAT:
            raise EntryInvalid(f"unknown format {doc.get('format') if isinstance(doc, dict) else None!r}")
        if doc.get("key") != key:
            raise EntryInvalid("it is stored under another key")
        value = decode(doc.get("value"), load_arrays(payload[n_json:]))
        files = []
        raw = doc.get("files", [])
        if not isinstance(raw, list):
            raise EntryInvalid("bad file list")
        for item in raw:
            if not (isinstance(item, list) and len(item) == 3):
                raise EntryInvalid("bad file list entry")
            rel, sha, size = _safe_rel(item[0]), item[1], item[2]
            if type(sha) is not str or not _HEX64.match(sha) or type(size) is not int or size < 0:
                raise EntryInvalid(f"bad hash or size for {rel!r}")
            b = self.blob_path(sha)
            try:
                got = _hash_file(b)
            except OSError:
                raise EntryInvalid(f"its file {rel!r} is missing") from None
            if got != (sha, size):
                _remove(b)  # altered in place (e.g. through a hard link); the next write stores it again
                raise EntryInvalid(f"its file {rel!r} was altered")
            files.append((rel, sha, size))
        return CacheEntry(value, files, bool(doc.get("folder", False)))

    def materialize(self, entry: CacheEntry, folder: Path) -> None:
        """Put ``entry``'s files into ``folder`` (a node's run folder): hard links when possible, else copies.

        Raises:
            OSError: a file could not be placed (the caller recomputes).
        """
        if entry.folder or entry.files:
            folder.mkdir(parents=True, exist_ok=True)
        for rel, sha, _ in entry.files:
            dest = folder / rel
            dest.parent.mkdir(parents=True, exist_ok=True)
            src = self.blob_path(sha)
            tmp = temp_path(dest)
            try:
                os.link(src, tmp)
                os.replace(tmp, dest)
            except OSError:
                _remove(tmp)
                with atomic_path(dest, fsync=False) as t:
                    shutil.copyfile(src, t)

    # ------------------------------------------------------------ writing
    def _sweep(self, folder: Path) -> None:
        if folder not in self._swept:
            self._swept.add(folder)
            sweep_stale(folder)

    def put(self, key: str, value: Any, folder: Path | None = None, files: Iterable[str] = (),
            had_folder: bool = False) -> bool:
        """Store ``value`` (and the listed ``files`` of ``folder``) under ``key``.

        Returns:
            False (with a warning) when writing failed; the cache is then simply without this entry.

        Raises:
            CodecError: ``value`` has a part with no codec (the caller treats the call as uncacheable).
        """
        if not _HEX64.match(key):
            raise ValueError(f"bad cache key {key!r}")
        tree, arrays = encode(value)
        try:
            manifest = [self._store_file(folder, rel) for rel in files] if folder is not None else []
            doc = {"format": FORMAT, "key": key, "value": tree, "files": manifest, "folder": bool(had_folder)}
            body, npz = to_json(doc), save_arrays(arrays)
            payload = body + npz
            header = MAGIC + len(body).to_bytes(8, "little") + len(npz).to_bytes(8, "little") + \
                hashlib.sha256(payload).digest()
            p = self.path(key)
            p.parent.mkdir(parents=True, exist_ok=True)
            self._sweep(p.parent)
            atomic_write_bytes(p, header + payload)
        except OSError as exc:
            log.warning("outputs not cached (%s: %s)", type(exc).__name__, exc)
            return False
        return True

    def _store_file(self, folder: Path, rel: str) -> list[Any]:
        src = folder / rel
        sha, size = _hash_file(src)
        dest = self.blob_path(sha)
        try:
            if dest.stat().st_size == size:
                return [rel, sha, size]  # already stored (content-addressed); checked again on every read
        except FileNotFoundError:
            pass
        dest.parent.mkdir(parents=True, exist_ok=True)
        self._sweep(dest.parent)
        # a copy, not a link: editing the run folder's file later must not alter the cache
        with atomic_path(dest) as t:
            shutil.copyfile(src, t)
        return [rel, sha, size]


def _remove(p: Path) -> None:
    try:
        os.unlink(p)
    except OSError:
        pass
