"""Safe encoding of stage outputs for the cache: JSON for plain values, ``.npz`` for arrays, no pickles.

``dumps(value)`` turns a value into UTF-8 JSON text plus the bytes of an ``.npz`` archive holding its numpy
arrays; ``loads`` reverses it, reading the archive with ``allow_pickle=False``. Decoding never imports a module
or calls a class that the data names: an object is rebuilt only through a codec registered here under a stable
type name (``register_dataclass("reasoning.AssemblyPlan", AssemblyPlan)``), and that codec's decoder decides
what the data may do (a dataclass codec calls the registered class's constructor with decoded field values).
A value with an unregistered type does not encode (:class:`CodecError`); the engine then leaves that stage call
uncached.

What encodes: None, bool, int, float (NaN and infinities too), str, bytes, paths, lists, tuples, dicts (any
encodable keys), sets, frozensets, numpy arrays (not of dtype object) and scalars, and registered types. Types
are kept exactly (a tuple stays a tuple, ``np.float32`` stays ``np.float32``), so a decoded value has the same
content digest as the original and downstream cache keys do not change on a hit.

The JSON tree: a plain JSON value, or an object tagged by its ``"$"`` key, e.g. ``{"$": "tuple", "v": [...]}``,
``{"$": "array", "v": "a0"}`` (an archive member), ``{"$": "obj", "type": "bricks.Brick", "v": {...}}``. A
dict whose keys are all strings not starting with ``$`` is written as a plain JSON object.
"""

from __future__ import annotations

import base64
import dataclasses
import io
import json
import math
import pathlib
from dataclasses import dataclass
from typing import Any, Callable, Iterable

import numpy as np

#: Deepest nesting that encodes or decodes (a cycle or a crafted entry ends here, not in a RecursionError).
MAX_DEPTH = 100


class CodecError(ValueError):
    """A value that cannot be encoded, or encoded data that does not decode."""


@dataclass(frozen=True)
class Codec:
    """How one registered type is encoded.

    Attributes:
        name: the stable type name written into the data (never a module path that is imported).
        cls: the exact class (subclasses need their own codec).
        encode: object -> an encodable value (e.g. a dict of field values).
        decode: the decoded value -> the object; raise on data it does not accept.
    """

    name: str
    cls: type
    encode: Callable[[Any], Any]
    decode: Callable[[Any], Any]


_BY_NAME: dict[str, Codec] = {}
_BY_CLASS: dict[type, Codec] = {}


def _same_class(a: type, b: type) -> bool:
    return a is b or (a.__module__, a.__qualname__) == (b.__module__, b.__qualname__)


def register_codec(name: str, cls: type, encode: Callable[[Any], Any], decode: Callable[[Any], Any]) -> None:
    """Register how objects of exactly ``cls`` are stored, under the stable type name ``name``.

    Re-registering the same class (a reloaded module) replaces the codec; another class under a taken name is
    an error.

    Raises:
        ValueError: ``name`` is already registered for another class.
    """
    if not name or not isinstance(name, str):
        raise ValueError("a codec needs a non-empty type name")
    prev = _BY_NAME.get(name)
    if prev is not None and not _same_class(prev.cls, cls):
        raise ValueError(f"codec type name {name!r} registered twice: {prev.cls.__module__}.{prev.cls.__qualname__} "
                         f"and {cls.__module__}.{cls.__qualname__}")
    if prev is not None:
        _BY_CLASS.pop(prev.cls, None)
    codec = Codec(name, cls, encode, decode)
    _BY_NAME[name] = codec
    _BY_CLASS[cls] = codec


def register_dataclass(name: str, cls: type, exclude: Iterable[str] = ()) -> type:
    """Register the generic codec of a dataclass: its ``init`` fields by name, rebuilt with ``cls(**fields)``.

    Args:
        name: stable type name (e.g. ``perception.Grounding``).
        cls: the dataclass.
        exclude: fields left out because ``__post_init__`` rebuilds them (e.g. a derived index).

    Returns:
        ``cls`` (so it can be used in a decorator-like way).
    """
    if not (dataclasses.is_dataclass(cls) and isinstance(cls, type)):
        raise TypeError(f"register_dataclass({name!r}): {cls!r} is not a dataclass")
    skip = set(exclude)
    names = tuple(f.name for f in dataclasses.fields(cls) if f.init and f.name not in skip)
    allowed = frozenset(names)

    def enc(obj: Any) -> dict[str, Any]:
        return {n: getattr(obj, n) for n in names}

    def dec(v: Any) -> Any:
        if type(v) is not dict:
            raise CodecError(f"{name}: expected a dict of fields, got {type(v).__name__}")
        unknown = sorted(set(v) - allowed)
        if unknown:
            raise CodecError(f"{name}: unknown field(s) {', '.join(map(str, unknown))}")
        try:
            return cls(**v)
        except Exception as exc:  # the constructor's own validation rejected the data
            raise CodecError(f"{name}: {type(exc).__name__}: {exc}") from None

    register_codec(name, cls, enc, dec)
    return cls


def register_dataclasses(prefix: str, *classes: type) -> None:
    """:func:`register_dataclass` for each class under ``<prefix>.<class name>``."""
    for cls in classes:
        register_dataclass(f"{prefix}.{cls.__name__}", cls)


def registered_types() -> dict[str, type]:
    """Type name -> class of every registered codec."""
    return {k: c.cls for k, c in _BY_NAME.items()}


def _load_stage_modules() -> None:
    """Import the stage modules (they register their artifact codecs); used when a lookup misses.

    A worker process may have imported only the module of the stage it runs, while a value it passes on has a
    type whose codec another stage module registers.
    """
    from brickcraft.engine.plugins import load_plugins

    load_plugins()


def codec_for_class(cls: type) -> Codec | None:
    """The codec registered for exactly ``cls`` (None when there is none)."""
    c = _BY_CLASS.get(cls)
    if c is None:
        _load_stage_modules()
        c = _BY_CLASS.get(cls)
    return c


def codec_for_name(name: str) -> Codec | None:
    """The codec registered under ``name`` (None when there is none)."""
    c = _BY_NAME.get(name)
    if c is None:
        _load_stage_modules()
        c = _BY_NAME.get(name)
    return c


# ---------------------------------------------------------------- encoding
def _type_name(x: Any) -> str:
    t = type(x)
    return f"{t.__module__}.{t.__qualname__}"


class _Encoder:
    def __init__(self) -> None:
        self.arrays: dict[str, np.ndarray] = {}

    def _array(self, a: np.ndarray) -> str:
        if a.dtype.hasobject:
            raise CodecError("numpy arrays of dtype object are not stored (they would need pickle)")
        key = f"a{len(self.arrays)}"
        self.arrays[key] = a
        return key

    def enc(self, x: Any, depth: int = 0) -> Any:
        if depth > MAX_DEPTH:
            raise CodecError(f"value nested deeper than {MAX_DEPTH} levels (a cycle?)")
        t = type(x)
        if x is None or t is bool or t is str or t is int:
            return x
        if t is float:
            return x if math.isfinite(x) else {"$": "float", "v": repr(x)}
        if isinstance(x, np.generic):
            return {"$": "scalar", "v": self._array(np.asarray(x))}
        if t is np.ndarray:
            return {"$": "array", "v": self._array(x)}
        d = depth + 1
        if t is list:
            return [self.enc(v, d) for v in x]
        if t is tuple:
            return {"$": "tuple", "v": [self.enc(v, d) for v in x]}
        if t is dict:
            if all(type(k) is str and not k.startswith("$") for k in x):
                return {k: self.enc(v, d) for k, v in x.items()}
            return {"$": "dict", "v": [[self.enc(k, d), self.enc(v, d)] for k, v in x.items()]}
        if t is set or t is frozenset:
            return {"$": t.__name__, "v": [self.enc(v, d) for v in x]}
        if t is bytes:
            return {"$": "bytes", "v": base64.b64encode(x).decode("ascii")}
        if isinstance(x, pathlib.PurePath) and t.__module__ == "pathlib":
            return {"$": "path", "v": str(x)}
        codec = codec_for_class(t)
        if codec is None:
            raise CodecError(f"no codec for type {_type_name(x)} (register one with "
                             "brickcraft.engine.codec.register_dataclass)")
        return {"$": "obj", "type": codec.name, "v": self.enc(codec.encode(x), d)}


def encode(value: Any) -> tuple[Any, dict[str, np.ndarray]]:
    """``value`` as a JSON-able tree plus the arrays it refers to.

    Raises:
        CodecError: a part of ``value`` has no codec.
    """
    e = _Encoder()
    return e.enc(value), e.arrays


def dumps(value: Any) -> tuple[bytes, bytes]:
    """``value`` as (UTF-8 JSON, ``.npz`` bytes); the second is empty when there are no arrays.

    Raises:
        CodecError: a part of ``value`` has no codec.
    """
    tree, arrays = encode(value)
    return to_json(tree), save_arrays(arrays)


def to_json(tree: Any) -> bytes:
    """Compact UTF-8 JSON of an encoded tree."""
    return json.dumps(tree, allow_nan=False, separators=(",", ":")).encode("utf-8")


def save_arrays(arrays: dict[str, np.ndarray]) -> bytes:
    """The bytes of a compressed ``.npz`` archive of ``arrays`` (empty when there are none).

    Compressed: the masks that flow between perception stages shrink tenfold or more.
    """
    if not arrays:
        return b""
    buf = io.BytesIO()
    np.savez_compressed(buf, **arrays)
    return buf.getvalue()


# ---------------------------------------------------------------- decoding
class _Decoder:
    def __init__(self, arrays: dict[str, np.ndarray]) -> None:
        self.arrays = arrays

    def _array(self, key: Any) -> np.ndarray:
        if type(key) is not str or key not in self.arrays:
            raise CodecError(f"array {key!r} is missing from the entry")
        return self.arrays[key]

    def dec(self, x: Any, depth: int = 0) -> Any:
        if depth > MAX_DEPTH:
            raise CodecError(f"data nested deeper than {MAX_DEPTH} levels")
        if x is None or isinstance(x, (bool, int, float, str)):
            return x
        d = depth + 1
        if isinstance(x, list):
            return [self.dec(v, d) for v in x]
        if not isinstance(x, dict):
            raise CodecError(f"unexpected JSON value of type {type(x).__name__}")
        if "$" not in x:
            return {k: self.dec(v, d) for k, v in x.items()}
        kind, v = x.get("$"), x.get("v")
        if kind == "tuple":
            return tuple(self.dec(i, d) for i in self._list(v, kind))
        if kind == "dict":
            out = {}
            for pair in self._list(v, kind):
                if not isinstance(pair, list) or len(pair) != 2:
                    raise CodecError("a dict entry must be a [key, value] pair")
                out[self.dec(pair[0], d)] = self.dec(pair[1], d)
            return out
        if kind == "set":
            return {self.dec(i, d) for i in self._list(v, kind)}
        if kind == "frozenset":
            return frozenset(self.dec(i, d) for i in self._list(v, kind))
        if kind == "float":
            if v not in ("nan", "inf", "-inf"):
                raise CodecError(f"bad special float {v!r}")
            return float(v)
        if kind == "bytes":
            if type(v) is not str:
                raise CodecError("bytes must be base64 text")
            return base64.b64decode(v.encode("ascii"), validate=True)
        if kind == "path":
            if type(v) is not str:
                raise CodecError("a path must be text")
            return pathlib.Path(v)
        if kind == "array":
            return self._array(v)
        if kind == "scalar":
            a = self._array(v)
            if a.ndim != 0:
                raise CodecError(f"scalar {v!r} has shape {a.shape}")
            return a[()]
        if kind == "obj":
            name = x.get("type")
            codec = codec_for_name(name) if type(name) is str else None
            if codec is None:
                raise CodecError(f"no codec registered for type name {name!r}")
            return codec.decode(self.dec(v, d))
        raise CodecError(f"unknown tag {kind!r}")

    @staticmethod
    def _list(v: Any, kind: str) -> list:
        if not isinstance(v, list):
            raise CodecError(f"{kind}: expected a list")
        return v


def decode(tree: Any, arrays: dict[str, np.ndarray] | None = None) -> Any:
    """Rebuild a value from :func:`encode`'s tree and arrays.

    Raises:
        CodecError: malformed data, an unknown tag, a type name with no registered codec.
    """
    try:
        return _Decoder(arrays or {}).dec(tree)
    except CodecError:
        raise
    except Exception as exc:  # a decoder or constructor that rejected the data in its own way
        raise CodecError(f"{type(exc).__name__}: {exc}") from None


def _no_constants(token: str) -> Any:
    raise CodecError(f"JSON constant {token} is not used by this format")


def load_arrays(npz: bytes) -> dict[str, np.ndarray]:
    """The arrays of an ``.npz`` archive, read without pickle (an object array raises :class:`CodecError`)."""
    if not npz:
        return {}
    try:
        with np.load(io.BytesIO(npz), allow_pickle=False) as z:
            return {k: z[k] for k in z.files}
    except Exception as exc:
        raise CodecError(f"array archive unreadable: {type(exc).__name__}: {exc}") from None


def parse_json(text: bytes) -> Any:
    """Strict JSON (no NaN / Infinity tokens), as written by :func:`dumps`."""
    try:
        return json.loads(text.decode("utf-8"), parse_constant=_no_constants)
    except CodecError:
        raise
    except Exception as exc:  # bad UTF-8, bad JSON, a nesting bomb (RecursionError)
        raise CodecError(f"bad JSON: {type(exc).__name__}: {exc}") from None


def loads(text: bytes, npz: bytes = b"") -> Any:
    """Inverse of :func:`dumps`.

    Raises:
        CodecError: anything that does not decode (never another exception type).
    """
    return decode(parse_json(text), load_arrays(npz))
