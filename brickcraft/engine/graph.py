"""The pipeline model: stage, map and loop nodes wired by named references (data only).

A graph is ``{node name: node}``. Inputs are bound with :class:`Ref` (``"node.port"``), :class:`Name` (a bare
name visible in a map/loop body) or :class:`Value` (a literal). Map and loop bodies are graphs too.

This module sits below validation and the runner, which both read it; :class:`brickcraft.engine.pipeline.Pipeline`
(a Graph with ``validate()`` and ``run()``) sits above them, so the engine's modules import each other in one
direction only.
"""

from __future__ import annotations

import dataclasses
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping, Union

from brickcraft.engine.errors import ValidationError, did_you_mean, listing
from brickcraft.engine.executors import EXECUTORS

_IDENT = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")
REFUSED = "only registered stages may be instantiated from a recipe"


@dataclass(frozen=True)
class Ref:
    """The output ``port`` of node ``node`` (``"node.port"`` in YAML)."""

    node: str
    port: str

    def __str__(self) -> str:
        return f"{self.node}.{self.port}"


@dataclass(frozen=True)
class Name:
    """A bare name bound in the enclosing map/loop body's scope (its ``in`` keys, the map item, carries)."""

    name: str

    def __str__(self) -> str:
        return self.name


@dataclass(frozen=True)
class Value:
    """A literal value (``{value: ...}`` in YAML; bare numbers and booleans are literals too)."""

    value: Any

    def __str__(self) -> str:
        return f"value {self.value!r}"


Binding = Union[Ref, Name, Value]


def parse_binding(spec: Any) -> Binding:
    """``"a.b"`` -> Ref, ``"x"`` -> Name, ``{value: v}`` / number / bool / None -> Value.

    Raises:
        ValueError: for anything else (a malformed reference string, a dict without ``value``).
    """
    if isinstance(spec, (Ref, Name, Value)):
        return spec
    if isinstance(spec, str):
        s = spec.strip()
        if "." in s:
            node, _, port = s.partition(".")
            if not (_IDENT.match(node) and _IDENT.match(port)):
                raise ValueError(f"malformed reference {spec!r}: expected '<node>.<port>'")
            return Ref(node, port)
        if not _IDENT.match(s):
            raise ValueError(f"malformed reference {spec!r}: expected '<node>.<port>', a bare name, or {{value: ...}}")
        return Name(s)
    if isinstance(spec, Mapping):
        if set(spec) == {"value"}:
            return Value(spec["value"])
        raise ValueError(f"binding {dict(spec)!r}: a literal is written {{value: <literal>}}")
    if spec is None or isinstance(spec, (bool, int, float)):
        return Value(spec)
    raise ValueError(f"binding {spec!r}: expected '<node>.<port>', a bare name, or {{value: ...}}")


def _bindings(spec: Any, errors: list[ValidationError], node: str, key: str) -> dict[str, Binding]:
    out: dict[str, Binding] = {}
    if spec is None:
        return out
    if not isinstance(spec, Mapping):
        errors.append(ValidationError(node, key, f"must be a mapping of port -> binding, got {type(spec).__name__}"))
        return out
    for port, b in spec.items():
        try:
            out[str(port)] = parse_binding(b)
        except ValueError as exc:
            errors.append(ValidationError(node, f"{key}.{port}", str(exc)))
    return out


@dataclass
class StageNode:
    """Run one stage.

    Attributes:
        stage: a registered stage name, or (programmatic use only) a Stage subclass.
        config: config values (merged over the Config dataclass defaults), or a Config instance.
        inputs: input port -> binding (strings and dicts are parsed with :func:`parse_binding`).
        cache: False forces recomputation of this node; None follows the run's setting.
        option: for ``uses:`` nodes, ``<kind>/<option>`` (for messages).
    """

    stage: Any
    config: Any = field(default_factory=dict)
    inputs: dict[str, Any] = field(default_factory=dict)
    cache: bool | None = None
    option: str = ""

    def __post_init__(self) -> None:
        self.inputs = {k: parse_binding(v) for k, v in dict(self.inputs).items()}


@dataclass
class MapNode:
    """Run ``body`` once per item of ``over``; each ``out`` port is the list of per-item values, in item order.

    Attributes:
        over: binding of a ``list[T]`` (or Sequence / tuple) producer.
        body: the sub-pipeline (a Graph such as a Pipeline, or a dict of nodes); it sees ``item`` and the
            ``inputs`` keys by bare name.
        out: out port -> body ``node.port``.
        item: the bare name of the current item inside the body.
        inputs: outer bindings made visible in the body by bare name.
        executor: serial | process | ray (None: the run's default); workers: pool size (None: cpu count).
    """

    over: Any
    body: Any
    out: dict[str, Any]
    item: str = "item"
    inputs: dict[str, Any] = field(default_factory=dict)
    executor: str | None = None
    workers: int | None = None

    def __post_init__(self) -> None:
        self.over = parse_binding(self.over)
        self.inputs = {k: parse_binding(v) for k, v in dict(self.inputs).items()}
        self.out = {k: parse_binding(v) for k, v in dict(self.out).items()}
        if not isinstance(self.body, Graph):
            self.body = Graph(self.body)


@dataclass
class LoopNode:
    """Run ``body`` every cycle until ``until`` (a body ``node.port`` of type bool) is true or ``max_cycles``.

    ``carry`` maps a body input name (a key of ``inputs``) to the body ``node.port`` that feeds it in the next
    cycle; the first cycle takes it from ``inputs``. Outputs: each ``out`` port (value of the last cycle; a bare
    name gives the final carried value), plus ``cycles: int`` and ``stopped_by: str`` ("until" | "max_cycles").
    """

    until: Any
    body: Any
    max_cycles: int
    inputs: dict[str, Any] = field(default_factory=dict)
    carry: dict[str, Any] = field(default_factory=dict)
    out: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        self.until = parse_binding(self.until)
        self.inputs = {k: parse_binding(v) for k, v in dict(self.inputs).items()}
        self.carry = {k: parse_binding(v) for k, v in dict(self.carry).items()}
        self.out = {k: parse_binding(v) for k, v in dict(self.out).items()}
        if not isinstance(self.body, Graph):
            self.body = Graph(self.body)


Node = Union[StageNode, MapNode, LoopNode]


class Graph:
    """An ordered mapping of node name -> node (StageNode, MapNode, LoopNode, or a recipe-shaped dict).

    Dicts are parsed as recipe nodes; only registered stage names are accepted there. Parse problems are kept in
    ``parse_errors`` and reported with the wiring checks (:func:`brickcraft.engine.validate.check_pipeline`).
    """

    def __init__(self, nodes: Mapping[str, Any] | None = None, *, groups: Mapping[str, Any] | None = None,
                 option_dirs: tuple[Path, ...] = (), path: str = "") -> None:
        self.nodes: dict[str, Node] = {}
        self.parse_errors: list[ValidationError] = []
        for name, spec in dict(nodes or {}).items():
            name = str(name)
            where = f"{path}/{name}" if path else name
            if not _IDENT.match(name):
                self.parse_errors.append(ValidationError(where, "", "node names must be identifiers "
                                                         "(letters, digits, _), not contain dots"))
                continue
            if isinstance(spec, (StageNode, MapNode, LoopNode)):
                self.nodes[name] = spec
                continue
            node = parse_node(spec, where, groups or {}, option_dirs, self.parse_errors)
            if node is not None:
                self.nodes[name] = node

    @classmethod
    def from_dict(cls, nodes: Mapping[str, Any], groups: Mapping[str, Any] | None = None,
                  option_dirs: tuple[Path, ...] = ()) -> "Graph":
        """Parse recipe-shaped node dicts (``groups``: the recipe's config, for ``uses:`` nodes)."""
        return cls(nodes, groups=groups, option_dirs=option_dirs)

    def __repr__(self) -> str:
        return f"{type(self).__name__}({list(self.nodes)})"


_STAGE_KEYS = {"stage", "uses", "config", "in", "cache"}
_MAP_KEYS = {"map", "in", "body", "out"}
_LOOP_KEYS = {"loop", "in", "carry", "body", "out"}


def find_targets(obj: Any, prefix: str = "", keys: tuple[str, ...] = ("_target_",)) -> list[str]:
    """Key paths of every ``_target_`` key (or other ``keys``) inside ``obj`` (nested dicts and lists)."""
    found: list[str] = []
    if isinstance(obj, Mapping):
        for k, v in obj.items():
            p = f"{prefix}.{k}" if prefix else str(k)
            if k in keys:
                found.append(p)
            else:
                found.extend(find_targets(v, p, keys))
    elif isinstance(obj, (list, tuple)):
        for i, v in enumerate(obj):
            found.extend(find_targets(v, f"{prefix}[{i}]", keys))
    return found


def list_options(kind: str, option_dirs: tuple[Path, ...]) -> list[str]:
    """Option names (YAML stems) of config group ``kind`` in the given folders."""
    names: set[str] = set()
    for d in option_dirs:
        g = Path(d) / kind.replace(".", "/")
        if g.is_dir():
            names.update(p.stem for p in g.glob("*.yaml"))
            names.update(p.stem for p in g.glob("*.yml"))
    return sorted(names)


def _lookup(groups: Mapping[str, Any], kind: str) -> Any:
    cur: Any = groups
    for part in kind.replace("/", ".").split("."):
        if not isinstance(cur, Mapping) or part not in cur:
            return None
        cur = cur[part]
    return cur


def parse_node(spec: Any, where: str, groups: Mapping[str, Any], option_dirs: tuple[Path, ...],
               errors: list[ValidationError]) -> Node | None:
    """Parse one recipe node dict; problems go to ``errors`` (None when the node cannot be built at all)."""
    if not isinstance(spec, Mapping):
        errors.append(ValidationError(where, "", f"a node must be a mapping, got {type(spec).__name__} {spec!r}"))
        return None
    spec = dict(spec)
    for t in find_targets(spec):
        errors.append(ValidationError(where, t, f"'_target_' is refused: {REFUSED}; use 'stage: <registered name>'"))
    if "map" in spec:
        return _parse_map(spec, where, groups, option_dirs, errors)
    if "loop" in spec:
        return _parse_loop(spec, where, groups, option_dirs, errors)
    _unknown_keys(spec, _STAGE_KEYS | {"_target_"}, where, errors, "stage node")
    config = spec.get("config") or {}
    if not isinstance(config, Mapping):
        errors.append(ValidationError(where, "config", f"must be a mapping, got {type(config).__name__}"))
        config = {}
    cache = spec.get("cache")
    if cache is not None and not isinstance(cache, bool):
        errors.append(ValidationError(where, "cache", f"must be true or false, got {cache!r}"))
        cache = None
    inputs = _bindings(spec.get("in"), errors, where, "in")
    if "stage" in spec and "uses" in spec:
        errors.append(ValidationError(where, "stage", "give either 'stage: <name>' or 'uses: <kind>', not both"))
        return None
    if "uses" in spec:
        kind = str(spec["uses"])
        opt = _lookup(groups, kind)
        options = list_options(kind, option_dirs)
        if not isinstance(opt, Mapping):
            sel = f" or override '{kind}=<option>'" if options else ""
            errors.append(ValidationError(where, "uses", f"no option of '{kind}' is selected: add '- {kind}: <option>' "
                                          f"to the recipe's defaults{sel}; options in stages/{kind}/: "
                                          f"{listing(options)}"))
            return None
        opt = dict(opt)
        choice = _choice(groups, kind)
        if "_stage_" not in opt:
            errors.append(ValidationError(where, "uses", f"option '{kind}/{choice or '?'}' has no '_stage_: <registered "
                                          "stage name>' key"))
            return None
        stage = opt.pop("_stage_")
        merged = {**opt, **dict(config)}
        return StageNode(stage=str(stage), config=merged, inputs=inputs, cache=cache,
                         option=f"{kind}/{choice}" if choice else kind)
    if "stage" not in spec:
        if "_target_" in spec:
            return None  # already refused above
        errors.append(ValidationError(where, "", "a node needs 'stage: <registered name>', 'uses: <kind>', 'map:' or "
                                      "'loop:'"))
        return None
    return StageNode(stage=str(spec["stage"]), config=dict(config), inputs=inputs, cache=cache)


def _choice(groups: Mapping[str, Any], kind: str) -> str:
    """The option name selected for ``kind`` (the recipe loader passes Hydra's choices as ``__choices__``)."""
    choices = groups.get("__choices__")
    return str(choices.get(kind, "") or "") if isinstance(choices, Mapping) else ""


def _unknown_keys(spec: Mapping, allowed: set[str], where: str, errors: list[ValidationError], what: str) -> None:
    for k in spec:
        if k not in allowed:
            errors.append(ValidationError(where, str(k), f"unknown key in a {what}{did_you_mean(k, allowed)}; "
                                          f"allowed: {listing(allowed - {'_target_'})}"))


def _body(spec: Mapping, where: str, groups: Mapping[str, Any], option_dirs: tuple[Path, ...],
          errors: list[ValidationError]) -> "Graph":
    body = spec.get("body")
    if not isinstance(body, Mapping) or not body:
        errors.append(ValidationError(where, "body", "a map/loop needs a non-empty 'body:' mapping of nodes"))
        body = {}
    p = Graph(body, groups=groups, option_dirs=option_dirs, path=where)
    errors.extend(p.parse_errors)
    p.parse_errors = []
    return p


def _parse_map(spec: dict, where: str, groups: Mapping[str, Any], option_dirs: tuple[Path, ...],
               errors: list[ValidationError]) -> MapNode | None:
    _unknown_keys(spec, _MAP_KEYS | {"_target_"}, where, errors, "map node")
    m = spec.get("map")
    if not isinstance(m, Mapping) or "over" not in m:
        errors.append(ValidationError(where, "map", "needs 'map: {over: <node>.<port>, item: <name>}'"))
        return None
    _unknown_keys(m, {"over", "item", "executor", "workers"}, where, errors, "map: block")
    try:
        over = parse_binding(m["over"])
    except ValueError as exc:
        errors.append(ValidationError(where, "map.over", str(exc)))
        return None
    item = str(m.get("item", "item"))
    executor = m.get("executor")
    if executor is not None and executor not in EXECUTORS:
        errors.append(ValidationError(where, "map.executor", f"unknown executor {executor!r}"
                                      f"{did_you_mean(str(executor), EXECUTORS)}; choose {listing(EXECUTORS)}"))
        executor = None
    workers = m.get("workers")
    if workers is not None and (not isinstance(workers, int) or isinstance(workers, bool) or workers < 1):
        errors.append(ValidationError(where, "map.workers", f"must be a positive integer, got {workers!r}"))
        workers = None
    body = _body(spec, where, groups, option_dirs, errors)
    inputs = _bindings(spec.get("in"), errors, where, "in")
    out = _bindings(spec.get("out"), errors, where, "out")
    return MapNode(over=over, body=body, out=out, item=item, inputs=inputs, executor=executor, workers=workers)


def _parse_loop(spec: dict, where: str, groups: Mapping[str, Any], option_dirs: tuple[Path, ...],
                errors: list[ValidationError]) -> LoopNode | None:
    _unknown_keys(spec, _LOOP_KEYS | {"_target_"}, where, errors, "loop node")
    lp = spec.get("loop")
    if not isinstance(lp, Mapping) or "until" not in lp or "max_cycles" not in lp:
        errors.append(ValidationError(where, "loop", "needs 'loop: {until: <body node>.<port>, max_cycles: N}'"))
        return None
    _unknown_keys(lp, {"until", "max_cycles"}, where, errors, "loop: block")
    try:
        until = parse_binding(lp["until"])
    except ValueError as exc:
        errors.append(ValidationError(where, "loop.until", str(exc)))
        return None
    n = lp["max_cycles"]
    if not isinstance(n, int) or isinstance(n, bool) or n < 1:
        errors.append(ValidationError(where, "loop.max_cycles", f"must be a positive integer, got {n!r}"))
        n = 1
    body = _body(spec, where, groups, option_dirs, errors)
    return LoopNode(until=until, body=body, max_cycles=n, inputs=_bindings(spec.get("in"), errors, where, "in"),
                    carry=_bindings(spec.get("carry"), errors, where, "carry"),
                    out=_bindings(spec.get("out"), errors, where, "out"))


def config_dict(config: Any) -> dict[str, Any]:
    """A node's config as a plain dict (a Config instance -> its fields)."""
    if dataclasses.is_dataclass(config) and not isinstance(config, type):
        return {f.name: getattr(config, f.name) for f in dataclasses.fields(config)}
    return dict(config or {})
