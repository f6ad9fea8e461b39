"""Design files: load / save YAML, LDraw (.ldr / .mpd), BrickGPT text (.txt), StableLego JSON (.json).

Every loader goes through :func:`brickcraft.bricks.validate.build_structure`, so a design either loads whole
and valid or raises :class:`DesignError` naming the file, the bricks and each problem. Files are read as UTF-8
(a leading byte-order mark is dropped); YAML and JSON go through :mod:`brickcraft.safeload` (no anchors or
aliases, no duplicate keys); a design holds at most :data:`MAX_BRICKS` bricks, checked before validation.

:func:`save_design` writes atomically and only what loads back unchanged: YAML and LDraw keep every id, type,
position, rotation, colour, the baseplate and the name (ids and names are quoted where needed); the StableLego
JSON keeps ids but not colours, the name or the baseplate, and BrickGPT text keeps geometry only, so saving a
structure those formats cannot hold raises :class:`DesignError` naming the bricks (``lossy=True`` accepts the
loss). LDraw colours map as :mod:`brickcraft.bricks.colors` describes (``ldraw_<code>`` beyond its table).

This module holds the entry points, the YAML format and the save-time loss check; LDraw lives in
:mod:`brickcraft.bricks.ldraw`, StableLego JSON and BrickGPT text in :mod:`brickcraft.bricks.stablelego`,
WorkBenchMark task files (YAML told apart by content: ``blocks``, no ``bricks``) in
:mod:`brickcraft.bricks.workbench`; saving always writes our own YAML.
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any, Union

import yaml

from brickcraft.atomic import atomic_write_text
# LDU_*, ldraw_line, STABLELEGO_TYPES: re-exported (they lived here before the formats got their own modules)
from brickcraft.bricks.ldraw import LDU_HEIGHT, LDU_PITCH, _parse_ldraw, export_ldraw, ldraw_line, ldraw_text
from brickcraft.bricks.model import Structure
from brickcraft.bricks.stablelego import (STABLELEGO_TYPES, _brickgpt_text, _parse_brickgpt, _parse_stablelego,
                                          _stablelego_text)
from brickcraft.bricks.validate import MAX_BRICKS, DesignError, build_structure
from brickcraft.bricks.workbench import is_workbench_doc, parse_workbench
from brickcraft.safeload import BOM, SafeLoadError, load_yaml

__all__ = ["DesignError", "MAX_BRICKS", "load_design", "save_design", "export_ldraw", "ldraw_text",
           "parse_design_text", "design_yaml", "yaml_scalar", "atomic_write_text"]

_MAX_FILE_BYTES = 20_000_000
# A YAML brick record is about 14 nodes ({id, type, pos: [x, y, z], rot, color}); the cap stops a file far
# over MAX_BRICKS while it is parsed, long before its bricks are counted.
_MAX_YAML_NODES = 16 * MAX_BRICKS + 4096


# ----------------------------------------------------------------------------------------------------------- load
def load_design(path: Union[str, Path]) -> Structure:
    """Load a design by file extension (.yaml/.yml, .ldr/.mpd, .txt BrickGPT, .json StableLego); a .yaml/.yml
    file whose top level has ``blocks`` and no ``bricks`` is a WorkBenchMark task (:mod:`brickcraft.bricks.workbench`).

    Raises:
        DesignError: unreadable file, unknown extension, or any validation problem.
    """
    p = Path(path)
    try:
        if p.stat().st_size > _MAX_FILE_BYTES:
            raise DesignError(str(p), [f"file larger than {_MAX_FILE_BYTES} bytes"])
        text = p.read_bytes().decode("utf-8-sig")  # -sig: editors on Windows start files with a BOM
    except DesignError:
        raise
    except (OSError, UnicodeDecodeError) as exc:
        raise DesignError(str(p), [f"cannot read: {exc.__class__.__name__}: {exc}"]) from None
    return parse_design_text(text, p.suffix.lower(), source=str(p), name=p.stem)


def parse_design_text(text: str, ext: str, source: str = "<text>", name: str = "structure") -> Structure:
    """Parse design text of the format named by ``ext`` (``.yaml``, ``.ldr``, ``.mpd``, ``.txt``, ``.json``)."""
    ext = ext if ext.startswith(".") else "." + ext
    if text.startswith(BOM):
        text = text[1:]
    if ext in (".yaml", ".yml"):
        return _parse_yaml(text, source, name)
    if ext in (".ldr", ".mpd"):
        return _parse_ldraw(text, source, name)
    if ext == ".txt":
        return _parse_brickgpt(text, source, name)
    if ext == ".json":
        return _parse_stablelego(text, source, name)
    raise DesignError(source, [f"unknown design extension {ext!r}; use .yaml/.yml, .ldr/.mpd, .txt or .json"])


def _parse_yaml(text: str, source: str, name: str) -> Structure:
    try:
        # ids and the name are taken as written: `id: 0012` is "0012" and `id: yes` is "yes", not 10 / True
        doc = load_yaml(text, source, max_nodes=_MAX_YAML_NODES, plain_keys=("id", "name"))
    except SafeLoadError as exc:
        limit = f" (a design holds at most {MAX_BRICKS} bricks)" if "too large" in exc.detail else ""
        raise DesignError(source, [exc.detail + limit]) from None
    if not isinstance(doc, dict):
        raise DesignError(source, ["a design is a mapping with name, baseplate and bricks"])
    if is_workbench_doc(doc):  # by content: `blocks` and no `bricks` is a WorkBenchMark task
        return parse_workbench(doc, source, name).structure
    unknown = set(doc) - {"name", "baseplate", "bricks", "description", "meta"}
    if unknown:
        raise DesignError(source, [f"unknown top-level keys {sorted(map(str, unknown))}"])
    if "bricks" not in doc:
        raise DesignError(source, ["missing 'bricks' list"])
    doc_name = doc.get("name", "")
    if not isinstance(doc_name, str):
        raise DesignError(source, [f"name must be a string, got a {type(doc_name).__name__}"])
    return build_structure(doc["bricks"], doc.get("baseplate", [24, 24]), doc_name or name, source)


# ----------------------------------------------------------------------------------------------------------- save
_PLAIN = re.compile(r"[A-Za-z_][A-Za-z0-9_.\-]*")
_YAML_RESOLVER = yaml.resolver.Resolver()


def _yaml_escape(ch: str) -> str:
    named = {"\\": "\\\\", '"': '\\"', "\n": "\\n", "\t": "\\t", "\r": "\\r", "\0": "\\0"}
    if ch in named:
        return named[ch]
    o = ord(ch)
    # YAML's printable set less its extra line breaks (NEL, LS, PS) and the BOM, which a reader would fold
    printable = (0x20 <= o <= 0x7E or 0xA0 <= o <= 0xD7FF or 0xE000 <= o <= 0xFFFD or 0x10000 <= o <= 0x10FFFF)
    if printable and o not in (0x2028, 0x2029, 0xFEFF):
        return ch
    return f"\\x{o:02x}" if o <= 0xFF else f"\\u{o:04x}" if o <= 0xFFFF else f"\\U{o:08x}"


def yaml_scalar(text: str) -> str:
    """``text`` as a YAML scalar that reads back as the same string: plain when it is a simple word that YAML
    does not resolve to anything else (``b1``, ``duplo_2x2``), else double-quoted with escapes."""
    if _PLAIN.fullmatch(text) and _YAML_RESOLVER.resolve(yaml.ScalarNode, text, (True, False)) == \
            "tag:yaml.org,2002:str":
        return text
    return '"' + "".join(_yaml_escape(ch) for ch in text) + '"'


def design_dict(structure: Structure) -> dict[str, Any]:
    """The YAML design schema as a plain dict."""
    return {"name": structure.name, "baseplate": list(structure.baseplate),
            "bricks": [{"id": b.id, "type": b.type.name, "pos": list(b.pos), "rot": b.rot, "color": b.color}
                       for b in structure.bricks]}


def design_yaml(structure: Structure) -> str:
    """YAML text of a design, one flow-style line per brick (ids, names and colours quoted where needed)."""
    q = yaml_scalar
    lines = [f"name: {q(structure.name)}", f"baseplate: [{structure.baseplate[0]}, {structure.baseplate[1]}]",
             "bricks:"]
    for b in structure.bricks:
        lines.append(f"  - {{id: {q(b.id)}, type: {q(b.type.name)}, pos: [{b.pos[0]}, {b.pos[1]}, {b.pos[2]}], "
                     f"rot: {b.rot}, color: {q(b.color)}}}")
    return "\n".join(lines) + "\n"




def _losses(structure: Structure, back: Structure, ext: str) -> list[str]:
    """What of ``structure`` would not survive a save and load as ``back``."""
    out: list[str] = []
    if len(back) != len(structure):
        return [f"{len(structure)} bricks would load back as {len(back)}"]
    for a, b in zip(structure.bricks, back.bricks):
        for field in ("id", "type", "pos", "rot", "color"):
            va, vb = getattr(a, field), getattr(b, field)
            if field == "type":
                va, vb = va.name, vb.name
            if va != vb:
                out.append(f"brick {a.id!r}: {field} {va!r} would load back from {ext} as {vb!r}")
    if back.baseplate != structure.baseplate:
        out.append(f"baseplate {list(structure.baseplate)} would load back as {list(back.baseplate)}")
    if ext in (".yaml", ".yml", ".ldr", ".mpd") and back.name != structure.name:
        out.append(f"name {structure.name!r} would load back as {back.name!r}")
    return out


def save_design(structure: Structure, path: Union[str, Path], *, lossy: bool = False) -> Path:
    """Write a design atomically; the format follows the extension (.yaml/.yml, .ldr/.mpd, .txt BrickGPT,
    .json StableLego).

    The text is parsed back before it is written: a file that would not load, or would load different from
    ``structure`` (an id, type, position, rotation, colour, the baseplate; the name for YAML and LDraw, where
    .txt and .json take it from the file name), is not written.

    Args:
        structure: the design.
        path: the file to write.
        lossy: write even when the format cannot hold everything (BrickGPT text has no ids or colours,
            StableLego JSON no colours or baseplate); the file must still load.

    Raises:
        DesignError: naming the file and each brick or value that the file would not keep.
    """
    p = Path(path)
    ext = p.suffix.lower()
    if ext in (".yaml", ".yml"):
        text = design_yaml(structure)
    elif ext in (".ldr", ".mpd"):
        text = ldraw_text(structure, p.name)
    elif ext == ".txt":
        text = _brickgpt_text(structure)
    elif ext == ".json":
        text = _stablelego_text(structure, str(p))
    else:
        raise DesignError(str(p), [f"unknown design extension {ext!r}; use .yaml/.yml, .ldr/.mpd, .txt or .json"])
    try:
        back = parse_design_text(text, ext, source=str(p), name=p.stem)
    except DesignError as exc:
        raise DesignError(str(p), ["the design would not load back: " + "; ".join(exc.problems[:3])]) from None
    losses = [] if lossy else _losses(structure, back, ext)
    if losses:
        hint = " (save as .yaml or .ldr to keep everything, or pass lossy=True)" if ext in (".txt", ".json") else ""
        raise DesignError(str(p), [losses[0] + hint] + losses[1:])
    atomic_write_text(p, text)
    return p
