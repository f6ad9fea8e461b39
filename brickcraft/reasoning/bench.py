"""Planner benchmark: median plan time for the paper's four structures and random structures of growing size
(general T), and stability-LP time against structure size. Run ``python -m brickcraft.reasoning.bench`` or the
``bench.planner`` stage (``recipes/bench_planner.yaml``).
"""

from __future__ import annotations

import argparse
import statistics
import time
from pathlib import Path
from typing import Any, Callable, Sequence

from brickcraft.bricks.io import load_design
from brickcraft.reasoning.config import PlannerConfig
from brickcraft.reasoning.generate import random_structure
from brickcraft.reasoning.planner import plan_assembly
from brickcraft.reasoning.stability import analyze_stability

_ROOT = Path(__file__).resolve().parents[2]
PAPER = ("pyramid", "stairs", "house", "castle")


def _median_time(fn: Callable[[], Any], repeats: int) -> tuple[float, float]:
    """(median wall time, median process CPU time) of ``fn`` over ``repeats`` calls after one warm-up, s.

    CPU time is reported too because the wall time of a shared machine includes waiting for a core."""
    fn()  # warm-up (imports, caches)
    wall, cpu = [], []
    for _ in range(repeats):
        t0, c0 = time.perf_counter(), time.process_time()
        fn()
        wall.append(time.perf_counter() - t0)
        cpu.append(time.process_time() - c0)
    return statistics.median(wall), statistics.median(cpu)


def run_benchmark(sizes: Sequence[int] = (25, 50, 100, 200), stability_sizes: Sequence[int] = (10, 20, 50, 100, 200),
                  repeats: int = 3, seed: int = 0, designs_dir: Path | None = None,
                  progress: Callable | None = None) -> tuple[str, dict[str, float]]:
    """Measure; returns (markdown table, flat metrics)."""
    designs_dir = designs_dir or _ROOT / "designs"
    wrap = progress or (lambda it, **kw: it)
    rows: list[tuple[str, int, str, float]] = []
    metrics: dict[str, float] = {}
    paper_cfg = PlannerConfig()
    for name in wrap(PAPER, desc="paper structures"):
        s = load_design(designs_dir / f"{name}.yaml")
        t, c = _median_time(lambda: plan_assembly(s, paper_cfg), repeats)
        rows.append((name, len(s), "paper", t, c))
        metrics[f"plan_s_{name}"] = t
    gen_cfg = PlannerConfig(skills="general", camera_anchor="baseplate")
    structures = {}
    for n in wrap(sorted(set(sizes) | set(stability_sizes)), desc="random structures"):
        structures[n] = random_structure(n, seed + n, gen_cfg)
    for n in wrap(list(sizes), desc="plan random"):
        s = structures[n]
        t, c = _median_time(lambda: plan_assembly(s, gen_cfg), repeats)
        rows.append((f"random {n}", n, "general", t, c))
        metrics[f"plan_s_random_{n}"] = t
    stab_rows = []
    for n in wrap(list(stability_sizes), desc="stability"):
        s = structures[n]
        t, c = _median_time(lambda: analyze_stability(s), max(repeats, 5) * 4)
        tv, cv = _median_time(lambda: analyze_stability(s, verdict_only=True), max(repeats, 5) * 4)
        stab_rows.append((n, t, c, tv, cv))
        metrics[f"stability_ms_{n}"] = t * 1000
        metrics[f"stability_verdict_ms_{n}"] = tv * 1000
    md = ["| structure | bricks | skill set | median plan time, wall (s) | CPU (s) |", "|---|---:|---|---:|---:|"]
    md += [f"| {r[0]} | {r[1]} | {r[2]} | {r[3]:.3f} | {r[4]:.3f} |" for r in rows]
    md += ["", "| bricks | stability LP, min-max with stress: wall (ms) | CPU (ms) | verdict only: wall (ms) | CPU (ms) |",
           "|---:|---:|---:|---:|---:|"]
    md += [f"| {n} | {t * 1000:.2f} | {c * 1000:.2f} | {tv * 1000:.2f} | {cv * 1000:.2f} |"
           for n, t, c, tv, cv in stab_rows]
    return "\n".join(md) + "\n", metrics


def main(argv: list[str] | None = None) -> int:
    """CLI: print the benchmark tables (and write them with ``--out FILE``)."""
    p = argparse.ArgumentParser(prog="python -m brickcraft.reasoning.bench")
    p.add_argument("--sizes", type=int, nargs="*", default=[25, 50, 100, 200])
    p.add_argument("--stability-sizes", type=int, nargs="*", default=[10, 20, 50, 100, 200])
    p.add_argument("--repeats", type=int, default=3)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--out", default=None)
    a = p.parse_args(argv)
    md, _ = run_benchmark(a.sizes, a.stability_sizes, a.repeats, a.seed)
    print(md)
    if a.out:
        from brickcraft.bricks.io import atomic_write_text

        atomic_write_text(Path(a.out), md)
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
