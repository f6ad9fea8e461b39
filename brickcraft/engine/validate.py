"""Validation before anything runs: stages, configs, wiring, port types, cycles.

:func:`check_pipeline` returns every problem it finds (it never stops at the first); it also resolves each
stage node's class and Config instance for the runner.
"""

from __future__ import annotations

import dataclasses
import importlib.util
import typing
from pathlib import Path
from typing import Any, Mapping, get_args, get_origin

from brickcraft.engine.errors import ConfigKeyError, ValidationError, did_you_mean, listing
from brickcraft.engine.graph import (REFUSED, Binding, Graph, LoopNode, MapNode, Name, Node, Ref, StageNode,
                                     Value, config_dict)
from brickcraft.engine.ports import compatible, element_type, type_name, value_matches
from brickcraft.engine.plugins import registry
from brickcraft.engine.stage import Stage

_UNKNOWN = object()  # type of a binding whose producer has errors: no further type checks
LOOP_OUTPUTS = {"cycles": int, "stopped_by": str}


def check_pipeline(p: Graph, scope: Mapping[str, Any], path: str = "") -> list[ValidationError]:
    """All validation errors of ``p`` (``scope``: bare name -> type visible in it)."""
    errors: list[ValidationError] = list(p.parse_errors)
    reg = registry()
    _resolve(p, path, reg, errors)
    _check(p, dict(scope), path, errors)
    return errors


# ---------------------------------------------------------------- stage classes and configs
def _resolve(p: Graph, path: str, reg: dict[str, type[Stage]], errors: list[ValidationError]) -> None:
    for name, node in p.nodes.items():
        where = f"{path}/{name}" if path else name
        if isinstance(node, StageNode):
            node._cls = _stage_class(node, where, reg, errors)  # type: ignore[attr-defined]
            node._config = (build_config(node._cls, node.config, where, errors)  # type: ignore[attr-defined]
                            if node._cls is not None else None)  # type: ignore[attr-defined]
            if node._config is not None:  # type: ignore[attr-defined]
                errors.extend(check_input_files(node._cls, node._config, where))  # type: ignore[attr-defined]
        else:
            _resolve(node.body, where, reg, errors)


def _looks_like_import_path(name: str) -> bool:
    if ":" in name or "/" in name:
        return True
    head = name.split(".", 1)[0]
    try:
        return "." in name and importlib.util.find_spec(head) is not None
    except (ImportError, ValueError):
        return False


def _stage_class(node: StageNode, where: str, reg: dict[str, type[Stage]],
                 errors: list[ValidationError]) -> type[Stage] | None:
    st = node.stage
    if isinstance(st, type):
        if issubclass(st, Stage):
            return st
        errors.append(ValidationError(where, "stage", f"{st!r} is not a Stage subclass"))
        return None
    name = str(st)
    if name in reg:
        return reg[name]
    src = f" (from option '{node.option}')" if node.option else ""
    hint = did_you_mean(name, reg)
    if _looks_like_import_path(name):
        errors.append(ValidationError(where, "stage", f"{name!r}{src} looks like an import path and is refused: "
                                      f"{REFUSED}{hint}"))
    else:
        kind = name.split(".", 1)[0]
        same = [n for n in reg if n.split(".", 1)[0] == kind]
        known = (f"registered '{kind}.*' stages: {listing(same)}" if same else
                 f"registered kinds: {listing({n.split('.', 1)[0] for n in reg})} (brickcraft stages lists all)")
        errors.append(ValidationError(where, "stage", f"unknown stage {name!r}{src}{hint}; {known}"))
    return None


def _hints(cls: type) -> dict[str, Any]:
    try:
        return typing.get_type_hints(cls)
    except Exception:  # unresolvable forward references: skip type checks
        return {}


_CHEAP = (int, float, str, bool, list, tuple, dict, Path)


def _value_ok(v: Any, hint: Any) -> bool | None:
    """True/False for cheap hints (int/float/str/bool/list/dict/Path, Optional of them); None: not checked."""
    if hint is Any:
        return None
    origin = get_origin(hint)
    if origin is typing.Union or (origin is None and type(hint).__name__ == "UnionType"):
        args = get_args(hint)
        if v is None:
            return type(None) in args
        rest = [a for a in args if a is not type(None)]
        results = [_value_ok(v, a) for a in rest]
        if any(r is None for r in results):
            return None
        return any(results)
    base = origin or hint
    if base not in _CHEAP:
        return None
    if base is bool:
        return isinstance(v, bool)
    if base is int:
        return isinstance(v, int) and not isinstance(v, bool)
    if base is float:
        return isinstance(v, (int, float)) and not isinstance(v, bool)
    if base is str:
        return isinstance(v, str)
    if base is Path:
        return isinstance(v, (str, Path))
    if base in (list, tuple):
        return isinstance(v, (list, tuple))
    return isinstance(v, Mapping)


def _convert(v: Any, hint: Any) -> Any:
    base = get_origin(hint) or hint
    if base is Path and isinstance(v, str):
        return Path(v)
    if base is tuple and isinstance(v, list):
        return tuple(v)
    if base is float and isinstance(v, int) and not isinstance(v, bool):
        return float(v)
    return v


def build_config(cls: type[Stage], config: Any, where: str, errors: list[ValidationError]) -> Any:
    """The stage's Config instance from recipe values, reporting unknown keys, bad types and missing fields."""
    cfg_cls = cls.Config
    if isinstance(config, cfg_cls):
        return config
    values = config_dict(config)
    fields = {f.name: f for f in dataclasses.fields(cfg_cls)}
    hints = _hints(cfg_cls)
    ok = True
    kwargs: dict[str, Any] = {}
    for k, v in values.items():
        if k not in fields:
            ok = False
            errors.append(ValidationError(where, f"config.{k}", f"unknown config key for stage '{cls.name}'"
                                          f"{did_you_mean(k, fields)}; valid keys: {listing(fields)}"))
            continue
        hint = hints.get(k)
        if hint is not None and _value_ok(v, hint) is False:
            ok = False
            errors.append(ValidationError(where, f"config.{k}", f"expects {type_name(hint)}, got "
                                          f"{type(v).__name__} {v!r}"))
            continue
        kwargs[k] = _convert(v, hint) if hint is not None else v
    for k, f in fields.items():
        if k not in values and f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING:
            ok = False
            errors.append(ValidationError(where, f"config.{k}", f"required config key of stage '{cls.name}' is "
                                          "missing"))
    if not ok:
        return None
    try:
        return cfg_cls(**kwargs)
    except ConfigKeyError as exc:  # a __post_init__ check that blames one key
        errors.append(ValidationError(where, f"config.{exc.key}", str(exc)))
        return None
    except Exception as exc:  # __post_init__ checks of the stage's own Config
        errors.append(ValidationError(where, "config", f"invalid config for stage '{cls.name}': {exc}"))
        return None


def _config_values(config: Any, key: str) -> list[tuple[str, Any]]:
    """``(label, value)`` of the config key ``key`` (dotted into dict fields); lists and dicts give each item."""
    head, *rest = key.split(".")
    cur = getattr(config, head, None)
    for part in rest:
        cur = cur.get(part) if isinstance(cur, Mapping) else None
    if isinstance(cur, (list, tuple)):
        return [(f"{key}[{i}]", v) for i, v in enumerate(cur)]
    if isinstance(cur, Mapping):
        return [(f"{key}.{k}", v) for k, v in cur.items()]
    return [(key, cur)]


def check_input_files(cls: type[Stage], config: Any, where: str) -> list[ValidationError]:
    """An error for each file or folder named in ``cls.input_files`` that is not where the stage will look."""
    errors: list[ValidationError] = []
    for key, kind in cls.input_files.items():
        for label, value in _config_values(config, key):
            if value is None or value == "":
                continue  # "not given": the stage's own default applies
            if not isinstance(value, (str, Path)):
                errors.append(ValidationError(where, f"config.{label}", f"expects a path, got "
                                              f"{type(value).__name__} {value!r}"))
                continue
            try:
                found = cls.resolve_input(key, str(value))
            except (OSError, ValueError) as exc:
                errors.append(ValidationError(where, f"config.{label}", f"input {kind} {str(value)!r}: {exc}"))
                continue
            looked = f" (looked at {found})" if str(found) != str(value) else ""
            if not found.exists():
                errors.append(ValidationError(where, f"config.{label}", f"input {kind} {str(value)!r} does not "
                                              f"exist{looked}"))
            elif kind == "file" and not found.is_file():
                errors.append(ValidationError(where, f"config.{label}", f"{str(value)!r} is a folder, not a "
                                              f"file{looked}"))
            elif kind == "dir" and not found.is_dir():
                errors.append(ValidationError(where, f"config.{label}", f"{str(value)!r} is a file, not a "
                                              f"folder{looked}"))
    return errors


# ---------------------------------------------------------------- output types
def node_outputs(node: Node) -> dict[str, Any] | None:
    """Output port types of a resolved node (None when its stage could not be resolved)."""
    if isinstance(node, StageNode):
        cls = getattr(node, "_cls", None)
        return dict(cls.outputs) if cls is not None else None
    if isinstance(node, MapNode):
        out = {}
        for k, b in node.out.items():
            t = _body_type(node.body, b, {})
            out[k] = list[t] if t is not _UNKNOWN else Any  # type: ignore[valid-type]
        return out
    out = {k: _body_type(node.body, b, {}) for k, b in node.out.items()}
    out = {k: (Any if t is _UNKNOWN else t) for k, t in out.items()}
    out.update(LOOP_OUTPUTS)
    return out


def _body_type(body: Graph, b: Binding, scope: Mapping[str, Any]) -> Any:
    if isinstance(b, Ref) and b.node in body.nodes:
        outs = node_outputs(body.nodes[b.node])
        if outs is not None and b.port in outs:
            return outs[b.port]
    if isinstance(b, Name) and b.name in scope:
        return scope[b.name]
    return _UNKNOWN


def _binding_type(p: Graph, b: Binding, scope: Mapping[str, Any], where: str, key: str,
                  errors: list[ValidationError]) -> Any:
    """The type a binding produces, reporting unknown nodes/ports/names (``_UNKNOWN`` after an error)."""
    if isinstance(b, Value):
        return type(b.value) if b.value is not None else type(None)
    if isinstance(b, Name):
        if b.name in scope:
            return scope[b.name]
        if not scope:
            errors.append(ValidationError(where, key, f"'{b.name}' is not a reference: write '<node>.<port>'"
                                          f"{did_you_mean(b.name, p.nodes)}"))
        else:
            errors.append(ValidationError(where, key, f"unknown name '{b.name}'{did_you_mean(b.name, scope)}; "
                                          f"visible names: {listing(scope)}"))
        return _UNKNOWN
    if b.node not in p.nodes:
        errors.append(ValidationError(where, key, f"reference '{b}' to unknown node '{b.node}'"
                                      f"{did_you_mean(b.node, p.nodes)}; nodes: {listing(p.nodes)}"))
        return _UNKNOWN
    outs = node_outputs(p.nodes[b.node])
    if outs is None:
        return _UNKNOWN
    if b.port not in outs:
        errors.append(ValidationError(where, key, f"node '{b.node}' has no output '{b.port}'"
                                      f"{did_you_mean(b.port, outs)}; outputs: {listing(outs)}"))
        return _UNKNOWN
    return outs[b.port]


def _expect(src: Any, dst: Any, b: Binding, where: str, key: str, errors: list[ValidationError]) -> None:
    if src is _UNKNOWN:
        return
    if isinstance(b, Value):
        if not value_matches(b.value, dst):
            errors.append(ValidationError(where, key, f"type mismatch: expects {type_name(dst)}, got literal "
                                          f"{type(b.value).__name__} {b.value!r}"))
        return
    if not compatible(src, dst):
        errors.append(ValidationError(where, key, f"type mismatch: expects {type_name(dst)}, but '{b}' gives "
                                      f"{type_name(src)}"))


# ---------------------------------------------------------------- wiring
def _check(p: Graph, scope: dict[str, Any], path: str, errors: list[ValidationError]) -> None:
    for name, node in p.nodes.items():
        where = f"{path}/{name}" if path else name
        if isinstance(node, StageNode):
            _check_stage(p, node, scope, where, errors)
        elif isinstance(node, MapNode):
            _check_map(p, node, scope, where, errors)
        else:
            _check_loop(p, node, scope, where, errors)
    cycle = find_cycle(p)
    if cycle:
        errors.append(ValidationError(path or "pipeline", "", "cycle: " + " -> ".join(cycle) +
                                      " (use a loop node with 'carry' for feedback)"))


def _producers(p: Graph, t: Any) -> list[str]:
    found = []
    for n, node in p.nodes.items():
        for port, pt in (node_outputs(node) or {}).items():
            if t is not Any and pt is not Any and compatible(pt, t):
                found.append(f"{n}.{port}")
    return found


def _check_stage(p: Graph, node: StageNode, scope: Mapping[str, Any], where: str,
                 errors: list[ValidationError]) -> None:
    cls = getattr(node, "_cls", None)
    for port, b in node.inputs.items():
        t = _binding_type(p, b, scope, where, f"in.{port}", errors)
        if cls is None:
            continue
        if port not in cls.inputs:
            errors.append(ValidationError(where, f"in.{port}", f"stage '{cls.name}' has no input '{port}'"
                                          f"{did_you_mean(port, cls.inputs)}; inputs: {listing(cls.inputs)}"))
            continue
        _expect(t, cls.inputs[port], b, where, f"in.{port}", errors)
    if cls is None:
        return
    for port, t in cls.inputs.items():
        if port not in node.inputs and port not in cls.optional_inputs:
            cands = _producers(p, t) + [n for n, st in scope.items() if st is not Any and compatible(st, t)]
            hint = f"; candidates: {listing(cands)}" if cands else ""
            errors.append(ValidationError(where, f"in.{port}", f"missing input binding: port '{port}' "
                                          f"({type_name(t)}) of stage '{cls.name}' is not bound{hint}"))


def _check_map(p: Graph, node: MapNode, scope: Mapping[str, Any], where: str,
               errors: list[ValidationError]) -> None:
    t = _binding_type(p, node.over, scope, where, "map.over", errors)
    elem: Any = Any
    if t is not _UNKNOWN:
        e = element_type(t) if not isinstance(node.over, Value) else Any
        if isinstance(node.over, Value) and not isinstance(node.over.value, (list, tuple)):
            e = None
        if e is None:
            errors.append(ValidationError(where, "map.over", f"'{node.over}' gives {type_name(t)}, not a list to "
                                          "map over"))
        else:
            elem = e
    body_scope: dict[str, Any] = {}
    for k, b in node.inputs.items():
        bt = _binding_type(p, b, scope, where, f"in.{k}", errors)
        body_scope[k] = Any if bt is _UNKNOWN else bt
    if node.item in body_scope:
        errors.append(ValidationError(where, "map.item", f"item name '{node.item}' collides with an 'in' name"))
    body_scope[node.item] = elem
    _check_body(node, body_scope, where, errors)
    for k, b in node.out.items():
        if not isinstance(b, Ref):
            errors.append(ValidationError(where, f"out.{k}", f"must be '<body node>.<port>', got {b}"))
            continue
        _binding_type(node.body, b, {}, where, f"out.{k}", errors)


def _check_loop(p: Graph, node: LoopNode, scope: Mapping[str, Any], where: str,
                errors: list[ValidationError]) -> None:
    body_scope: dict[str, Any] = {}
    for k, b in node.inputs.items():
        bt = _binding_type(p, b, scope, where, f"in.{k}", errors)
        body_scope[k] = Any if bt is _UNKNOWN else bt
    _check_body(node, body_scope, where, errors)
    if not isinstance(node.until, Ref):
        errors.append(ValidationError(where, "loop.until", f"must be '<body node>.<port>' of type bool, got "
                                      f"{node.until}"))
    else:
        ut = _binding_type(node.body, node.until, {}, where, "loop.until", errors)
        if ut is not _UNKNOWN and not compatible(ut, bool):
            errors.append(ValidationError(where, "loop.until", f"type mismatch: expects bool, but '{node.until}' "
                                          f"gives {type_name(ut)}"))
    for k, b in node.carry.items():
        if k not in node.inputs:
            errors.append(ValidationError(where, f"carry.{k}", f"carried name '{k}' must also be an 'in' name (its "
                                          f"first-cycle value){did_you_mean(k, node.inputs)}; in: "
                                          f"{listing(node.inputs)}"))
            continue
        if not isinstance(b, Ref):
            errors.append(ValidationError(where, f"carry.{k}", f"must be '<body node>.<port>', got {b}"))
            continue
        ct = _binding_type(node.body, b, {}, where, f"carry.{k}", errors)
        if ct is not _UNKNOWN and not compatible(ct, body_scope[k]):
            errors.append(ValidationError(where, f"carry.{k}", f"type mismatch: '{k}' is {type_name(body_scope[k])} "
                                          f"but '{b}' gives {type_name(ct)}"))
    for k, b in node.out.items():
        if k in LOOP_OUTPUTS:
            errors.append(ValidationError(where, f"out.{k}", f"'{k}' is a built-in loop output; pick another name"))
        if isinstance(b, Value):
            errors.append(ValidationError(where, f"out.{k}", "must be '<body node>.<port>' or a carried name"))
            continue
        _binding_type(node.body, b, body_scope, where, f"out.{k}", errors)


def _check_body(node: MapNode | LoopNode, body_scope: dict[str, Any], where: str,
                errors: list[ValidationError]) -> None:
    clash = set(body_scope) & set(node.body.nodes)
    for c in sorted(clash):
        errors.append(ValidationError(where, f"body.{c}", f"body node '{c}' has the same name as a body input"))
    _check(node.body, body_scope, where, errors)


def _deps(node: Node) -> list[str]:
    bs: list[Binding] = list(node.inputs.values())
    if isinstance(node, MapNode):
        bs.append(node.over)
    return [b.node for b in bs if isinstance(b, Ref)]


def find_cycle(p: Graph) -> list[str] | None:
    """A dependency cycle among ``p``'s nodes as ``[a, b, ..., a]``, or None."""
    state: dict[str, int] = {}
    stack: list[str] = []

    def visit(n: str) -> list[str] | None:
        state[n] = 1
        stack.append(n)
        for d in _deps(p.nodes[n]):
            if d not in p.nodes:
                continue
            if state.get(d) == 1:
                return stack[stack.index(d):] + [d]
            if d not in state:
                c = visit(d)
                if c:
                    return c
        stack.pop()
        state[n] = 2
        return None

    for n in p.nodes:
        if n not in state:
            c = visit(n)
            if c:
                return c
    return None


def topo_order(p: Graph) -> list[str]:
    """Nodes in dependency order, ties kept in declaration order (the pipeline must be acyclic)."""
    order: list[str] = []
    done: set[str] = set()

    def visit(n: str) -> None:
        if n in done:
            return
        done.add(n)
        for d in _deps(p.nodes[n]):
            if d in p.nodes:
                visit(d)
        order.append(n)

    for n in p.nodes:
        visit(n)
    return order

