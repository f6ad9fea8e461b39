"""LDraw design files (.ldr / .mpd): parse them into a validated structure, write structures and plans.

Parsing follows sub-model references (``0 FILE`` sections, nested up to 16 deep) with their matrices and
inherited colours; a brick must sit on the stud grid at a quarter turn about the vertical, and the work a file
may cause is bounded (:data:`MAX_BRICKS` bricks, ``10 * MAX_BRICKS`` type-1 lines). Ids, the name, the
baseplate and types that share a part with another (the StableLego weight) travel in ``0 !BRICKCRAFT`` meta
lines as JSON strings. LDraw colours map as :mod:`brickcraft.bricks.colors` describes. :mod:`brickcraft.bricks.io`
picks this format by extension (``load_design`` / ``save_design``) and re-exports :func:`ldraw_text` and
:func:`export_ldraw`.
"""

from __future__ import annotations

import json
import re
from pathlib import Path
from typing import Any, Union

import numpy as np

from brickcraft.atomic import atomic_write_text
from brickcraft.bricks.colors import INHERITED_CODES, MAX_LDRAW_CODE, color_name, ldraw_code
from brickcraft.bricks.library import BRICK_TYPES, BrickType
from brickcraft.bricks.model import Brick, Structure
from brickcraft.bricks.validate import MAX_BRICKS, DesignError, build_structure

# LDraw units per stud pitch / per layer, by family.
LDU_PITCH = {"duplo": 40, "system": 20}
LDU_HEIGHT = {"duplo": 48, "system": 24}
# our grid frame (x, y, z up) -> LDraw frame (X, -Y up, Z): X = x, Y = -z, Z = y
_P = np.array([[1.0, 0, 0], [0, 0, -1.0], [0, 1.0, 0]])
# Type-1 lines an LDraw file may expand to (sub-models included): bounds the work of nested references
# that multiply without adding bricks.
_MAX_LDRAW_LINES = 10 * MAX_BRICKS
_MAX_PROBLEMS = 200
_DIRECT_COLOR = 0x2000000


def _rot_matrix(rot: int) -> np.ndarray:
    """LDraw 3x3 rotation of a part turned ``rot`` quarter turns about our +z (up)."""
    c, s = [(1, 0), (0, 1), (-1, 0), (0, -1)][rot % 4]
    r = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1.0]])
    return _P @ r @ _P.T


_ROTS = [_rot_matrix(k) for k in range(4)]


def _part_types() -> dict[str, BrickType]:
    out: dict[str, BrickType] = {}
    for bt in BRICK_TYPES.values():
        if not bt.name.endswith("_weight"):
            out.setdefault(bt.ldraw_part.lower(), bt)
    return out


def _meta_value(line: str) -> str | None:
    """The value of a ``0 !BRICKCRAFT <key> <value>`` line: a JSON string (as written by :func:`ldraw_text`)
    or, in older files, the rest of the line; None for a malformed JSON string."""
    fields = line.split(None, 3)
    rest = fields[3].strip() if len(fields) == 4 else ""
    if rest.startswith('"'):
        try:
            value = json.loads(rest)
        except ValueError:
            return None
        return value if isinstance(value, str) else None
    return rest


_DECIMAL = re.compile(r"[0-9]{1,9}")
_HEX = re.compile(r"0[xX][0-9a-fA-F]{1,7}")


def _color_code(token: str) -> int | None:
    """An LDraw colour field: a decimal code or a direct colour ``0x2RRGGBB``; None when it is neither."""
    # ASCII digits only: int() alone would also take "1_0", "+4" or non-Latin digits
    if _DECIMAL.fullmatch(token):
        code = int(token)
    elif _HEX.fullmatch(token):
        code = int(token, 16)
    else:
        return None
    return code if code <= MAX_LDRAW_CODE else None


def _parse_ldraw(text: str, source: str, name: str) -> Structure:
    files: dict[str, list[tuple[int, str]]] = {}
    order: list[str] = []
    current = "__main__"
    files[current] = []
    # LDraw lines end in CR / LF only; str.splitlines would also split at U+2028, form feeds and the like
    for ln, line in enumerate(re.split(r"\r\n|\r|\n", text), 1):
        s = line.strip(" \t")
        if s.upper().startswith("0 FILE "):
            current = s[7:].strip().lower()
            if current not in files:
                files[current] = []
                order.append(current)
            continue
        files[current].append((ln, s))
    main = "__main__" if any(s.startswith("1 ") for _, s in files["__main__"]) or not order else order[0]
    parts = _part_types()
    raw: list[dict[str, Any]] = []
    problems: list[str] = []
    meta: dict[str, Any] = {"name": name, "baseplate": None}
    work = [0]  # type-1 lines visited, sub-model references included

    def stop() -> bool:
        if len(raw) > MAX_BRICKS:
            problems.append(f"more than {MAX_BRICKS} bricks (the limit of a design)")
        elif work[0] > _MAX_LDRAW_LINES:
            problems.append(f"sub-models expand to more than {_MAX_LDRAW_LINES} lines")
        elif len(problems) > _MAX_PROBLEMS:
            problems.append("too many problems; stopped reading")
        else:
            return False
        return True

    def expand(fname: str, m: np.ndarray, t: np.ndarray, parent_color: int, depth: int) -> bool:
        """Add the bricks of ``fname``; False once a limit is reached (stop reading)."""
        pending_id: str | None = None
        pending_type: str | None = None
        for ln, s in files[fname]:
            tok = s.split()
            if not tok:
                continue
            if tok[0] == "0" and len(tok) >= 3 and tok[1] == "!BRICKCRAFT":
                value = _meta_value(s)
                if value is None:
                    problems.append(f"line {ln}: bad quoted value in {s[:60]!r}")
                elif tok[2] == "id":
                    pending_id = value
                elif tok[2] == "type":
                    pending_type = value
                elif tok[2] == "baseplate" and len(tok) >= 5 and depth == 0:
                    meta["baseplate"] = [_num(tok[3]), _num(tok[4])]
                elif tok[2] == "name" and depth == 0:
                    meta["name"] = value
                continue
            if tok[0] != "1":
                continue
            work[0] += 1
            if stop():
                return False
            if len(tok) < 15:
                problems.append(f"line {ln}: a type-1 line needs 15 fields, got {len(tok)}")
                continue
            code = _color_code(tok[1])
            if code is None:
                problems.append(f"line {ln}: colour {tok[1][:20]!r} is not an LDraw colour code "
                                "(a whole number such as 4, or a direct colour 0x2RRGGBB)")
                continue
            try:
                vals = [float(v) for v in tok[2:14]]
            except ValueError:
                problems.append(f"line {ln}: non-numeric field in {s[:60]!r}")
                continue
            if not all(np.isfinite(vals)):
                problems.append(f"line {ln}: non-finite number")
                continue
            code = parent_color if code in INHERITED_CODES else code
            with np.errstate(over="ignore", invalid="ignore"):
                pos = m @ np.array(vals[0:3]) + t
                rm = m @ np.array(vals[3:12]).reshape(3, 3)
            if not (np.isfinite(pos).all() and np.isfinite(rm).all()) or np.abs(pos).max() > 1e7:
                problems.append(f"line {ln}: position or matrix out of range")
                continue
            part = " ".join(tok[14:]).lower().replace("\\", "/").split("/")[-1]
            if part in files and part != fname:
                if depth >= 16:
                    problems.append(f"line {ln}: sub-models nested deeper than 16")
                elif not expand(part, rm, pos, code, depth + 1):
                    return False
                pending_id = pending_type = None
                continue
            bid = pending_id if pending_id is not None else f"b{len(raw) + 1}"
            tname, pending_id, pending_type = pending_type, None, None
            bt = parts.get(part)
            if bt is None:
                problems.append(f"brick {bid} (line {ln}): unknown part {part[:40]!r}; known: "
                                f"{', '.join(sorted(parts))}")
                continue
            if tname is not None:  # a type sharing its part with another (the StableLego weight)
                named = BRICK_TYPES.get(tname)
                if named is None or named.ldraw_part.lower() != part:
                    problems.append(f"brick {bid} (line {ln}): type {tname[:40]!r} is not part {part}")
                    continue
                bt = named
            rot = next((k for k in range(4) if np.allclose(rm, _ROTS[k], atol=1e-3)), None)
            if rot is None:
                problems.append(f"brick {bid} (line {ln}): orientation is not a quarter turn about the vertical")
                continue
            dx, dy = bt.footprint(rot)
            pitch, height = LDU_PITCH[bt.family], LDU_HEIGHT[bt.family]
            gx, gy, gz = pos[0] / pitch - dx / 2, pos[2] / pitch - dy / 2, -pos[1] / height - 1
            grid = [round(v) for v in (gx, gy, gz)]
            if not np.allclose([gx, gy, gz], grid, atol=1e-3):
                problems.append(f"brick {bid} (line {ln}): position ({pos[0]:g}, {pos[1]:g}, {pos[2]:g}) LDU is "
                                f"off the {pitch}-LDU stud grid / {height}-LDU layers")
                continue
            # 16 / 24 left at the top level: the brick type's own colour
            color = "" if code in INHERITED_CODES else color_name(code)
            raw.append({"id": bid, "type": bt.name, "pos": grid, "rot": rot, "color": color})
        return True

    expand(main, np.eye(3), np.zeros(3), 16, 0)
    if problems:
        raise DesignError(source, problems)
    if not raw:
        raise DesignError(source, ["no bricks (type-1 lines with known parts) found"])
    bp = meta["baseplate"]
    if bp is None:
        ext_x = max(r["pos"][0] + BRICK_TYPES[r["type"]].footprint(r["rot"])[0] for r in raw)
        ext_y = max(r["pos"][1] + BRICK_TYPES[r["type"]].footprint(r["rot"])[1] for r in raw)
        bp = [max(24, ext_x), max(24, ext_y)]
    return build_structure(raw, bp, str(meta["name"]) or name, source)


def _num(s: str) -> Any:
    try:
        return int(s)
    except ValueError:
        return s


def _one_line(text: str) -> str:
    """``text`` fit for an LDraw comment: anything that is not printable (line breaks above all) becomes '?'."""
    return "".join(ch if ch.isprintable() else "?" for ch in text)


def _quoted(text: str) -> str:
    # JSON with every non-ASCII character escaped: one line, whatever the text holds
    return json.dumps(text, ensure_ascii=True)


def ldraw_line(b: Brick) -> str:
    """The LDraw type-1 line of a brick (part origin at the top centre of the body)."""
    pitch, height = LDU_PITCH[b.type.family], LDU_HEIGHT[b.type.family]
    dx, dy = b.footprint
    x = (b.pos[0] + dx / 2) * pitch
    z = (b.pos[1] + dy / 2) * pitch
    y = -(b.pos[2] + 1) * height
    m = _ROTS[b.rot]
    nums = " ".join(f"{v:g}" for v in (x, y, z, *[0.0 + round(float(e)) for e in m.ravel()]))
    code = ldraw_code(b.color)
    color = f"0x{code:07X}" if code >= _DIRECT_COLOR else str(code)
    return f"1 {color} {nums} {b.type.ldraw_part}"


def ldraw_text(structure_or_plan: Any, filename: str = "model.ldr") -> str:
    """LDraw text of a structure, or of an AssemblyPlan (bricks in build order, ``0 STEP`` after each step).

    Ids, the name and types that share a part with another (the StableLego weight) go into
    ``0 !BRICKCRAFT`` meta lines, as JSON strings so that any text survives.
    """
    steps = getattr(structure_or_plan, "steps", None)
    if steps is not None:
        structure = structure_or_plan.structure
        groups = [[s.tgt] for s in steps]
    else:
        structure = structure_or_plan
        groups = [list(structure.bricks)]
    default_type = _part_types()
    lines = [f"0 {_one_line(structure.name)}", f"0 Name: {_one_line(filename)}", "0 Author: brickcraft",
             f"0 !BRICKCRAFT name {_quoted(structure.name)}",
             f"0 !BRICKCRAFT baseplate {structure.baseplate[0]} {structure.baseplate[1]}"]
    for g in groups:
        for b in g:
            lines.append(f"0 !BRICKCRAFT id {_quoted(b.id)}")
            if default_type.get(b.type.ldraw_part.lower()) is not b.type:
                lines.append(f"0 !BRICKCRAFT type {_quoted(b.type.name)}")
            lines.append(ldraw_line(b))
        if steps is not None:
            lines.append("0 STEP")
    return "\n".join(lines) + "\n"


def export_ldraw(structure_or_plan: Any, path: Union[str, Path]) -> Path:
    """Write an LDraw model atomically; for an AssemblyPlan, bricks in build order with ``0 STEP`` after each."""
    p = Path(path)
    atomic_write_text(p, ldraw_text(structure_or_plan, p.name))
    return p
