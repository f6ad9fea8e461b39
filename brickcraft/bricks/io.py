"""Design files: load / save YAML, LDraw (.ldr / .mpd), BrickGPT text (.txt), StableLego JSON (.json).

Every loader goes through :func:`brickcraft.bricks.validate.build_structure`, so a design either loads whole
and valid or raises :class:`DesignError` naming the file, the bricks and each problem.
"""

from __future__ import annotations

import json
import os
import re
import tempfile
from pathlib import Path
from typing import Any, Union

import numpy as np
import yaml

from brickcraft.bricks.colors import color_name, ldraw_code
from brickcraft.bricks.library import BRICK_TYPES, BrickType
from brickcraft.bricks.model import Brick, Structure
from brickcraft.bricks.validate import DesignError, build_structure

__all__ = ["DesignError", "load_design", "save_design", "export_ldraw", "parse_design_text", "atomic_write_text"]

# LDraw units per stud pitch / per layer, by family.
LDU_PITCH = {"duplo": 40, "system": 20}
LDU_HEIGHT = {"duplo": 48, "system": 24}
# our grid frame (x, y, z up) -> LDraw frame (X, -Y up, Z): X = x, Y = -z, Z = y
_P = np.array([[1.0, 0, 0], [0, 0, -1.0], [0, 1.0, 0]])
# StableLego library ids -> (height studs along x at ori 0, width along y at ori 0, our type name)
STABLELEGO_TYPES = {1: "system_2x2_weight", 2: "system_2x4", 3: "system_2x6", 4: "system_1x8", 5: "system_1x4",
                    6: "system_1x6", 9: "system_1x2", 10: "system_1x1", 12: "system_2x2"}
_MAX_FILE_BYTES = 20_000_000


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


# ----------------------------------------------------------------------------------------------------------- load
def load_design(path: Union[str, Path]) -> Structure:
    """Load a design by file extension (.yaml/.yml, .ldr/.mpd, .txt BrickGPT, .json StableLego).

    Raises:
        DesignError: unreadable file, unknown extension, or any validation problem.
    """
    p = Path(path)
    try:
        if p.stat().st_size > _MAX_FILE_BYTES:
            raise DesignError(str(p), [f"file larger than {_MAX_FILE_BYTES} bytes"])
        text = p.read_text(encoding="utf-8", errors="strict")
    except DesignError:
        raise
    except (OSError, UnicodeDecodeError) as exc:
        raise DesignError(str(p), [f"cannot read: {exc.__class__.__name__}: {exc}"]) from None
    return parse_design_text(text, p.suffix.lower(), source=str(p), name=p.stem)


def parse_design_text(text: str, ext: str, source: str = "<text>", name: str = "structure") -> Structure:
    """Parse design text of the format named by ``ext`` (``.yaml``, ``.ldr``, ``.mpd``, ``.txt``, ``.json``)."""
    ext = ext if ext.startswith(".") else "." + ext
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
        doc = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        raise DesignError(source, [f"not valid YAML: {str(exc).splitlines()[0]}"]) from None
    except (RecursionError, ValueError, TypeError) as exc:
        raise DesignError(source, [f"not valid YAML: {exc.__class__.__name__}"]) from None
    if not isinstance(doc, dict):
        raise DesignError(source, ["a design is a mapping with name, baseplate and bricks"])
    unknown = set(doc) - {"name", "baseplate", "bricks", "description", "meta"}
    if unknown:
        raise DesignError(source, [f"unknown top-level keys {sorted(map(str, unknown))}"])
    if "bricks" not in doc:
        raise DesignError(source, ["missing 'bricks' list"])
    return build_structure(doc["bricks"], doc.get("baseplate", [24, 24]), str(doc.get("name", name)), source)


def _parse_ldraw(text: str, source: str, name: str) -> Structure:
    files: dict[str, list[tuple[int, str]]] = {}
    order: list[str] = []
    current = "__main__"
    files[current] = []
    for ln, line in enumerate(text.splitlines(), 1):
        s = line.strip()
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
    meta = {"name": name, "baseplate": None}

    def expand(fname: str, m: np.ndarray, t: np.ndarray, parent_color: int, depth: int) -> None:
        pending_id: str | None = None
        for ln, s in files[fname]:
            if len(raw) + len(problems) > 20_000:
                if not problems or not problems[-1].startswith("more than"):
                    problems.append("more than 20000 bricks / problems (sub-models expand too far)")
                return
            tok = s.split()
            if not tok:
                continue
            if tok[0] == "0" and len(tok) >= 3 and tok[1] == "!BRICKCRAFT":
                if tok[2] == "id" and len(tok) >= 4:
                    pending_id = tok[3]
                elif tok[2] == "baseplate" and len(tok) >= 5 and depth == 0:
                    meta["baseplate"] = [_num(tok[3]), _num(tok[4])]
                elif tok[2] == "name" and len(tok) >= 4 and depth == 0:
                    meta["name"] = " ".join(tok[3:])
                continue
            if tok[0] != "1":
                continue
            if len(tok) < 15:
                problems.append(f"line {ln}: a type-1 line needs 15 fields, got {len(tok)}")
                continue
            try:
                vals = [float(v) for v in tok[1:14]]
            except ValueError:
                problems.append(f"line {ln}: non-numeric field in {s[:60]!r}")
                continue
            if not all(np.isfinite(vals)):
                problems.append(f"line {ln}: non-finite number")
                continue
            code = int(vals[0]) if vals[0].is_integer() else 16
            code = parent_color if code in (16, 24) else code
            with np.errstate(over="ignore", invalid="ignore"):
                pos = m @ np.array(vals[1:4]) + t
                rm = m @ np.array(vals[4:13]).reshape(3, 3)
            if not (np.isfinite(pos).all() and np.isfinite(rm).all()) or np.abs(pos).max() > 1e7:
                problems.append(f"line {ln}: position or matrix out of range")
                continue
            part = " ".join(tok[14:]).lower().replace("\\", "/").split("/")[-1]
            if part in files and part != fname:
                if depth >= 16:
                    problems.append(f"line {ln}: sub-models nested deeper than 16")
                else:
                    expand(part, rm, pos, code, depth + 1)
                pending_id = None
                continue
            bid = pending_id or f"b{len(raw) + 1}"
            pending_id = None
            bt = parts.get(part)
            if bt is None:
                problems.append(f"brick {bid} (line {ln}): unknown part {part!r}; known: "
                                f"{', '.join(sorted(parts))}")
                continue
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
            raw.append({"id": bid, "type": bt.name, "pos": grid, "rot": rot, "color": color_name(code)})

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
    return build_structure(raw, bp, str(meta["name"]), source)


def _num(s: str) -> Any:
    try:
        return int(s)
    except ValueError:
        return s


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
        m = _BRICKGPT_LINE.match(s)
        if not m:
            problems.append(f"line {ln}: expected 'HxW (x,y,z)', got {s[:40]!r}")
            continue
        rows.append((ln, *(int(g) for g in m.groups())))  # type: ignore[arg-type]
    if family not in (None, "duplo", "system"):
        problems.append(f"family must be duplo or system, got {family!r}")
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
        doc = json.loads(text)
    except (json.JSONDecodeError, RecursionError, ValueError) as exc:
        raise DesignError(source, [f"not valid JSON: {exc.__class__.__name__}: {str(exc)[:80]}"]) from None
    if not isinstance(doc, dict) or not doc:
        raise DesignError(source, ['StableLego JSON is a mapping {"1": {"x", "y", "z", "brick_id", "ori"}, ...}'])
    raw: list[dict[str, Any]] = []
    problems: list[str] = []
    for key, rec in doc.items():
        if not isinstance(rec, dict) or not {"x", "y", "z", "brick_id", "ori"} <= set(rec):
            problems.append(f"brick {key}: needs x, y, z, brick_id, ori")
            continue
        lid = rec["brick_id"]
        tname = STABLELEGO_TYPES.get(lid) if isinstance(lid, int) and not isinstance(lid, bool) else None
        if tname is None:
            problems.append(f"brick {key}: unknown StableLego brick_id {lid!r}; known: {sorted(STABLELEGO_TYPES)}")
            continue
        ori = rec["ori"]
        if ori not in (0, 1) or isinstance(ori, bool):
            problems.append(f"brick {key}: ori must be 0 or 1, got {ori!r}")
            continue
        bt = BRICK_TYPES[tname]
        along_x = bt.width if ori == 0 else bt.length  # ori 0: 'height' (the short side) along x
        rot = 0 if along_x == bt.length else 1
        raw.append({"id": str(key), "type": tname, "pos": [rec["x"], rec["y"], rec["z"]], "rot": rot})
    if problems:
        raise DesignError(source, problems)
    return build_structure(raw, [64, 64], name, source)


# ----------------------------------------------------------------------------------------------------------- save
def atomic_write_text(path: Path, text: str) -> None:
    """Write text to ``path`` through a temporary file and os.replace."""
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", dir=str(path.parent))
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as f:
            f.write(text)
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def design_dict(structure: Structure) -> dict[str, Any]:
    """The YAML design schema as a plain dict."""
    return {"name": structure.name, "baseplate": list(structure.baseplate),
            "bricks": [{"id": b.id, "type": b.type.name, "pos": list(b.pos), "rot": b.rot, "color": b.color}
                       for b in structure.bricks]}


def design_yaml(structure: Structure) -> str:
    """YAML text of a design, one flow-style line per brick."""
    lines = [f"name: {structure.name}", f"baseplate: [{structure.baseplate[0]}, {structure.baseplate[1]}]", "bricks:"]
    for b in structure.bricks:
        lines.append(f"  - {{id: {b.id}, type: {b.type.name}, pos: [{b.pos[0]}, {b.pos[1]}, {b.pos[2]}], "
                     f"rot: {b.rot}, color: {b.color}}}")
    return "\n".join(lines) + "\n"


def save_design(structure: Structure, path: Union[str, Path]) -> Path:
    """Write a design; the format follows the extension (.yaml/.yml, .ldr, .txt BrickGPT, .json StableLego)."""
    p = Path(path)
    ext = p.suffix.lower()
    if ext in (".yaml", ".yml"):
        atomic_write_text(p, design_yaml(structure))
    elif ext in (".ldr", ".mpd"):
        export_ldraw(structure, p)
    elif ext == ".txt":
        fam = {b.type.family for b in structure.bricks}
        head = [f"# family: {fam.pop()}"] if len(fam) == 1 else []
        body = [f"{b.footprint[0]}x{b.footprint[1]} ({b.pos[0]},{b.pos[1]},{b.pos[2]})" for b in structure.bricks]
        atomic_write_text(p, "\n".join(head + body) + "\n")
    elif ext == ".json":
        inv = {v: k for k, v in STABLELEGO_TYPES.items()}
        doc = {}
        for i, b in enumerate(structure.bricks, 1):
            if b.type.name not in inv:
                raise ValueError(f"brick {b.id}: type {b.type.name} has no StableLego brick_id")
            along_x = b.footprint[0]
            ori = 0 if along_x == b.type.width else 1
            doc[str(i)] = {"x": b.pos[0], "y": b.pos[1], "z": b.pos[2], "brick_id": inv[b.type.name], "ori": ori}
        atomic_write_text(p, json.dumps(doc, indent=1))
    else:
        raise ValueError(f"unknown design extension {ext!r}")
    return p


def ldraw_line(b: Brick) -> str:
    """The LDraw type-1 line of a brick (part origin at the top centre of the body)."""
    pitch, height = LDU_PITCH[b.type.family], LDU_HEIGHT[b.type.family]
    dx, dy = b.footprint
    x = (b.pos[0] + dx / 2) * pitch
    z = (b.pos[1] + dy / 2) * pitch
    y = -(b.pos[2] + 1) * height
    m = _ROTS[b.rot]
    nums = " ".join(f"{v:g}" for v in (x, y, z, *[0.0 + round(float(e)) for e in m.ravel()]))
    return f"1 {ldraw_code(b.color)} {nums} {b.type.ldraw_part}"


def export_ldraw(structure_or_plan: Any, path: Union[str, Path]) -> Path:
    """Write an LDraw model; for an AssemblyPlan, bricks in build order with ``0 STEP`` after each step."""
    steps = getattr(structure_or_plan, "steps", None)
    if steps is not None:
        structure = structure_or_plan.structure
        groups = [[s.tgt] for s in steps]
    else:
        structure = structure_or_plan
        groups = [list(structure.bricks)]
    lines = [f"0 {structure.name}", f"0 Name: {Path(path).name}", "0 Author: brickcraft",
             f"0 !BRICKCRAFT name {structure.name}",
             f"0 !BRICKCRAFT baseplate {structure.baseplate[0]} {structure.baseplate[1]}"]
    for g in groups:
        for b in g:
            lines.append(f"0 !BRICKCRAFT id {b.id}")
            lines.append(ldraw_line(b))
        if steps is not None:
            lines.append("0 STEP")
    p = Path(path)
    atomic_write_text(p, "\n".join(lines) + "\n")
    return p
