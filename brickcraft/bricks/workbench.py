"""WorkBenchMark task files (YAML): import the target assembly as a Structure and the pick-area layout as data.

A task file is a mapping with ``blocks`` (the assembled design) and optionally ``initial_blocks`` (where the
bricks lie before assembly); ``name`` and ``description`` may sit beside them. Each block is::

    - {name: base, type: brick_4x2, color: red, pos: [0.112, 0.064, 0.00955], rotation: [0, 0, 90]}

``pos`` is the brick's centre in metres (z up), ``rotation`` is [roll, pitch, yaw] in degrees. ``brick_2x2`` is
our ``duplo_2x2``, ``brick_4x2`` our ``duplo_2x4`` (its length 4 along x at yaw 0); colours are red, blue,
green and yellow. The data's lattice is 16 mm in x and y with layers of :data:`WB_LAYER_M` (19.1 mm; ours are
19.2 mm, and layers map by index). Each centre becomes its footprint's min-corner cell: x, y on the lattice
within :data:`XY_TOL_M`, the layer within :data:`Z_TOL_M` of ``(k + 0.5) * WB_LAYER_M``; roll and pitch within
:data:`ANGLE_TOL_DEG` of 0 and yaw within it of a multiple of 90. A 2x4 at yaw 90 or 270 is ``rot`` 1 (0 or 180:
``rot`` 0); a 2x2 is ``rot`` 0 at every quarter turn (the same cells; our designs write squares at 0, so the
task encoding's turn stays the world turn). The design is then shifted so that its smallest x and y are 0 and
its lowest layer is 0, and built by :func:`~brickcraft.bricks.validate.build_structure` (overlaps, floating
bricks, duplicate names: the usual checks) on a baseplate of at least 24 x 24 studs.

``initial_blocks`` come back as plain data, one ``{type, color, x_m, y_m, yaw_deg}`` per block in file order
(our type names; x, y the centre in the file's metres; any yaw, upright only), the shape of a pick-area layout.

:mod:`brickcraft.bricks.io` sends a ``.yaml`` / ``.yml`` file here when its top level has ``blocks`` and no
``bricks`` (:func:`is_workbench_doc`). Every problem is a :class:`~brickcraft.bricks.validate.DesignError`
naming the block and the value.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from brickcraft.bricks.library import BRICK_TYPES, DUPLO_PITCH_M
from brickcraft.bricks.model import Structure
from brickcraft.bricks.validate import MAX_BASEPLATE, MAX_BRICKS, DesignError, build_structure
from brickcraft.safeload import SafeLoadError, load_yaml, read_text

__all__ = ["WorkbenchTask", "is_workbench_doc", "parse_workbench", "parse_workbench_text", "load_workbench_task",
           "WB_TYPES", "WB_COLORS", "WB_PITCH_M", "WB_LAYER_M"]

#: WorkBenchMark block type -> our brick type name
WB_TYPES = {"brick_2x2": "duplo_2x2", "brick_4x2": "duplo_2x4"}
#: the colours a WorkBenchMark block may have (all of them names of :mod:`brickcraft.bricks.colors`)
WB_COLORS = ("red", "blue", "green", "yellow")
#: stud lattice pitch of the data (m)
WB_PITCH_M = DUPLO_PITCH_M
#: layer height of the data (m); our Duplo layer is 19.2 mm, layers map by index
WB_LAYER_M = 0.0191
#: largest distance (m) of a min corner from the x / y lattice
XY_TOL_M = 0.002
#: largest distance (m) of a centre from its layer's centre height
Z_TOL_M = 0.003
#: largest distance (deg) of roll / pitch from 0 and of yaw from a multiple of 90
ANGLE_TOL_DEG = 0.5
#: least baseplate side (studs) of an imported design, as our designs use
MIN_BASEPLATE = 24

_BLOCK_KEYS = ("name", "type", "color", "pos", "rotation")
_TOP_KEYS = {"blocks", "initial_blocks", "name", "description"}
_MAX_FILE_BYTES = 20_000_000
_MAX_YAML_NODES = 40 * MAX_BRICKS + 4096  # about 17 nodes a block, blocks and initial_blocks
_MAX_PROBLEMS = 200
_MAX_ABS = 1e6  # largest |value| of a coordinate (m) or an angle (deg): far beyond any table, and no overflow


@dataclass(frozen=True)
class WorkbenchTask:
    """An imported WorkBenchMark task.

    Attributes:
        structure: the target assembly, min-corner cells shifted to start at stud (0, 0) layer 0.
        initial_blocks: the pick-area layout, ``{type, color, x_m, y_m, yaw_deg}`` per block in file order;
            None when the file has no ``initial_blocks``.
    """

    structure: Structure
    initial_blocks: list[dict[str, Any]] | None = None


def is_workbench_doc(doc: Any) -> bool:
    """Whether a loaded YAML document is a WorkBenchMark task: a mapping with ``blocks`` and no ``bricks``."""
    return isinstance(doc, dict) and "blocks" in doc and "bricks" not in doc


def _label(block: Any, i: int, what: str) -> str:
    """How messages name a block: ``block 'base'`` (or ``block #3`` without a usable name)."""
    nm = block.get("name") if isinstance(block, dict) else None
    if isinstance(nm, str) and nm.strip():
        return f"{what} {nm if len(nm) <= 60 else nm[:57] + '...'!r}"
    return f"{what} #{i + 1}"


def _short(v: Any) -> str:
    r = repr(v)
    return r if len(r) <= 60 else r[:57] + "..."


def _numbers(v: Any, n: int) -> list[float] | None:
    """``v`` as ``n`` floats, or None unless it is a list of ``n`` real numbers of magnitude under 1e6."""
    if not isinstance(v, (list, tuple)) or len(v) != n:
        return None
    out = []
    for x in v:
        if isinstance(x, bool) or not isinstance(x, (int, float)):
            return None
        try:
            f = float(x)
        except OverflowError:  # an int too large for a float
            return None
        if not math.isfinite(f) or abs(f) >= _MAX_ABS:
            return None
        out.append(f)
    return out


def _angle_off(deg: float, step: float) -> tuple[int, float]:
    """Nearest multiple of ``step`` (as an index mod 360/step) and the distance to it in degrees."""
    k = round(deg / step)
    return int(k) % round(360 / step), abs(deg - k * step)


# what _common gives: name, our type name, colour, pos (m), rotation (deg)
_Fields = tuple[str, str, str, list[float], list[float]]


def _common(block: Any, i: int, where: str, problems: list[str]) -> _Fields | None:
    """Check the fields every block has; (name, our type, colour, pos, rotation) or None (problems noted)."""
    if not isinstance(block, dict):
        problems.append(f"{where}: expected a mapping with {', '.join(_BLOCK_KEYS)}, got {type(block).__name__}")
        return None
    bad = len(problems)
    extra = [k for k in block if k not in _BLOCK_KEYS]
    if extra:
        problems.append(f"{where}: unknown keys {sorted(map(str, extra))} (a block has {', '.join(_BLOCK_KEYS)})")
    missing = [k for k in _BLOCK_KEYS if k not in block]
    if missing:
        problems.append(f"{where}: missing {', '.join(missing)}")
    name = block.get("name")
    if "name" in block and (not isinstance(name, str) or not name.strip()):
        problems.append(f"{where}: name must be a non-empty string, got {_short(name)}")
    wtype = block.get("type")
    if "type" in block and (not isinstance(wtype, str) or wtype not in WB_TYPES):
        problems.append(f"{where}: unknown type {_short(wtype)} (known: {', '.join(WB_TYPES)})")
    color = block.get("color")
    if "color" in block and (not isinstance(color, str) or color not in WB_COLORS):
        problems.append(f"{where}: unknown color {_short(color)} (known: {', '.join(WB_COLORS)})")
    pos = _numbers(block.get("pos"), 3)
    if "pos" in block and pos is None:
        problems.append(f"{where}: pos must be three numbers [x, y, z] in metres (finite, under 1e6), got "
                        f"{_short(block.get('pos'))}")
    rotation = _numbers(block.get("rotation"), 3)
    if "rotation" in block and rotation is None:
        problems.append(f"{where}: rotation must be three numbers [roll, pitch, yaw] in degrees (finite, "
                        f"under 1e6), got {_short(block.get('rotation'))}")
    if rotation is not None:
        for axis, deg in zip(("roll", "pitch"), rotation[:2]):
            _, off = _angle_off(deg, 360.0)
            if off > ANGLE_TOL_DEG:
                problems.append(f"{where}: rotation {axis} = {deg:g} deg; only upright blocks are supported "
                                f"(roll and pitch 0, within {ANGLE_TOL_DEG:g} deg)")
    if len(problems) > bad:
        return None
    return name, WB_TYPES[wtype], color, pos, rotation  # type: ignore[return-value]


def _cell(value: float, step: float) -> tuple[int, float]:
    """Nearest lattice index of ``value`` (m) on a lattice of ``step`` and the residual (m)."""
    k = round(value / step)
    return int(k), value - k * step


def _placed(block: dict[str, Any], i: int, problems: list[str]) -> dict[str, Any] | None:
    """A ``blocks`` entry as a raw brick record of build_structure (unshifted), or None (problems noted)."""
    where = _label(block, i, "block")
    got = _common(block, i, where, problems)
    if got is None:
        return None
    name, tname, color, (cx, cy, cz), (_, _, yaw) = got
    quarter, off = _angle_off(yaw, 90.0)
    if off > ANGLE_TOL_DEG:
        problems.append(f"{where}: rotation yaw = {yaw:g} deg is not a multiple of 90 (within {ANGLE_TOL_DEG:g} deg)")
        return None
    bt = BRICK_TYPES[tname]
    rot = 0 if bt.length == bt.width else quarter % 2
    dx, dy = bt.footprint(rot)
    cell: list[int] = []
    ok = True
    for axis, centre, half in (("x", cx, dx * WB_PITCH_M / 2), ("y", cy, dy * WB_PITCH_M / 2)):
        k, res = _cell(centre - half, WB_PITCH_M)
        if abs(res) > XY_TOL_M:
            problems.append(f"{where}: pos {axis} = {centre:.6g} m is off the {WB_PITCH_M * 1000:g} mm stud lattice "
                            f"(min corner {centre - half:.6g} m, {abs(res) * 1000:.2f} mm from it; tolerance "
                            f"{XY_TOL_M * 1000:g} mm)")
            ok = False
        cell.append(k)
    k, res = _cell(cz - WB_LAYER_M / 2, WB_LAYER_M)
    if abs(res) > Z_TOL_M:
        problems.append(f"{where}: pos z = {cz:.6g} m is off the {WB_LAYER_M * 1000:g} mm layers (centre "
                        f"{abs(res) * 1000:.2f} mm from layer {k}'s; tolerance {Z_TOL_M * 1000:g} mm)")
        ok = False
    cell.append(k)
    if not ok:
        return None
    return {"id": name, "type": tname, "pos": cell, "rot": rot, "color": color}


def _initial(block: dict[str, Any], i: int, problems: list[str]) -> dict[str, Any] | None:
    """An ``initial_blocks`` entry as a pick-area layout item, or None (problems noted)."""
    got = _common(block, i, _label(block, i, "initial block"), problems)
    if got is None:
        return None
    _, tname, color, (x, y, _), (_, _, yaw) = got
    return {"type": tname, "color": color, "x_m": x, "y_m": y, "yaw_deg": yaw}


def _block_list(doc: dict[str, Any], key: str, source: str) -> list[Any]:
    blocks = doc[key]
    if not isinstance(blocks, list):
        raise DesignError(source, [f"{key} must be a list of blocks, got {type(blocks).__name__}"])
    if len(blocks) > MAX_BRICKS:
        raise DesignError(source, [f"{len(blocks)} {key}: a design holds at most {MAX_BRICKS} bricks"])
    return blocks


def _read_blocks(doc: dict, key: str, source: str, read, problems: list[str]) -> list[dict[str, Any]]:
    """Each block of ``doc[key]`` through ``read(block, index, problems)`` (None: a problem was noted), stopping
    once there are too many problems to list."""
    out: list[dict[str, Any]] = []
    for i, block in enumerate(_block_list(doc, key, source)):
        item = read(block, i, problems)
        if item is not None:
            out.append(item)
        if len(problems) > _MAX_PROBLEMS:
            problems.append("too many problems; stopped reading")
            break
    return out


def parse_workbench(doc: Any, source: str = "<workbench>", name: str = "structure") -> WorkbenchTask:
    """Import an already loaded WorkBenchMark task document.

    Args:
        doc: the YAML document (a mapping with ``blocks``, optional ``initial_blocks``, ``name``,
            ``description``).
        source: the file name used in messages.
        name: the structure's name when the document has none (usually the file stem).

    Returns:
        The shifted, validated Structure and the initial layout (None without ``initial_blocks``).

    Raises:
        DesignError: naming the block and the value of every problem found.
    """
    if not is_workbench_doc(doc):
        raise DesignError(source, ["a WorkBenchMark task is a mapping with a 'blocks' list (and no 'bricks')"])
    unknown = set(doc) - _TOP_KEYS
    if unknown:
        raise DesignError(source, [(f"unknown top-level keys {sorted(map(str, unknown))} (a task has "
                                    f"{', '.join(sorted(_TOP_KEYS))})")])
    doc_name = doc.get("name", "")
    if not isinstance(doc_name, str):
        raise DesignError(source, [f"name must be a string, got a {type(doc_name).__name__}"])
    problems: list[str] = []
    raw = _read_blocks(doc, "blocks", source, _placed, problems)
    initial: list[dict[str, Any]] | None = None
    if "initial_blocks" in doc and len(problems) <= _MAX_PROBLEMS:
        initial = _read_blocks(doc, "initial_blocks", source, _initial, problems)
    if not raw and not problems:
        problems.append("blocks is empty: the task has no bricks")
    if problems:
        raise DesignError(source, problems)
    lo = [min(r["pos"][a] for r in raw) for a in range(3)]
    extent = [0, 0]
    for r in raw:
        r["pos"] = [r["pos"][a] - lo[a] for a in range(3)]
        fp = BRICK_TYPES[r["type"]].footprint(r["rot"])
        extent = [max(extent[a], r["pos"][a] + fp[a]) for a in range(2)]
    if max(extent) > MAX_BASEPLATE:
        raise DesignError(source, [(f"the blocks span {extent[0]} x {extent[1]} studs; a design is at most "
                                    f"{MAX_BASEPLATE} studs on a side")])
    baseplate = [max(MIN_BASEPLATE, e) for e in extent]
    structure = build_structure(raw, baseplate, doc_name or name, source)
    return WorkbenchTask(structure, initial)


def parse_workbench_text(text: str, source: str = "<workbench>", name: str = "structure") -> WorkbenchTask:
    """Import WorkBenchMark task text (YAML, loaded safely: no tags beyond the safe schema, no aliases,
    no duplicate keys; block names are taken as written).

    Raises:
        DesignError: invalid YAML, not a task, or any problem :func:`parse_workbench` finds.
    """
    try:
        doc = load_yaml(text, source, max_nodes=_MAX_YAML_NODES, plain_keys=("name",))
    except SafeLoadError as exc:
        raise DesignError(source, [exc.detail]) from None
    return parse_workbench(doc, source, name)


def load_workbench_task(path: str | Path) -> WorkbenchTask:
    """Import a WorkBenchMark task file: the Structure (as ``load_design`` gives it) and the initial layout.

    Raises:
        DesignError: unreadable file or any problem :func:`parse_workbench` finds.
    """
    p = Path(path)
    try:
        if p.stat().st_size > _MAX_FILE_BYTES:
            raise DesignError(str(p), [f"file larger than {_MAX_FILE_BYTES} bytes"])
    except OSError as exc:
        raise DesignError(str(p), [f"cannot read: {exc.__class__.__name__}: {exc}"]) from None
    try:
        text = read_text(p)
    except SafeLoadError as exc:
        raise DesignError(str(p), [exc.detail]) from None
    return parse_workbench_text(text, str(p), p.stem)
