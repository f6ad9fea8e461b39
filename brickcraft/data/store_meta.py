"""Strict reading of an episode store's ``meta.json`` and index lines, and the recording-settings comparison.

Both files are read with :func:`brickcraft.safeload.load_json`: a duplicate key, a line that is not an entry, or
an episode listed twice is a :class:`StoreError` naming the file and line. :func:`recording_diff` compares the
settings a store was recorded with to those asked for. :mod:`brickcraft.data.store` (the store itself) re-exports
:class:`StoreError` and :func:`recording_diff`.
"""

from __future__ import annotations

import json
import logging
from pathlib import Path
from typing import Any

import numpy as np

from brickcraft.safeload import SafeLoadError, load_json

log = logging.getLogger("brickcraft.data")


class StoreError(RuntimeError):
    """A store that is missing, malformed or incompatible with what is asked of it."""

    #: The user's data or settings are at fault, not the code: the CLI reports it as bad input (exit 2).
    bad_input = True


def _json_default(o: Any) -> Any:
    if isinstance(o, np.generic):
        return o.item()
    if isinstance(o, np.ndarray):
        return o.tolist()
    if isinstance(o, Path):
        return str(o)
    raise TypeError(f"not JSON-serialisable in episode metadata: {type(o).__name__}")


def read_meta(meta_path: Path) -> dict[str, Any]:
    """``meta.json`` read strictly: malformed JSON, a duplicate key or no JSON object is a :class:`StoreError`."""
    try:
        meta = load_json(meta_path.read_bytes(), str(meta_path))
    except SafeLoadError as exc:
        raise StoreError(str(exc)) from None
    if not isinstance(meta, dict):
        raise StoreError(f"{meta_path}: expected a JSON object, got {type(meta).__name__}")
    return meta


def read_index(p: Path, cache: dict[str | None, tuple[tuple, dict[int, dict]]], layer: str | None = None
               ) -> dict[int, dict]:
    """Episode -> entry, one line each, of the index file ``p`` (``cache``: the store's parsed copies, by layer).

    A torn last line (no final newline: a foreign append cut short; this code rewrites the index whole) is
    left out with a warning: its episode is simply not done. Any other bad line (not JSON, a duplicate key,
    not an entry, an episode listed twice) raises :class:`StoreError` naming the file and line.
    """
    out: dict[int, dict] = {}
    try:
        st = p.stat()
    except FileNotFoundError:
        return out
    key = (st.st_mtime_ns, st.st_size, st.st_ino)
    cached = cache.get(layer)
    if cached is not None and cached[0] == key:
        return dict(cached[1])
    try:
        text = p.read_bytes().decode("utf-8")
    except UnicodeDecodeError as exc:
        raise StoreError(f"{p}: not UTF-8 text (byte {exc.start})") from None
    lines = text.splitlines()
    first_line: dict[int, int] = {}
    for n, line in enumerate(lines, 1):
        if not line.strip():
            continue
        try:
            e = load_json(line, str(p))
        except SafeLoadError as exc:
            if exc.key is None and n == len(lines) and not text.endswith("\n"):
                log.warning("%s: line %d is torn (an unfinished write); its episode is not counted", p, n)
                continue
            what = f"duplicate key {exc.key!r}" if exc.key is not None else exc.detail.split(": ", 1)[-1]
            raise StoreError(f"{p}: line {n}: {what}") from None
        ep = e.get("episode") if isinstance(e, dict) else None
        if isinstance(ep, bool) or not isinstance(ep, int):
            raise StoreError(f"{p}: line {n}: not an index entry (needs an integer 'episode')")
        if ep in first_line:
            raise StoreError(f"{p}: line {n}: episode {ep} is listed twice (first at line {first_line[ep]})")
        first_line[ep] = n
        out[ep] = e
    cache[layer] = (key, dict(out))
    return out


_ABSENT = object()


def _shown(value: Any) -> str:
    return "(absent)" if value is _ABSENT else repr(value)


def _plain(value: Any) -> Any:
    """``value`` as it reads back from JSON (tuples become lists, numpy scalars Python numbers)."""
    return json.loads(json.dumps(value, default=_json_default))


def _same_setting(a: Any, b: Any) -> bool:
    # 2 and 2.0 are one setting (an override may give an int for a float field); True and 1 are not
    return a == b and isinstance(a, bool) == isinstance(b, bool)


def recording_diff(stored: dict[str, Any], asked: dict[str, Any]) -> dict[str, tuple[Any, Any]]:
    """Keys whose recording settings differ: key -> (stored value, asked value); a missing key is ``_ABSENT``."""
    stored, asked = _plain(stored), _plain(asked)
    out = {}
    for k in sorted(set(stored) | set(asked)):
        a, b = stored.get(k, _ABSENT), asked.get(k, _ABSENT)
        if not _same_setting(a, b):
            out[k] = (a, b)
    return out
