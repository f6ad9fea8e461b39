"""Design validation: every problem of a raw brick list, named by brick id, before anything is built."""

from __future__ import annotations

import reprlib
from typing import Any, Sequence

from brickcraft.bricks.colors import check_color
from brickcraft.bricks.geometry import grounded_ids, overlapping_pairs
from brickcraft.bricks.library import BRICK_TYPES, get_brick_type
from brickcraft.bricks.model import Brick, Structure

MAX_LAYER = 256
MAX_BASEPLATE = 1024
# A design holds at most this many bricks: the planner and the simulator are built for tens, and refusing
# early keeps a huge file from costing minutes before it fails anyway.
MAX_BRICKS = 10_000


class DesignError(ValueError):
    """A design that cannot be loaded; the message names the file, the bricks and each problem.

    Attributes:
        source: the file (or "<structure>").
        problems: one line per problem.
    """

    bad_input = True  # the user's file is at fault: the CLI exits 2 (brickcraft.engine.errors.is_bad_input)

    def __init__(self, source: str, problems: Sequence[str]) -> None:
        self.source = str(source)
        self.problems = list(problems)
        shown = self.problems[:12]
        more = f"; ... and {len(self.problems) - 12} more" if len(self.problems) > 12 else ""
        super().__init__(f"{self.source}: " + "; ".join(shown) + more)


_REPR = reprlib.Repr()
_REPR.maxstring = _REPR.maxother = 60
_REPR.maxlist = _REPR.maxtuple = _REPR.maxdict = 6
_REPR.maxlevel = 3


def _show(v: Any) -> str:
    """A short repr for messages: a value from a file may be megabytes long or deeply nested."""
    return _REPR.repr(v)


def _int(v: Any) -> int | None:
    if isinstance(v, bool):
        return None
    if isinstance(v, int):
        return v
    if isinstance(v, float) and v.is_integer():
        return int(v)
    return None


def build_structure(raw: Sequence[dict[str, Any]], baseplate: Any = (24, 24), name: str = "structure",
                    source: str = "<design>") -> Structure:
    """Validate raw brick records and build the Structure.

    Each record has ``id``, ``type`` (name), ``pos`` ([x, y, z]), optional ``rot`` (0..3) and ``color``.

    Raises:
        DesignError: with every problem found (bad values, unknown types, duplicate ids, bricks off the
            baseplate, overlapping bricks, floating bricks).
    """
    problems: list[str] = []
    bp = baseplate if isinstance(baseplate, (list, tuple)) else None
    bpv = [_int(v) for v in bp] if bp is not None and len(bp) == 2 else None
    if bpv is None or any(v is None or not 1 <= v <= MAX_BASEPLATE for v in bpv):
        problems.append(f"baseplate must be two integers in 1..{MAX_BASEPLATE}, got {_show(baseplate)}")
        bpv = None
    if not isinstance(raw, (list, tuple)):
        raise DesignError(source, [f"bricks must be a list, got {type(raw).__name__}"])
    if len(raw) > MAX_BRICKS:
        raise DesignError(source, [f"{len(raw)} bricks: a design holds at most {MAX_BRICKS}"])
    bricks: list[Brick] = []
    seen: dict[str, int] = {}
    for i, rec in enumerate(raw):
        if not isinstance(rec, dict):
            problems.append(f"brick #{i + 1}: expected a mapping, got {type(rec).__name__}")
            continue
        rid = rec.get("id", f"b{i + 1}")
        if isinstance(rid, bool) or not isinstance(rid, (str, int)) or str(rid).strip() == "":
            problems.append(f"brick #{i + 1}: id must be a non-empty string, got {_show(rid)}")
            continue
        bid = str(rid)
        where = f"brick {bid if len(bid) <= 60 else bid[:57] + '...'}"
        extra = set(rec) - {"id", "type", "pos", "rot", "color"}
        if extra:
            problems.append(f"{where}: unknown keys {sorted(map(str, extra))}")
        if bid in seen:
            problems.append(f"duplicate id {bid!r} (bricks #{seen[bid] + 1} and #{i + 1})")
            continue
        seen[bid] = i
        tname = rec.get("type")
        if not isinstance(tname, str) or tname not in BRICK_TYPES:
            if not isinstance(tname, str) or len(tname) > 60:
                problems.append(f"{where}: unknown brick type {_show(tname)}; known: {', '.join(sorted(BRICK_TYPES))}")
                continue
            try:
                get_brick_type(str(tname))
            except KeyError as exc:
                problems.append(f"{where}: {exc.args[0]}")
            continue
        pos = rec.get("pos")
        pv = [_int(v) for v in pos] if isinstance(pos, (list, tuple)) and len(pos) == 3 else None
        if pv is None or any(v is None for v in pv):
            problems.append(f"{where}: pos must be three integers [x, y, z], got {_show(pos)}")
            continue
        rot = _int(rec.get("rot", 0))
        if rot is None or not 0 <= rot <= 3:
            problems.append(f"{where}: rot must be an integer 0..3, got {_show(rec.get('rot'))}")
            continue
        if not 0 <= pv[2] < MAX_LAYER:
            problems.append(f"{where}: layer z={pv[2]} out of range 0..{MAX_LAYER - 1}")
            continue
        color = rec.get("color", "")
        if color is None:
            color = ""
        if not isinstance(color, str):
            problems.append(f"{where}: color must be a name, got {_show(color)}")
            continue
        bad_color = check_color(color) if color else None
        if bad_color:
            problems.append(f"{where}: {bad_color}")
            continue
        b = Brick(bid, BRICK_TYPES[tname], tuple(pv), rot, color)  # type: ignore[arg-type]
        if bpv is not None:
            x0, y0, _ = b.pos
            dx, dy = b.footprint
            if x0 < 0 or y0 < 0 or x0 + dx > bpv[0] or y0 + dy > bpv[1]:
                problems.append(f"{where}: off the {bpv[0]}x{bpv[1]} baseplate (covers x {x0}..{x0 + dx - 1}, "
                                f"y {y0}..{y0 + dy - 1})")
                continue
        bricks.append(b)
    for a, b in overlapping_pairs(bricks):
        problems.append(f"bricks {a} and {b} overlap")
    if not problems:
        grounded = grounded_ids(bricks)
        floating = [b.id for b in bricks if b.id not in grounded]
        if floating:
            problems.append(f"floating bricks (not connected to the baseplate through studs): {', '.join(floating)}")
    if not bricks and not problems:
        problems.append("the design has no bricks")
    if problems:
        raise DesignError(source, problems)
    return Structure(tuple(bricks), tuple(bpv), str(name))  # type: ignore[arg-type]


def validate_structure(structure: Structure) -> list[str]:
    """Problems of an already built structure (empty when valid)."""
    raw = [{"id": b.id, "type": b.type.name, "pos": list(b.pos), "rot": b.rot, "color": b.color}
           for b in structure.bricks]
    try:
        build_structure(raw, structure.baseplate, structure.name)
    except DesignError as exc:
        return exc.problems
    return []
