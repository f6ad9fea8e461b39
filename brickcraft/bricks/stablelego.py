"""StableLego JSON (.json) and BrickGPT text (.txt) design files: parse and write.

StableLego JSON maps brick keys to ``{x, y, z, brick_id, ori}`` in its own brick library
(:data:`STABLELEGO_TYPES`); it keeps ids but not colours, the name or the baseplate. BrickGPT text is one
``HxW (x,y,z)`` line per brick (an optional ``# family: duplo|system`` comment first) and keeps geometry only.
:mod:`brickcraft.bricks.io` picks these formats by extension and checks what a save would lose.
"""

from __future__ import annotations

import json
import re
from typing import Any

from brickcraft.bricks.ldraw import _MAX_PROBLEMS  # one cap on the problems a DesignError lists, every format
from brickcraft.bricks.library import BRICK_TYPES
from brickcraft.bricks.model import Structure
from brickcraft.bricks.validate import MAX_BRICKS, DesignError, build_structure
from brickcraft.safeload import SafeLoadError, load_json

# StableLego library ids -> (height studs along x at ori 0, width along y at ori 0, our type name)
STABLELEGO_TYPES = {1: "system_2x2_weight", 2: "system_2x4", 3: "system_2x6", 4: "system_1x8", 5: "system_1x4",
                    6: "system_1x6", 9: "system_1x2", 10: "system_1x1", 12: "system_2x2"}


_BRICKGPT_LINE = re.compile(r"^\s*(\d+)\s*x\s*(\d+)\s*\(\s*(-?\d+)\s*,\s*(-?\d+)\s*,\s*(-?\d+)\s*\)\s*$")


def _parse_brickgpt(text: str, source: str, name: str) -> Structure:
    rows: list[tuple[int, int, int, int, int, int]] = []
    problems: list[str] = []
    family = None
    for ln, line in enumerate(text.splitlines(), 1):
        s = line.strip()
        if not s:
            continue
        if s.startswith("#"):
            m = re.match(r"#\s*family\s*:\s*(\w+)", s)
            if m:
                family = m.group(1).lower()
            continue
        if len(rows) >= MAX_BRICKS:
            raise DesignError(source, [f"line {ln}: more than {MAX_BRICKS} bricks (the limit of a design)"])
        m = _BRICKGPT_LINE.match(s)
        if not m or max(len(g) for g in m.groups()) > 9:
            problems.append(f"line {ln}: expected 'HxW (x,y,z)', got {s[:40]!r}")
            if len(problems) > _MAX_PROBLEMS:
                break
            continue
        rows.append((ln, *(int(g) for g in m.groups())))  # type: ignore[arg-type]
    if family not in (None, "duplo", "system"):
        problems.append(f"family must be duplo or system, got {family[:20]!r}")
    if problems:
        raise DesignError(source, problems)
    if family is None:
        family = "duplo" if all(f"duplo_{min(a, b)}x{max(a, b)}" in BRICK_TYPES for _, a, b, *_ in rows) else "system"
    raw = []
    for k, (ln, a, b, x, y, z) in enumerate(rows, 1):
        tname = f"{family}_{min(a, b)}x{max(a, b)}"
        bt = BRICK_TYPES.get(tname)
        rot = 0 if bt is None or bt.length == a else 1
        raw.append({"id": f"b{k}", "type": tname, "pos": [x, y, z], "rot": rot})
    if not raw:
        raise DesignError(source, ["no bricks found"])
    ext = [max(r["pos"][i] + (BRICK_TYPES[r["type"]].footprint(r["rot"])[i] if r["type"] in BRICK_TYPES else 0)
               for r in raw) for i in (0, 1)]
    return build_structure(raw, [max(20, ext[0]), max(20, ext[1])], name, source)


def _parse_stablelego(text: str, source: str, name: str) -> Structure:
    try:
        doc = load_json(text, source)
    except SafeLoadError as exc:
        raise DesignError(source, [exc.detail]) from None
    if not isinstance(doc, dict) or not doc:
        raise DesignError(source, ['StableLego JSON is a mapping {"1": {"x", "y", "z", "brick_id", "ori"}, ...}'])
    if len(doc) > MAX_BRICKS:
        raise DesignError(source, [f"{len(doc)} bricks: a design holds at most {MAX_BRICKS}"])
    raw: list[dict[str, Any]] = []
    problems: list[str] = []
    for key, rec in doc.items():
        shown = key if len(key) <= 60 else key[:57] + "..."
        if not isinstance(rec, dict) or not {"x", "y", "z", "brick_id", "ori"} <= set(rec):
            problems.append(f"brick {shown}: needs x, y, z, brick_id, ori")
            continue
        lid = rec["brick_id"]
        tname = STABLELEGO_TYPES.get(lid) if isinstance(lid, int) and not isinstance(lid, bool) else None
        if tname is None:
            problems.append(f"brick {shown}: unknown StableLego brick_id {str(lid)[:20]}; known: "
                            f"{sorted(STABLELEGO_TYPES)}")
            continue
        ori = rec["ori"]
        if ori not in (0, 1) or isinstance(ori, bool):
            problems.append(f"brick {shown}: ori must be 0 or 1, got {str(ori)[:20]}")
            continue
        bt = BRICK_TYPES[tname]
        along_x = bt.width if ori == 0 else bt.length  # ori 0: 'height' (the short side) along x
        rot = 0 if along_x == bt.length else 1
        raw.append({"id": key, "type": tname, "pos": [rec["x"], rec["y"], rec["z"]], "rot": rot})
    if problems:
        raise DesignError(source, problems)
    return build_structure(raw, [64, 64], name, source)


def _brickgpt_text(structure: Structure) -> str:
    fam = {b.type.family for b in structure.bricks}
    head = [f"# family: {fam.pop()}"] if len(fam) == 1 else []
    body = [f"{b.footprint[0]}x{b.footprint[1]} ({b.pos[0]},{b.pos[1]},{b.pos[2]})" for b in structure.bricks]
    return "\n".join(head + body) + "\n"


def _stablelego_text(structure: Structure, source: str) -> str:
    inv = {v: k for k, v in STABLELEGO_TYPES.items()}
    missing = [f"brick {b.id!r}: type {b.type.name} has no StableLego brick_id" for b in structure.bricks
               if b.type.name not in inv]
    if missing:
        raise DesignError(source, missing)
    doc = {}
    for b in structure.bricks:
        ori = 0 if b.footprint[0] == b.type.width else 1
        doc[b.id] = {"x": b.pos[0], "y": b.pos[1], "z": b.pos[2], "brick_id": inv[b.type.name], "ori": ori}
    return json.dumps(doc, indent=1)
