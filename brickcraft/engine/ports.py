"""Port types: compatibility between a producer's type and a consumer's, and sequence element types.

Port types are Python classes or ``typing`` forms: ``typing.Any``, ``list[T]``, ``Sequence[T]``,
``tuple[T, ...]``, ``dict[K, V]``, ``Optional[T]`` / ``T | None`` and unions. An edge ``src -> dst`` is allowed
when every value of ``src`` is a ``dst`` (``issubclass`` on classes, element-wise on generics); ``int`` may feed
``float``; ``Any`` on either side always matches.
"""

from __future__ import annotations

import collections.abc as cabc
import types
import typing
from typing import Any, Iterable, Mapping, Union, get_args, get_origin

_SEQ_ORIGINS = (list, tuple, cabc.Sequence, cabc.MutableSequence, cabc.Iterable, cabc.Collection)


def _is_union(t: Any) -> bool:
    return get_origin(t) is Union or isinstance(t, types.UnionType)


def compatible(src: Any, dst: Any) -> bool:
    """True when values typed ``src`` may be bound to a port typed ``dst``."""
    if src is Any or dst is Any or src is dst or dst is object:
        return True
    if isinstance(src, typing.TypeVar) or isinstance(dst, typing.TypeVar):
        return True
    if _is_union(src):
        return all(compatible(s, dst) for s in get_args(src))
    if _is_union(dst):
        return any(compatible(src, d) for d in get_args(dst))
    if src is type(None) or dst is type(None):
        return src is dst
    so, do = get_origin(src) or src, get_origin(dst) or dst
    if not (isinstance(so, type) and isinstance(do, type)):
        return True  # a typing form we do not model (Literal, Callable, ...): accept, runtime decides
    if so is int and do is float:
        return True
    if so is bool and do is int:
        return True
    if not issubclass(so, do):
        return False
    sa, da = get_args(src), get_args(dst)
    if not da:
        return True
    if not sa:
        return True  # an unparameterized producer (plain list) may hold anything: accepted
    if do is tuple and so is tuple:
        if len(da) == 2 and da[1] is Ellipsis:
            es = sa[0] if len(sa) == 2 and sa[1] is Ellipsis else sa
            es = es if isinstance(es, tuple) else (es,)
            return all(compatible(e, da[0]) for e in es)
        if len(sa) == 2 and sa[1] is Ellipsis:
            return all(compatible(sa[0], d) for d in da)
        return len(sa) == len(da) and all(compatible(s, d) for s, d in zip(sa, da))
    if do in _SEQ_ORIGINS or issubclass(do, cabc.Iterable) and len(da) == 1:
        se = element_type(src)
        return compatible(se if se is not None else Any, da[0])
    if issubclass(do, cabc.Mapping) and len(da) == 2 and len(sa) == 2:
        return compatible(sa[0], da[0]) and compatible(sa[1], da[1])
    return len(sa) == len(da) and all(compatible(s, d) for s, d in zip(sa, da))


def element_type(t: Any) -> Any | None:
    """The item type of a sequence type (``list[T]`` -> T, ``tuple[T, ...]`` -> T); Any for ``Any`` or a bare
    ``list``; None when ``t`` is not a sequence type."""
    if t is Any:
        return Any
    if _is_union(t):
        args = [a for a in get_args(t) if a is not type(None)]
        return element_type(args[0]) if len(args) == 1 else None
    origin = get_origin(t) or t
    if not isinstance(origin, type) or origin in (str, bytes) or not issubclass(origin, cabc.Iterable):
        return None
    if issubclass(origin, cabc.Mapping):
        return None
    args = get_args(t)
    if not args:
        return Any
    if origin is tuple:
        if len(args) == 2 and args[1] is Ellipsis:
            return args[0]
        return args[0] if len(set(args)) == 1 else Union[args]  # type: ignore[return-value]
    return args[0]


def type_name(t: Any) -> str:
    """Short readable name of a port type (``list[Structure]``, ``Any``)."""
    if t is Any:
        return "Any"
    if isinstance(t, type) and not get_args(t):
        return t.__name__
    if _is_union(t):
        return " | ".join(type_name(a) for a in get_args(t))
    origin = get_origin(t)
    if origin is not None:
        name = getattr(origin, "__name__", str(origin))
        args = ", ".join("..." if a is Ellipsis else type_name(a) for a in get_args(t))
        return f"{name}[{args}]"
    return str(t).replace("typing.", "")


def value_matches(value: Any, t: Any) -> bool:
    """Cheap runtime check of a literal against a port type (classes and generic origins only)."""
    if t is Any:
        return True
    if _is_union(t):
        return any(value_matches(value, a) for a in get_args(t))
    if t is type(None):
        return value is None
    origin = get_origin(t) or t
    if not isinstance(origin, type):
        return True
    if origin is float and isinstance(value, int) and not isinstance(value, bool):
        return True
    if origin in (cabc.Sequence, cabc.Iterable, cabc.Collection) and isinstance(value, (list, tuple)):
        return True
    return isinstance(value, origin)


def fit_problems(stage_inputs: Mapping[str, Any], optional_inputs: Iterable[str], stage_outputs: Mapping[str, Any],
                 offers: Mapping[str, Any], needs: Mapping[str, Any]) -> list[tuple[str, str]]:
    """Why a stage cannot be called where ``offers`` are the inputs given and ``needs`` the outputs read.

    A stage fits when each of its required inputs is offered with a compatible type (the caller passes only
    the ports the stage declares, so extra offers are fine) and it gives every needed output with a compatible
    type. Returns ``(port, problem)`` pairs (``in.<port>`` / ``out.<port>``); empty when the stage fits.
    """
    problems: list[tuple[str, str]] = []
    optional = set(optional_inputs)
    for port, t in stage_inputs.items():
        if port not in offers:
            if port not in optional:
                problems.append((f"in.{port}", f"required input '{port}' ({type_name(t)}) is not offered"))
        elif not compatible(offers[port], t):
            problems.append((f"in.{port}", f"expects {type_name(t)}, but {type_name(offers[port])} is offered"))
    for port, t in needs.items():
        if port not in stage_outputs:
            problems.append((f"out.{port}", f"it gives no output '{port}' ({type_name(t)})"))
        elif not compatible(stage_outputs[port], t):
            problems.append((f"out.{port}", f"output '{port}' gives {type_name(stage_outputs[port])}, "
                             f"{type_name(t)} is needed"))
    return problems


def describe_ports(ports: Mapping[str, Any]) -> str:
    """``frame: Frame, ids: dict`` (sorted by declaration order)."""
    return ", ".join(f"{k}: {type_name(t)}" for k, t in ports.items()) or "(none)"
