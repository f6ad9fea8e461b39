"""Draw a recipe's validated node graph (and the perception phases its nodes call) as a PNG.

    python scripts/recipe_graph.py recipes/castle.yaml docs/figures/castle_graph.png [overrides ...]

The recipe is loaded and validated as ``brickcraft run`` would (so the picture shows the stages the overrides
select); nodes are laid out by dependency depth, edges are labelled with the ports they bind. A node whose
resolved config carries phases (``perception.pipeline``: a registered stage per phase, called through its
ports) gets them drawn beside it, with each phase's ports.
"""

from __future__ import annotations

import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.patches import FancyBboxPatch  # noqa: E402

from brickcraft.engine.graph import Ref, StageNode  # noqa: E402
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
    fig, ax = plt.subplots(figsize=(15, 7.5))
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
        stage = node.stage if isinstance(node, StageNode) else type(node).__name__
        opt = f"\n({node.option})" if isinstance(node, StageNode) and node.option else ""
        _box(ax, x, y, 2.0, 0.75, f"{n}\n{stage}{opt}", "#dbe9f6" if n not in phases else "#fde9c9")
    reg = registry()
    for n, ph in phases.items():
        x, y = pos[n]
        ax.text(x, y - 0.75, "phases (registered stages, called through their ports by execute):", fontsize=8,
                ha="center", style="italic")
        for i, (group, call) in enumerate(ph.items()):
            cls = reg[call.stage]
            ins = ", ".join(cls.inputs)
            outs = ", ".join(f"{k}: {type_name(t)}" for k, t in cls.outputs.items())
            _box(ax, x, y - 1.35 - 0.62 * i, 4.4, 0.5, f"{group}: {call.stage}\n({ins}) -> {outs}", "#fff6e0",
                 dashed=True, size=7)
    if phases and "execute" in pos:  # the closed loop that calls them, inside the execute stage (for now)
        x, y = pos["execute"]
        loop = ("inside execute (brickcraft.execution), per plan step:\n"
                "  pick -> render the expected state\n"
                "  -> segmentation -> alignment -> verification(pre)\n"
                "  -> per control cycle: tracking -> overlay\n"
                "       -> policy -> act   (until the skill is done)\n"
                "  -> verification(post) -> retry or next step")
        ax.text(x - 1.3, y - 1.0, loop, fontsize=7.5, family="monospace", va="top",
                bbox={"boxstyle": "round", "fc": "#eef6ea", "ec": "#333333", "ls": "--"})
    xs = [p[0] for p in pos.values()]
    ys = [p[1] for p in pos.values()] + [pos[n][1] - 1.35 - 0.62 * len(ph) for n, ph in phases.items()]
    ax.set_xlim(min(xs) - 2.4, max(xs) + 2.4)
    ax.set_ylim(min(ys) - 0.3, max(ys) + 0.8)
    ax.axis("off")
    ax.set_title(f"{Path(recipe_path).name}" + (f" ({' '.join(overrides)})" if overrides else "") +
                 ": per plan step execute grounds (segmentation, alignment, pre-condition), tracks + overlays "
                 "every control cycle, then verifies (retry)", fontsize=9)
    fig.tight_layout()
    Path(out).parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=110)
    plt.close(fig)


if __name__ == "__main__":
    if len(sys.argv) < 3:
        raise SystemExit(__doc__)
    draw(sys.argv[1], sys.argv[2], sys.argv[3:])
