"""Planner benchmark: median plan time for the paper's four structures and random structures of growing size
(general T), and stability-LP time against structure size. Run ``python -m brickcraft.reasoning.bench`` or the
``bench.planner`` stage (``recipes/bench_planner.yaml``). ``--baseline FILE`` also times the ``analyze_stability``
of another version of ``stability.py`` (e.g. ``git show HEAD:brickcraft/reasoning/stability.py > /tmp/old.py``)
on the same structures in the same run, interleaved, for before/after comparisons.

``--plan-cli`` times the ``brickcraft plan`` command itself (start-up, planning, writing plan.json, manual.ldr
and the pictures) as subprocesses: the castle against a one-brick design, interleaved in one run, and checks
that the castle costs at most :data:`PLAN_CLI_TARGET_S` more. ``--plan-cli-baseline TREE`` runs the same two
commands from another checkout (``git archive HEAD | tar -x -C TREE``) in the same loop.
"""

from __future__ import annotations

import argparse
import importlib.util
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any, Callable, Sequence
from unittest import mock

from brickcraft.bricks.io import load_design
from brickcraft.bricks.model import Structure
from brickcraft.paths import REPO_ROOT
from brickcraft.reasoning.config import PlannerConfig
from brickcraft.reasoning.generate import random_structure
from brickcraft.reasoning import planner as _planner
from brickcraft.reasoning.planner import plan_assembly
from brickcraft.reasoning.stability import analyze_stability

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


def _load_baseline(path: Path) -> Callable:
    """``analyze_stability`` of the stability module in the file ``path``."""
    spec = importlib.util.spec_from_file_location("_stability_baseline", path)
    if spec is None or spec.loader is None:
        raise ValueError(f"--baseline {path}: not a Python file")
    mod = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = mod  # dataclasses look their module up there
    spec.loader.exec_module(mod)
    if not hasattr(mod, "analyze_stability"):
        raise ValueError(f"--baseline {path}: no analyze_stability in it")
    return mod.analyze_stability


def _fresh(s: Structure) -> Structure:
    """An equal structure that is a new object, so no per-structure cache can answer a timed call."""
    return Structure(tuple(s.bricks), s.baseplate, s.name)


def run_benchmark(sizes: Sequence[int] = (25, 50, 100, 200), stability_sizes: Sequence[int] = (10, 20, 50, 100, 200),
                  repeats: int = 3, seed: int = 0, designs_dir: Path | None = None,
                  progress: Callable | None = None, baseline: Path | None = None) -> tuple[str, dict[str, float]]:
    """Measure; returns (markdown table, flat metrics).

    Args:
        baseline: a ``stability.py`` file of another version to time beside the current one: its\n            ``analyze_stability`` is timed on the same structures and swapped into the planner for extra plan rows.
    """
    designs_dir = designs_dir or REPO_ROOT / "designs"
    wrap = progress or (lambda it, **kw: it)
    rows: list[tuple[str, int, str, float, float]] = []
    metrics: dict[str, float] = {}
    base_fn = _load_baseline(Path(baseline)) if baseline is not None else None
    variants = [("", None)] + ([(" (baseline stability)", base_fn)] if base_fn is not None else [])

    def plan_time(s: Structure, cfg: PlannerConfig, fn: Callable | None) -> tuple[float, float]:
        if fn is None:
            return _median_time(lambda: plan_assembly(s, cfg), repeats)
        with mock.patch.object(_planner, "analyze_stability", fn):  # the planner's own stability calls
            return _median_time(lambda: plan_assembly(s, cfg), repeats)

    paper_cfg = PlannerConfig()
    for name in wrap(PAPER, desc="paper structures"):
        s = load_design(designs_dir / f"{name}.yaml")
        for label, fn in variants:
            t, c = plan_time(s, paper_cfg, fn)
            rows.append((name + label, len(s), "paper", t, c))
            metrics[f"{'baseline_' if label else ''}plan_s_{name}"] = t
    gen_cfg = PlannerConfig(skills="general", camera_anchor="baseplate")
    structures = {}
    for n in wrap(sorted(set(sizes) | set(stability_sizes)), desc="random structures"):
        structures[n] = random_structure(n, seed + n, gen_cfg)
    for n in wrap(list(sizes), desc="plan random"):
        for label, fn in variants:
            t, c = plan_time(structures[n], gen_cfg, fn)
            rows.append((f"random {n}{label}", n, "general", t, c))
            metrics[f"{'baseline_' if label else ''}plan_s_random_{n}"] = t
    stab_rows = []
    fns = {"": analyze_stability}
    if base_fn is not None:
        fns["baseline "] = base_fn
    for n in wrap(list(stability_sizes), desc="stability"):
        s = structures[n]
        for label, fn in fns.items():
            t, c = _median_time(lambda: fn(_fresh(s)), max(repeats, 5) * 4)
            tv, cv = _median_time(lambda: fn(_fresh(s), verdict_only=True), max(repeats, 5) * 4)
            stab_rows.append((f"{label}{n}", t, c, tv, cv))
            key = "baseline_" if label else ""
            metrics[f"{key}stability_ms_{n}"] = t * 1000
            metrics[f"{key}stability_verdict_ms_{n}"] = tv * 1000
    md = ["| structure | bricks | skill set | median plan time, wall (s) | CPU (s) |", "|---|---:|---|---:|---:|"]
    md += [f"| {r[0]} | {r[1]} | {r[2]} | {r[3]:.3f} | {r[4]:.3f} |" for r in rows]
    md += ["", "| bricks | stability LP, min-max with stress: wall (ms) | CPU (ms) | verdict only: wall (ms) | CPU (ms) |",
           "|---:|---:|---:|---:|---:|"]
    md += [f"| {n} | {t * 1000:.2f} | {c * 1000:.2f} | {tv * 1000:.2f} | {cv * 1000:.2f} |"
           for n, t, c, tv, cv in stab_rows]
    return "\n".join(md) + "\n", metrics


PLAN_CLI_TARGET_S = 0.5  # the castle's plan command may take this much longer than a one-brick design's
ONE_BRICK_YAML = "name: one_brick\nbricks:\n  - {id: b1, type: duplo_2x2, pos: [0, 0, 0], color: yellow}\n"


def _run_timed(cmd: list[str], env: dict[str, str], cwd: str) -> tuple[float, float]:
    """(wall, CPU of the child) seconds of one command; raises RuntimeError naming it when it fails."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    proc = subprocess.run(cmd, env=env, cwd=cwd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if proc.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd)} exited {proc.returncode}: {proc.stderr.strip()[-300:]}")
    return wall, (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


def plan_cli_benchmark(repeats: int = 7, design: Path | None = None, baseline_tree: Path | None = None,
                       progress: Callable | None = None) -> tuple[str, dict[str, float]]:
    """Median time of ``brickcraft plan DESIGN --out DIR`` (default: the castle) against the same command on a
    one-brick design, as subprocesses, interleaved, after one warm-up round; returns (markdown, metrics).

    Args:
        repeats: timed rounds (each runs every command once).
        design: the design to time (default designs/castle.yaml).
        baseline_tree: a folder holding another version's ``brickcraft`` package, timed in the same rounds
            (its commands run with ``PYTHONPATH`` set to it).
    """
    design = Path(design or REPO_ROOT / "designs" / "castle.yaml").resolve()
    wrap = progress or (lambda it, **kw: it)
    variants = [("current", None)] + ([("baseline", Path(baseline_tree).resolve())] if baseline_tree else [])
    times: dict[tuple[str, str], list[tuple[float, float]]] = {}
    with tempfile.TemporaryDirectory(prefix="bench_plan_cli_") as tmp:
        one = Path(tmp) / "one_brick.yaml"
        one.write_text(ONE_BRICK_YAML)
        for r in wrap(range(repeats + 1), desc="plan command"):
            for label, tree in variants:
                env = dict(os.environ)
                if tree is not None:
                    env["PYTHONPATH"] = os.pathsep.join([str(tree)] + [p for p in [env.get("PYTHONPATH")] if p])
                for name, path in (("design", design), ("one_brick", one)):
                    out = Path(tmp) / f"out_{label}_{name}"
                    t = _run_timed([sys.executable, "-m", "brickcraft.cli", "plan", str(path), "--out", str(out)],
                                   env, tmp)
                    if r:  # round 0 warms the file cache
                        times.setdefault((label, name), []).append(t)
    md = [f"`brickcraft plan DESIGN --out DIR`, median of {repeats} interleaved runs (pictures included); target: "
          f"{design.stem} at most {PLAN_CLI_TARGET_S:.1f} s above a one-brick design", "",
          f"| version | {design.stem}: wall (s) | CPU (s) | one brick: wall (s) | CPU (s) | difference, wall (s) "
          "| CPU (s) | within target |", "|---|---:|---:|---:|---:|---:|---:|---|"]
    metrics: dict[str, float] = {}
    for label, _ in variants:
        d = [statistics.median(x) for x in zip(*times[(label, "design")])]
        o = [statistics.median(x) for x in zip(*times[(label, "one_brick")])]
        diff, diff_cpu = d[0] - o[0], d[1] - o[1]
        ok = diff <= PLAN_CLI_TARGET_S
        md.append(f"| {label} | {d[0]:.3f} | {d[1]:.3f} | {o[0]:.3f} | {o[1]:.3f} | {diff:.3f} | {diff_cpu:.3f} | "
                  f"{'yes' if ok else 'no'} |")
        key = "" if label == "current" else "baseline_"
        metrics.update({f"{key}plan_cli_s_{design.stem}": d[0], f"{key}plan_cli_s_one_brick": o[0],
                        f"{key}plan_cli_diff_s": diff, f"{key}plan_cli_diff_cpu_s": diff_cpu,
                        f"{key}plan_cli_within_target": float(ok)})
    return "\n".join(md) + "\n", metrics


SOLVER_VARIANTS: dict[str, dict[str, Any]] = {
    "dual simplex, no presolve (default)": {},
    "dual simplex, presolve": {"presolve": "on"},
    "primal simplex, no presolve": {"simplex_strategy": 4},
    "interior point, no presolve": {"solver": "ipm"},
    "dual simplex, no presolve, no scaling": {"simplex_scale_strategy": 0},
}


def solver_variants(sizes: Sequence[int] = (20, 100, 200), repeats: int = 40, seed: int = 0) -> str:
    """Markdown table: stability-LP time (wall / CPU, ms) per HiGHS setting on random walls of ``sizes``."""
    from brickcraft.reasoning.lp_solve import highs_settings

    cfg = PlannerConfig(skills="general", camera_anchor="baseplate")
    walls = {n: random_structure(n, seed + n, cfg) for n in sizes}
    head = " | ".join(f"{n}: min-max | {n}: verdict" for n in sizes)
    md = [f"| HiGHS setting (ms wall / CPU) | {head} |", "|---|" + "---:|" * (2 * len(sizes))]
    for name, kw in SOLVER_VARIANTS.items():
        cells = []
        with highs_settings(**kw):
            for s in walls.values():
                for vo in (False, True):
                    t, c = _median_time(lambda: analyze_stability(_fresh(s), verdict_only=vo), repeats)
                    cells.append(f"{t * 1000:.2f} / {c * 1000:.2f}")
        md.append(f"| {name} | " + " | ".join(cells) + " |")
    return "\n".join(md) + "\n"


def main(argv: list[str] | None = None) -> int:
    """CLI: print the benchmark tables (and write them with ``--out FILE``)."""
    p = argparse.ArgumentParser(prog="python -m brickcraft.reasoning.bench")
    p.add_argument("--sizes", type=int, nargs="*", default=[25, 50, 100, 200])
    p.add_argument("--stability-sizes", type=int, nargs="*", default=[10, 20, 50, 100, 200])
    p.add_argument("--repeats", type=int, default=3)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--out", default=None)
    p.add_argument("--baseline", default=None, help="another stability.py to time beside the current one")
    p.add_argument("--solver-variants", action="store_true",
                   help="only compare HiGHS settings on the stability LP (sizes from --stability-sizes)")
    p.add_argument("--plan-cli", action="store_true",
                   help="only time the brickcraft plan command: the castle against a one-brick design")
    p.add_argument("--plan-cli-baseline", default=None,
                   help="with --plan-cli: a folder with another version's brickcraft package to time beside")
    a = p.parse_args(argv)
    if a.plan_cli:
        md, _ = plan_cli_benchmark(max(a.repeats, 5), baseline_tree=a.plan_cli_baseline)
        print(md)
        if a.out:
            from brickcraft.atomic import atomic_write_text

            atomic_write_text(Path(a.out), md)
        return 0
    if a.solver_variants:
        print(solver_variants(a.stability_sizes, max(a.repeats, 5) * 8, a.seed))
        return 0
    md, _ = run_benchmark(a.sizes, a.stability_sizes, a.repeats, a.seed, baseline=a.baseline)
    print(md)
    if a.out:
        from brickcraft.atomic import atomic_write_text

        atomic_write_text(Path(a.out), md)
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
