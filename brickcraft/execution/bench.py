"""Simulator speed benchmark: control cycles per second with both cameras vs rendering alone vs physics alone,
for the stock (``full``) and the light (``low``) visual detail side by side in one run.

    python -m brickcraft.execution.bench [--size 96] [--repeats 3] [--workers 1 2] [--design designs/pyramid.yaml]

Each measurement runs the scripted expert on a design (pick -> place per step) in a seeded trial world:
  * ``both_cameras``: every control cycle also renders the workspace and wrist views (a visuomotor policy's load);
  * ``physics_only``: the same episode, no rendering;
  * ``render``: the render calls of the ``both_cameras`` run, timed one by one inside that same run.
Real-time factor = simulated seconds / wall seconds (10 control cycles = 1 simulated second). Each figure is the
median over ``--repeats`` episodes (variants interleaved, so machine load hits them alike); CPU seconds
(``time.process_time``) are reported next to wall seconds. With ``--workers N`` N episodes run in N processes at
once (light detail) and the aggregate rate is reported.
"""

from __future__ import annotations

import argparse
import json
import time
from concurrent.futures import ProcessPoolExecutor
from dataclasses import replace
from statistics import median

from brickcraft.atomic import atomic_write_text
from brickcraft.sim.config import WorldConfig

VARIANTS = ("full", "low")


def _plan(design: str):
    from brickcraft.bricks.io import load_design
    from brickcraft.reasoning.planner import plan_assembly

    return plan_assembly(load_design(design))


def run_once(args: tuple) -> dict:
    """One episode: (design, image size, seed, render both views every cycle[, visual detail]) -> timing dict.

    With rendering, every control cycle (pick and assembly alike) renders the workspace and wrist views; each
    render call is timed (wall and CPU) inside the same run, so the overhead beyond rendering is measured.
    """
    from brickcraft.execution.jobs import EpisodeJob, trial_world
    from brickcraft.skills.scripted import ScriptedExpert

    design, size, seed, render = args[:4]
    detail = args[4] if len(args) > 4 else "low"
    cfg = replace(WorldConfig(), workspace_size=size, wrist_size=size, visual_detail=detail)
    job = EpisodeJob(_plan(design), seed, cfg)
    frames_wall: list[float] = []
    frames_cpu: list[float] = []
    with trial_world(job) as world:
        if render:
            step = world.step

            def step_and_render(action):
                step(action)
                for view in ("workspace", "wrist"):
                    t, c = time.perf_counter(), time.process_time()
                    world.render(view)
                    frames_wall.append(time.perf_counter() - t)
                    frames_cpu.append(time.process_time() - c)

            world.step = step_and_render  # the benchmark's camera-consuming loop
        t0, c0 = time.perf_counter(), time.process_time()
        ep = job.run_in(world, ScriptedExpert(job.scripted, seed))
        wall, cpu = time.perf_counter() - t0, time.process_time() - c0
        cycles = world.t // world.cfg.substeps
        return {"cycles": cycles, "wall_s": wall, "cpu_s": cpu, "sim_s": world.t * world.cfg.time_step_s,
                "render_s": sum(frames_wall), "render_cpu_s": sum(frames_cpu), "frames": len(frames_wall),
                "frame_ms_median": median(frames_wall) * 1000 if frames_wall else 0.0,
                "frame_cpu_ms_median": median(frames_cpu) * 1000 if frames_cpu else 0.0,
                "completion_rate": ep.completion_rate}


def _summary(runs: list[dict]) -> dict:
    """Median figures over repeated episodes of one variant."""
    m = lambda key: median(r[key] for r in runs)  # noqa: E731
    out = {"cycles_per_s": median(r["cycles"] / r["wall_s"] for r in runs),
           "realtime_x": median(r["sim_s"] / r["wall_s"] for r in runs),
           "ms_per_cycle": median(r["wall_s"] / r["cycles"] * 1000 for r in runs),
           "cpu_ms_per_cycle": median(r["cpu_s"] / r["cycles"] * 1000 for r in runs),
           "realtime_x_cpu": median(r["sim_s"] / r["cpu_s"] for r in runs),
           "completion_rate": m("completion_rate")}
    if runs[0]["frames"]:
        out.update({"frame_ms": m("frame_ms_median"), "frame_cpu_ms": m("frame_cpu_ms_median"),
                    "overhead_beyond_rendering": median((r["wall_s"] - r["render_s"]) / r["wall_s"] for r in runs)})
    return out


def benchmark(design: str = "designs/pyramid.yaml", size: int = 96, seed: int = 0, repeats: int = 3,
              workers: tuple[int, ...] = (1,), variants: tuple[str, ...] = VARIANTS) -> dict:
    """Run the benchmark; returns ``{variant: {physics_only, both_cameras}, pool_N: ...}`` (medians)."""
    res: dict = {"design": design, "size": size, "repeats": repeats}
    raw: dict = {(v, r): [] for v in variants for r in (False, True)}
    for _ in range(repeats):
        for v in variants:  # interleaved: load drifts hit every variant alike
            for r in (False, True):
                raw[(v, r)].append(run_once((design, size, seed, r, v)))
    for v in variants:
        res[v] = {"physics_only": _summary(raw[(v, False)]), "both_cameras": _summary(raw[(v, True)])}
    for w in workers:
        if w <= 1:
            continue
        t0 = time.perf_counter()
        with ProcessPoolExecutor(w) as pool:
            outs = list(pool.map(run_once, [(design, size, seed + i, True, variants[-1]) for i in range(w)]))
        wall = time.perf_counter() - t0
        res[f"pool_{w}"] = {"cycles_per_s": sum(o["cycles"] for o in outs) / wall,
                            "realtime_x": sum(o["sim_s"] for o in outs) / wall, "detail": variants[-1]}
    return res


def table(res: dict) -> str:
    """Markdown table of a :func:`benchmark` result."""
    rows = ["| measure | " + " | ".join(f"`{v}` detail" for v in VARIANTS if v in res) + " |",
            "|---|" + "---|" * sum(v in res for v in VARIANTS)]

    def row(name, fn):
        rows.append(f"| {name} | " + " | ".join(fn(res[v]) for v in VARIANTS if v in res) + " |")

    row("physics + control only", lambda r: f"{r['physics_only']['cycles_per_s']:.1f} cycles/s "
                                            f"({r['physics_only']['realtime_x']:.1f}x real time)")
    row("both cameras every cycle (wall)", lambda r: f"{r['both_cameras']['cycles_per_s']:.1f} cycles/s = "
                                                     f"**{r['both_cameras']['realtime_x']:.2f}x** real time")
    row("both cameras every cycle (CPU)", lambda r: f"{r['both_cameras']['cpu_ms_per_cycle']:.1f} ms/cycle = "
                                                    f"{r['both_cameras']['realtime_x_cpu']:.2f}x real time")
    row("one frame, median wall / CPU", lambda r: f"{r['both_cameras']['frame_ms']:.1f} / "
                                                  f"{r['both_cameras']['frame_cpu_ms']:.1f} ms")
    row("overhead beyond rendering", lambda r: f"{r['both_cameras']['overhead_beyond_rendering'] * 100:.1f} %")
    for k, v in res.items():
        if k.startswith("pool_"):
            rows.append(f"| {k.split('_')[1]} processes, both cameras ({v['detail']}) | "
                        f"{v['cycles_per_s']:.1f} cycles/s aggregate = {v['realtime_x']:.2f}x real time |")
    return "\n".join(rows)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--design", default="designs/pyramid.yaml")
    ap.add_argument("--size", type=int, default=96)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--workers", type=int, nargs="*", default=[1])
    ap.add_argument("--json", default=None, help="also write the results here")
    a = ap.parse_args(argv)
    res = benchmark(a.design, a.size, a.seed, a.repeats, tuple(a.workers))
    print(json.dumps(res, indent=2))
    print(table(res))
    if a.json:
        atomic_write_text(a.json, json.dumps(res, indent=2))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
