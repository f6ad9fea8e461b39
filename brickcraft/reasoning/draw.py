"""Pictures: oblique box drawings of structures, plan steps, and the stability stress map (matplotlib)."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Mapping

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.patches import Polygon  # noqa: E402

from brickcraft.bricks.colors import rgb  # noqa: E402
from brickcraft.bricks.model import Brick, Structure  # noqa: E402
from brickcraft.viz.figures import save_figure  # noqa: E402

_OX, _OY = 0.45 * math.cos(math.radians(35)), 0.45 * math.sin(math.radians(35))


def _proj(x: float, y: float, z: float) -> tuple[float, float]:
    """Oblique projection: x to the right, z (in stud units) up, y receding up-right."""
    return x + _OX * y, z + _OY * y


def _shade(c: tuple[float, float, float], f: float) -> tuple[float, float, float]:
    return tuple(min(1.0, max(0.0, v * f)) for v in c)  # type: ignore[return-value]


def draw_bricks(ax, bricks: list[Brick], colors: Mapping[str, tuple[float, float, float]] | None = None,
                alpha: Mapping[str, float] | None = None, outline: Mapping[str, tuple[str, float, str]] | None = None,
                labels: bool = True) -> None:
    """Draw bricks as oblique boxes (front, top, right faces) on ``ax`` in painter's order."""
    colors = colors or {}
    alpha = alpha or {}
    outline = outline or {}
    for b in sorted(bricks, key=lambda b: (-b.pos[1], b.pos[2], b.pos[0])):
        (x0, y0, z0), (x1, y1, z1) = b.box
        hz = b.type.height_m / b.type.pitch_m
        z0, z1 = z0 * hz, z1 * hz
        c = colors.get(b.id, rgb(b.color))
        a = alpha.get(b.id, 1.0)
        ec, lw, ls = outline.get(b.id, ("black", 0.6, "-"))
        faces = [
            ([(x0, y0, z0), (x1, y0, z0), (x1, y0, z1), (x0, y0, z1)], 1.0),
            ([(x0, y0, z1), (x1, y0, z1), (x1, y1, z1), (x0, y1, z1)], 1.15),
            ([(x1, y0, z0), (x1, y1, z0), (x1, y1, z1), (x1, y0, z1)], 0.75),
        ]
        for pts, f in faces:
            ax.add_patch(Polygon([_proj(*p) for p in pts], closed=True, facecolor=_shade(c, f), alpha=a,
                                 edgecolor=ec, linewidth=lw, linestyle=ls))
        if labels:
            cx, cz = _proj((x0 + x1) / 2, y0, (z0 + z1) / 2)
            ax.text(cx, cz, b.id, ha="center", va="center", fontsize=7, alpha=max(a, 0.5))


def _frame(ax, structure: Structure) -> None:
    bricks = structure.bricks
    if not bricks:
        return
    xs, zs = [], []
    for b in bricks:
        (x0, y0, z0), (x1, y1, z1) = b.box
        hz = b.type.height_m / b.type.pitch_m
        for p in ((x0, y0, z0 * hz), (x1, y1, z1 * hz), (x1, y0, z0 * hz), (x0, y1, z1 * hz)):
            u, v = _proj(*p)
            xs.append(u)
            zs.append(v)
    ax.set_xlim(min(xs) - 1, max(xs) + 1)
    ax.set_ylim(min(min(zs), 0) - 0.5, max(zs) + 1)
    ax.set_aspect("equal")
    ax.axhline(0, color="0.5", linewidth=1)
    ax.set_xticks([])
    ax.set_yticks([])


def _save(fig, path: Path) -> Path:
    return save_figure(fig, path, dpi=110, bbox_inches="tight")


def save_step_picture(plan, step_index: int, path: str | Path) -> Path:
    """Picture of one plan step: placed bricks, the reference (dashed) and the new target (thick), the rest
    of the design faint."""
    step = plan.steps[step_index]
    fig, ax = plt.subplots(figsize=(5, 4))
    placed = {b.id for b in step.after.bricks}
    alpha = {b.id: (1.0 if b.id in placed else 0.12) for b in plan.structure.bricks}
    outline = {step.tgt.id: ("black", 2.5, "-")}
    if step.ref is not None:
        outline[step.ref.id] = ("black", 1.8, "--")
    draw_bricks(ax, list(plan.structure.bricks), alpha=alpha, outline=outline)
    _frame(ax, plan.structure)
    tau = f"tau {step.tau.paper()}" if step.tau is not None else "placed by hand"
    from brickcraft.bricks.tau import skill_name

    words = {"stack": "on", "stack_offset": "offset on", "beside": "beside"}
    ref = (f" {words.get(skill_name(step.tau), 'relative to')} {step.ref.id}"
           if step.ref is not None and step.tau is not None else "")
    ax.set_title(f"step {step.step_id}: {step.tgt.id}{ref} ({tau})", fontsize=9)
    return _save(fig, Path(path))


def save_stability_picture(structure: Structure, stress: Mapping[str, float], path: str | Path,
                           title: str = "") -> Path:
    """Bricks coloured by stress score (0 green .. 1 red; above 1 or infeasible drawn black-red, hatched)."""
    cmap = plt.get_cmap("RdYlGn_r")
    colors, outline = {}, {}
    for b in structure.bricks:
        s = stress.get(b.id, 0.0)
        if not math.isfinite(s) or s > 1.0:
            colors[b.id] = (0.45, 0.0, 0.0)
            outline[b.id] = ("red", 2.0, "-")
        else:
            colors[b.id] = cmap(max(0.0, s))[:3]
    fig, ax = plt.subplots(figsize=(6, 4.2))
    draw_bricks(ax, list(structure.bricks), colors=colors, outline=outline)
    _frame(ax, structure)
    sm = plt.cm.ScalarMappable(cmap=cmap, norm=plt.Normalize(0, 1))
    fig.colorbar(sm, ax=ax, fraction=0.04, label="stress (max joint utilization)")
    ax.set_title(title or f"{structure.name}: stability", fontsize=9)
    return _save(fig, Path(path))
