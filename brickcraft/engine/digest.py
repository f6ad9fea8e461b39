"""Content digests of stage inputs and configs (the cache key's ingredients).

``digest(obj)`` returns a hex SHA-256 of a canonical, type-tagged encoding, so ``1``, ``1.0``, ``True`` and
``"1"`` all differ and dict order does not matter. Objects it cannot encode raise :class:`UndigestableError`;
the engine then treats the node as uncacheable.
"""

from __future__ import annotations

import dataclasses
import enum
import hashlib
import math
import pathlib
from typing import Any

import numpy as np


class UndigestableError(TypeError):
    """Raised when an object has no stable content digest."""


def digest(obj: Any) -> str:
    """Hex SHA-256 of ``obj``'s content.

    Handles None, bool, int, float, str, bytes, paths (by their string), tuples, lists, dicts, sets, enums,
    numpy arrays and scalars, dataclasses (by class and fields), and any object with a ``digest()`` method.

    Raises:
        UndigestableError: for anything else (an open handle, a lambda, a plain object).
    """
    h = hashlib.sha256()
    _feed(h, obj, depth=0)
    return h.hexdigest()


def _tag(h: "hashlib._Hash", tag: str, payload: bytes = b"") -> None:
    h.update(tag.encode())
    h.update(len(payload).to_bytes(8, "little"))
    h.update(payload)


def _feed(h: "hashlib._Hash", obj: Any, depth: int) -> None:
    if depth > 200:
        raise UndigestableError("object nesting deeper than 200 levels (a cycle?)")
    if isinstance(obj, np.generic):  # before the Python types: np.float64 subclasses float
        _feed(h, np.asarray(obj), depth + 1)
    elif obj is None:
        _tag(h, "N")
    elif isinstance(obj, bool):
        _tag(h, "B", b"1" if obj else b"0")
    elif isinstance(obj, enum.Enum):
        _tag(h, "E", f"{type(obj).__module__}.{type(obj).__qualname__}.{obj.name}".encode())
    elif isinstance(obj, int):
        _tag(h, "I", str(obj).encode())
    elif isinstance(obj, float):
        _tag(h, "F", (repr(obj) if not math.isnan(obj) else "nan").encode())
    elif isinstance(obj, str):
        _tag(h, "S", obj.encode("utf-8", "surrogatepass"))
    elif isinstance(obj, (bytes, bytearray, memoryview)):
        _tag(h, "Y", bytes(obj))
    elif isinstance(obj, pathlib.PurePath):
        _tag(h, "P", str(obj).encode())
    elif isinstance(obj, np.ndarray):
        if obj.dtype.hasobject:
            _tag(h, "AO", f"{obj.shape}".encode())
            for x in obj.ravel():
                _feed(h, x, depth + 1)
        else:
            arr = np.ascontiguousarray(obj)
            _tag(h, "A", f"{arr.dtype.str}{arr.shape}".encode())
            h.update(arr.view(np.uint8).reshape(-1).data if arr.size else b"")
    elif callable(getattr(obj, "digest", None)) and not isinstance(obj, type):
        value = obj.digest()
        _tag(h, "D", f"{type(obj).__module__}.{type(obj).__qualname__}".encode())
        _feed(h, value, depth + 1)
    elif dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        _tag(h, "C", f"{type(obj).__module__}.{type(obj).__qualname__}".encode())
        for f in dataclasses.fields(obj):
            _tag(h, "k", f.name.encode())
            _feed(h, getattr(obj, f.name), depth + 1)
    elif isinstance(obj, (tuple, list)):
        _tag(h, "T" if isinstance(obj, tuple) else "L", str(len(obj)).encode())
        for x in obj:
            _feed(h, x, depth + 1)
    elif isinstance(obj, dict):
        items = sorted(((digest(k), v) for k, v in obj.items()), key=lambda kv: kv[0])
        _tag(h, "M", str(len(items)).encode())
        for kd, v in items:
            h.update(kd.encode())
            _feed(h, v, depth + 1)
    elif isinstance(obj, (set, frozenset)):
        parts = sorted(digest(x) for x in obj)
        _tag(h, "Z", "".join(parts).encode())
    else:
        raise UndigestableError(f"cannot digest an object of type {type(obj).__module__}.{type(obj).__qualname__} "
                                "(give it a digest() method or make it a dataclass)")


def try_digest(obj: Any) -> str | None:
    """``digest(obj)``, or None when the object cannot be digested."""
    try:
        return digest(obj)
    except UndigestableError:
        return None
