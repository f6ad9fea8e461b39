"""Safe YAML and JSON loading for data files: no code, no alias bombs, no silently dropped keys.

``yaml.safe_load`` already refuses to build arbitrary objects, but it accepts anchors and aliases (a 600-byte
"billion laughs" document expands to billions of nodes for whoever walks it) and, like ``json.loads``, it keeps
the last of two equal keys in a mapping without a word. The loaders here refuse both and say where::

    from brickcraft.safeload import SafeLoadError, load_yaml, load_json

    doc = load_yaml(text, "designs/castle.yaml")
    # SafeLoadError: designs/castle.yaml: line 9: duplicate key 'bricks' (first at line 3)
    meta = load_json(text, "data/demos/meta.json")

Every failure (syntax, duplicate key, alias, nesting too deep, a number too large) is one
:class:`SafeLoadError` (a ``ValueError``) whose message names the source, the line and, where there is one,
the key. A leading UTF-8 byte-order mark is accepted. This module sits below every layer (it imports nothing
from brickcraft) so that any package may use it.
"""

from __future__ import annotations

import json
import json.decoder
import json.scanner
from pathlib import Path
from typing import Any, Callable, Collection, Optional, Union

import yaml
from yaml.composer import ComposerError
from yaml.constructor import ConstructorError, SafeConstructor
from yaml.events import AliasEvent
from yaml.nodes import MappingNode, Node, ScalarNode, SequenceNode

__all__ = ["SafeLoadError", "load_yaml", "load_json", "load_yaml_file", "load_json_file", "read_text",
           "MAX_EXPANDED_NODES"]

BOM = "\ufeff"
# With allow_aliases=True, the largest number of nodes a document may expand to (each alias counted in full).
MAX_EXPANDED_NODES = 1_000_000
_MERGE_TAG = "tag:yaml.org,2002:merge"
_STR_TAG = "tag:yaml.org,2002:str"


class SafeLoadError(ValueError):
    """A YAML or JSON text that cannot be loaded safely.

    Attributes:
        source: the file name (or a label such as "<text>").
        line: 1-based line of the problem, or None when unknown.
        key: the offending mapping key, or None.
        detail: the message without the source (for callers that prefix the source themselves).
    """

    bad_input = True  # the user's file is at fault: the CLI exits 2

    def __init__(self, source: str, detail: str, line: Optional[int] = None, key: Any = None) -> None:
        self.source = str(source)
        self.line = line
        self.key = key
        self.detail = f"line {line}: {detail}" if line is not None else detail
        super().__init__(f"{self.source}: {self.detail}")


def read_text(path: Union[str, Path]) -> str:
    """Read a UTF-8 file, dropping a leading byte-order mark.

    Raises:
        SafeLoadError: the file cannot be read or is not UTF-8.
    """
    try:
        return Path(path).read_bytes().decode("utf-8-sig")
    except (OSError, UnicodeDecodeError) as exc:
        raise SafeLoadError(str(path), f"cannot read: {exc.__class__.__name__}: {exc}") from None


# ----------------------------------------------------------------------------------------------------------- YAML
def _line(node_or_mark: Any) -> Optional[int]:
    mark = getattr(node_or_mark, "start_mark", node_or_mark)
    return None if mark is None else int(mark.line) + 1


class _StrictConstructor(SafeConstructor):
    """SafeConstructor that refuses two equal keys in one mapping (merge keys ``<<`` aside) and keeps the
    scalar values of ``_plain_keys`` as the text written."""

    _source = "<yaml>"
    _plain_keys: frozenset[str] = frozenset()

    def construct_mapping(self, node: Any, deep: bool = False) -> Any:
        if isinstance(node, MappingNode):
            first: dict[Any, Optional[int]] = {}
            for key_node, _ in node.value:
                if key_node.tag == _MERGE_TAG:
                    continue
                key = self.construct_object(key_node, deep=deep)
                try:
                    seen = key in first
                except TypeError:
                    continue  # unhashable: the base class reports it with its position
                if seen:
                    raise SafeLoadError(self._source, f"duplicate key {key!r} (first at line {first[key]})",
                                        _line(key_node), key)
                first[key] = _line(key_node)
        mapping = super().construct_mapping(node, deep=deep)
        if self._plain_keys and isinstance(node, MappingNode):
            for key_node, value_node in node.value:
                if (isinstance(key_node, ScalarNode) and key_node.tag == _STR_TAG
                        and key_node.value in self._plain_keys and isinstance(value_node, ScalarNode)):
                    mapping[key_node.value] = value_node.value
        return mapping


try:  # libyaml's parser makes the events (fast); composing and constructing stay in Python, where we can check
    from yaml.cyaml import CParser as _Parser

    def _init_parser(loader: Any, stream: str) -> None:
        _Parser.__init__(loader, stream)

    _PARSER_BASES: tuple[type, ...] = (_Parser,)
except ImportError:  # pragma: no cover - PyYAML built without libyaml
    _PARSER_BASES = (yaml.reader.Reader, yaml.scanner.Scanner, yaml.parser.Parser)

    def _init_parser(loader: Any, stream: str) -> None:
        yaml.reader.Reader.__init__(loader, stream)
        yaml.scanner.Scanner.__init__(loader)
        yaml.parser.Parser.__init__(loader)


def _make_loader(source: str, allow_aliases: bool, plain_keys: frozenset[str], max_nodes: Optional[int]) -> type:
    """A safe loader class bound to ``source``: its Python composer sees every anchor and alias."""

    # Composer comes first so that its compose_* methods, not the C parser's own composer, build the nodes
    bases = (yaml.composer.Composer, *_PARSER_BASES, _StrictConstructor, yaml.resolver.Resolver)

    class Loader(*bases):  # type: ignore[misc]
        _source = source
        _plain_keys = plain_keys

        def __init__(self, stream: str) -> None:
            _init_parser(self, stream)
            yaml.composer.Composer.__init__(self)
            _StrictConstructor.__init__(self)
            yaml.resolver.Resolver.__init__(self)
            self.saw_alias = False
            self.nodes = 0

        def compose_node(self, parent: Any, index: Any) -> Any:
            event = self.peek_event()
            self.nodes += 1
            if max_nodes is not None and self.nodes > max_nodes:
                raise SafeLoadError(source, f"too large: more than {max_nodes} YAML nodes", _line(event))
            if not allow_aliases and (isinstance(event, AliasEvent) or event.anchor is not None):
                what = f"alias *{event.anchor}" if isinstance(event, AliasEvent) else f"anchor &{event.anchor}"
                raise SafeLoadError(source, f"YAML {what} is not allowed here (anchors and aliases are refused: "
                                    "write the value out)", _line(event))
            self.saw_alias = self.saw_alias or isinstance(event, AliasEvent)
            return super().compose_node(parent, index)

    return Loader


def _expanded_size(root: Node, limit: int, source: str) -> int:
    """Number of nodes ``root`` expands to with every alias written out; refuses cycles and sizes over ``limit``."""
    sizes: dict[int, int] = {}
    busy: set[int] = set()
    stack: list[tuple[Node, bool]] = [(root, False)]
    while stack:
        node, done = stack.pop()
        nid = id(node)
        if nid in sizes:
            continue
        children: list[Node] = []
        if isinstance(node, SequenceNode):
            children = list(node.value)
        elif isinstance(node, MappingNode):
            children = [n for pair in node.value for n in pair]
        if done:
            busy.discard(nid)
            sizes[nid] = 1 + sum(sizes[id(c)] for c in children)
            if sizes[nid] > limit:
                raise SafeLoadError(source, f"YAML aliases expand to more than {limit} nodes", _line(node))
            continue
        if nid in busy:
            raise SafeLoadError(source, "recursive YAML alias (a node contains itself)", _line(node))
        busy.add(nid)
        stack.append((node, True))
        for c in children:
            if id(c) in busy:
                raise SafeLoadError(source, "recursive YAML alias (a node contains itself)", _line(c))
            if id(c) not in sizes:
                stack.append((c, False))
    return sizes[id(root)]


def _decoded(text: Union[str, bytes], source: str) -> str:
    """``text`` as str: bytes decoded as UTF-8, a leading BOM dropped."""
    if isinstance(text, bytes):
        try:
            text = text.decode("utf-8-sig")
        except UnicodeDecodeError as exc:
            raise SafeLoadError(source, f"not UTF-8: {exc}") from None
    return text[1:] if text.startswith(BOM) else text


def load_yaml(text: Union[str, bytes], source: str = "<yaml>", *, allow_aliases: bool = False,
              max_expanded_nodes: int = MAX_EXPANDED_NODES, max_nodes: Optional[int] = None,
              plain_keys: Collection[str] = ()) -> Any:
    """Load one YAML document with the safe schema, refusing duplicate keys and (by default) anchors/aliases.

    Args:
        text: the document (bytes are decoded as UTF-8; a leading BOM is dropped).
        source: the name used in messages (usually the file path).
        allow_aliases: accept anchors and aliases, as long as the expanded document stays under
            ``max_expanded_nodes`` nodes and no node contains itself.
        max_expanded_nodes: the expansion cap used with ``allow_aliases``.
        max_nodes: refuse a document with more nodes than this (checked while parsing, so a huge file stops
            early); None for no cap.
        plain_keys: mapping keys (at any depth) whose scalar values stay the string written, unresolved:
            with ``plain_keys={"id"}``, ``id: 0012`` is "0012" (not 10), ``id: yes`` is "yes" (not True).

    Returns:
        The plain Python value (dict, list, str, int, float, bool, None, ...); None for an empty document.

    Raises:
        SafeLoadError: naming the source, the line and, for a duplicate, the key.
    """
    text = _decoded(text, source)
    loader = _make_loader(source, allow_aliases, frozenset(plain_keys), max_nodes)(text)
    try:
        node = loader.get_single_node()
        if node is None:
            return None
        if loader.saw_alias:
            _expanded_size(node, max_expanded_nodes, source)
        return loader.construct_document(node)
    except SafeLoadError:
        raise
    except (ComposerError, ConstructorError, yaml.MarkedYAMLError) as exc:
        mark = exc.problem_mark or exc.context_mark
        detail = " ".join(p for p in (exc.context, exc.problem) if p) or "invalid YAML"
        raise SafeLoadError(source, f"not valid YAML: {detail}", _line(mark)) from None
    except yaml.YAMLError as exc:
        raise SafeLoadError(source, f"not valid YAML: {str(exc).splitlines()[0] if str(exc) else 'error'}") from None
    except RecursionError:
        raise SafeLoadError(source, "not valid YAML: nested too deeply") from None
    except (ValueError, TypeError, OverflowError) as exc:
        # e.g. an integer with more digits than Python converts, a malformed timestamp or !!binary
        raise SafeLoadError(source, f"not valid YAML: {exc.__class__.__name__}: {str(exc)[:120]}") from None
    finally:
        loader.dispose()


def load_yaml_file(path: Union[str, Path], **kwargs: Any) -> Any:
    """:func:`load_yaml` of a file's text; the path is the source in messages."""
    return load_yaml(read_text(path), str(path), **kwargs)


# ----------------------------------------------------------------------------------------------------------- JSON
class _DuplicateKey(Exception):
    def __init__(self, key: str) -> None:
        super().__init__(key)
        self.key = key


def _refuse_duplicates(pairs: list[tuple[str, Any]]) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for k, v in pairs:
        if k in out:
            raise _DuplicateKey(k)
        out[k] = v
    return out


def _locate_duplicate(text: str, source: str) -> SafeLoadError:
    """Re-parse with the pure-Python scanner to find the line of the first duplicate key (slow, errors only)."""
    found: list[SafeLoadError] = []

    def parse_object(s_and_end: tuple[str, int], strict: bool, scan_once: Callable[..., Any], object_hook: Any,
                     object_pairs_hook: Any, memo: Any = None) -> tuple[Any, int]:
        # JSONObject calls scan_once once per value of this object, in order: record where each value starts
        starts: list[int] = []

        def recording_scan(s: str, idx: int) -> Any:
            starts.append(idx)
            return scan_once(s, idx)

        pairs, end = json.decoder.JSONObject(s_and_end, strict, recording_scan, None, lambda p: p, memo)
        first: dict[str, int] = {}
        for (k, _), at in zip(pairs, starts):
            line = text.count("\n", 0, at) + 1
            if k in first and not found:
                found.append(SafeLoadError(source, f"duplicate key {k!r} (first at line {first[k]})", line, k))
            first.setdefault(k, line)
        return dict(pairs), end

    decoder = json.JSONDecoder()
    decoder.parse_object = parse_object  # type: ignore[attr-defined]
    decoder.scan_once = json.scanner.py_make_scanner(decoder)  # type: ignore[attr-defined]
    try:
        decoder.decode(text)
    except (ValueError, RecursionError):
        pass
    return found[0] if found else SafeLoadError(source, "duplicate key")


def load_json(text: Union[str, bytes], source: str = "<json>") -> Any:
    """Load JSON, refusing duplicate keys in any object.

    Args:
        text: the document (bytes are decoded as UTF-8; a leading BOM is dropped).
        source: the name used in messages (usually the file path).

    Raises:
        SafeLoadError: naming the source, the line and, for a duplicate, the key.
    """
    text = _decoded(text, source)
    try:
        return json.loads(text, object_pairs_hook=_refuse_duplicates)
    except _DuplicateKey:
        raise _locate_duplicate(text, source) from None
    except json.JSONDecodeError as exc:
        raise SafeLoadError(source, f"not valid JSON: {exc.msg} (column {exc.colno})", exc.lineno) from None
    except RecursionError:
        raise SafeLoadError(source, "not valid JSON: nested too deeply") from None
    except (ValueError, OverflowError) as exc:
        # e.g. an integer with more digits than Python converts
        raise SafeLoadError(source, f"not valid JSON: {exc.__class__.__name__}: {str(exc)[:120]}") from None


def load_json_file(path: Union[str, Path]) -> Any:
    """:func:`load_json` of a file's text; the path is the source in messages."""
    return load_json(read_text(path), str(path))
