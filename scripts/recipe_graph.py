"""Draw a recipe's validated node graph (and the perception phases its nodes call) as a PNG.

    python scripts/recipe_graph.py recipes/castle.yaml docs/figures/castle_graph.png [overrides ...]

The recipe is loaded and validated as ``brickcraft run`` would (so the picture shows the stages the overrides
select); nodes are laid out by dependency depth, edges are labelled with the ports they bind. A node whose
resolved config carries phases (``perception.pipeline``: a registered stage per phase, called through its
ports) gets them drawn beside it, with each phase's ports. Loop and map nodes are drawn as frames holding their
body, nested (castle.yaml: per plan step -> per attempt -> per control cycle), below the top-level nodes.
"""

from __future__ import annotations

import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.patches import FancyBboxPatch  # noqa: E402

from brickcraft.engine.graph import LoopNode, MapNode, Ref, StageNode  # noqa: E402
from brickcraft.engine.ports import type_name  # noqa: E402
from brickcraft.engine.recipe import load_recipe  # noqa: E402
from brickcraft.engine.plugins import registry  # noqa: E402


def _depths(nodes: dict) -> dict[str, int]:
    depth: dict[str, int] = {}

    def d(n: str) -> int:
        if n not in depth:
            deps = [b.node for b in nodes[n].inputs.values() if isinstance(b, Ref) and b.node in nodes]
            depth[n] = 1 + max((d(x) for x in deps), default=-1)
        return depth[n]

    for n in nodes:
        d(n)
    return depth


def _box(ax, x: float, y: float, w: float, h: float, text: str, color: str, dashed: bool = False,
         size: float = 8.5) -> None:
    ax.add_patch(FancyBboxPatch((x - w / 2, y - h / 2), w, h, boxstyle="round,pad=0.02", fc=color, ec="#333333",
                                lw=1.0, ls="--" if dashed else "-"))
    ax.text(x, y, text, ha="center", va="center", fontsize=size, family="monospace")


_W, _H, _GAP, _PAD = 1.75, 0.7, 0.35, 0.25
_RIGHT = [0.0]  # the rightmost x drawn by the frames (for the axis limits)
#: what the loop's stages call of the perception phases (docs/engine.md "Phases")
_CALLS = {"execution.ground": "segmentation, alignment,\nverification(pre)", "execution.track": "tracking, overlay",
          "execution.verify": "verification(post)"}


def _size(node) -> tuple[float, float]:
    """(width, height) of a node's drawing: a box, or a frame around its body's row."""
    if not isinstance(node, (LoopNode, MapNode)):
        return _W, _H + (0.45 if isinstance(node, StageNode) and node.stage in _CALLS else 0.0)
    sizes = [_size(b) for b in node.body.nodes.values()]
    return (sum(w for w, _ in sizes) + _GAP * (len(sizes) - 1) + 2 * _PAD,
            max(h for _, h in sizes) + 2 * _PAD + 0.45)


def _frame(ax, name: str, node, x: float, y: float) -> tuple[float, float]:
    """Draw ``node`` with its top-left corner at (x, y); returns its (width, height)."""
    w, h = _size(node)
    if not isinstance(node, (LoopNode, MapNode)):
        label = f"{name}\n{node.stage if isinstance(node, StageNode) else type(node).__name__}"
        _box(ax, x + w / 2, y - _H / 2, w, _H, label, "#dbe9f6", size=7.5)
        if isinstance(node, StageNode) and node.stage in _CALLS:
            ax.text(x + w / 2, y - _H - 0.05, _CALLS[node.stage], fontsize=6.5, ha="center", va="top",
                    style="italic", color="#7a4a00")
        return w, h
    if isinstance(node, LoopNode):
        title = f"{name}: loop until {node.until.node}.{node.until.port} (max {node.max_cycles})"
    else:
        title = f"{name}: map over {node.over}"
    ax.add_patch(FancyBboxPatch((x, y - h), w, h, boxstyle="round,pad=0.02", fc="#eef6ea", ec="#333333", lw=1.0,
                                ls="--", alpha=0.6))
    carry = ", ".join(f"{k} <- {b}" for k, b in getattr(node, "carry", {}).items())
    ax.text(x + 0.1, y - 0.08, title + (f"; carries {carry}" if carry else ""), fontsize=7.5, va="top",
            family="monospace")
    cx, prev = x + _PAD, None
    for n, child in node.body.nodes.items():
        cw, _ = _size(child)
        if prev is not None:
            ax.annotate("", xy=(cx, y - 0.45 - _PAD - _H / 2), xytext=(prev, y - 0.45 - _PAD - _H / 2),
                        arrowprops={"arrowstyle": "->", "color": "#555555", "lw": 1.0})
        _frame(ax, n, child, cx, y - 0.45 - _PAD)
        prev = cx + cw
        cx += cw + _GAP
    _RIGHT[0] = max(_RIGHT[0], x + w)
    return w, h


def draw(recipe_path: str, out: str, overrides: list[str]) -> None:
    rec = load_recipe(recipe_path, overrides)
    nodes = rec.pipeline.nodes
    depth = _depths(nodes)
    cols: dict[int, list[str]] = {}
    for n in nodes:
        cols.setdefault(depth[n], []).append(n)
    pos = {n: (2.6 * c, -1.3 * i) for c, names in cols.items() for i, n in enumerate(names)}
    phases = {n: node._config.built.phases for n, node in nodes.items()  # type: ignore[attr-defined]
              if isinstance(node, StageNode) and hasattr(getattr(node, "_config", None), "built")}
    fig, ax = plt.subplots(figsize=(17, 10))
    for n, node in nodes.items():
        for port, b in node.inputs.items():
            if isinstance(b, Ref) and b.node in pos:
                (x0, y0), (x1, y1) = pos[b.node], pos[n]
                ax.annotate("", xy=(x1 - 1.0, y1), xytext=(x0 + 1.0, y0),
                            arrowprops={"arrowstyle": "->", "color": "#555555", "lw": 1.0})
                ax.text((x0 + x1) / 2, (y0 + y1) / 2 + 0.12, f"{b.port} -> {port}", fontsize=7, ha="center",
                        color="#444444")
    for n, (x, y) in pos.items():
        node = nodes[n]
        stage = node.stage if isinstance(node, StageNode) else f"{type(node).__name__[:-4].lower()} (below)"
        opt = f"\n({node.option})" if isinstance(node, StageNode) and node.option else ""
        _box(ax, x, y, 2.0, 0.75, f"{n}\n{stage}{opt}", "#dbe9f6" if n not in phases else "#fde9c9")
    reg = registry()
    for n, ph in phases.items():
        x, y = pos[n]
        ax.text(x, y - 0.75, "phases (registered stages, called through their ports by the loop's nodes):", fontsize=8,
                ha="center", style="italic")
        for i, (group, call) in enumerate(ph.items()):
            cls = reg[call.stage]
            ins = ", ".join(cls.inputs)
            outs = ", ".join(f"{k}: {type_name(t)}" for k, t in cls.outputs.items())
            _box(ax, x, y - 1.35 - 0.62 * i, 4.4, 0.5, f"{group}: {call.stage}\n({ins}) -> {outs}", "#fff6e0",
                 dashed=True, size=7)
    bottom = min([p[1] for p in pos.values()] + [pos[n][1] - 1.35 - 0.62 * len(ph) for n, ph in phases.items()])
    y = bottom - 0.4
    for n, node in nodes.items():  # each top-level loop / map node expanded below, nested frames
        if isinstance(node, (LoopNode, MapNode)):
            _, h = _frame(ax, n, node, min(xs0 for xs0, _ in pos.values()) - 1.0, y)
            y -= h + 0.5
    ys_extra = [y + 0.3]
    xs = [p[0] for p in pos.values()]
    ys = [p[1] for p in pos.values()] + [pos[n][1] - 1.35 - 0.62 * len(ph) for n, ph in phases.items()] + ys_extra
    ax.set_xlim(min(xs) - 2.4, max(max(xs) + 2.4, _RIGHT[0] + 0.3))
    ax.set_ylim(min(ys) - 0.3, max(ys) + 0.8)
    ax.axis("off")
    ax.set_title(f"{Path(recipe_path).name}" + (f" ({' '.join(overrides)})" if overrides else "") +
                 ": the closed loop as loop nodes (below): per plan step, per attempt (retry until verified), "
                 "per control cycle (until the skill is done)", fontsize=9)
    fig.tight_layout()
    Path(out).parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=110)
    plt.close(fig)


if __name__ == "__main__":
    if len(sys.argv) < 3:
        raise SystemExit(__doc__)
    draw(sys.argv[1], sys.argv[2], sys.argv[3:])
