"""Simulator speed benchmark: control cycles per second with both cameras vs rendering alone vs physics alone.

    python -m brickcraft.sim.bench [--size 96] [--workers 1 2] [--design designs/pyramid.yaml]

Each measurement runs the scripted expert on a design (pick -> place per step) in a seeded trial world:
  * ``both_cameras``: every control cycle also renders the workspace and wrist views (a visuomotor policy's load);
  * ``physics_only``: the same episode, no rendering;
  * ``render_only``: the render calls of the ``both_cameras`` run, timed inside that same run.
Real-time factor = simulated seconds / wall seconds (10 control cycles = 1 simulated second).
With ``--workers N`` the episode runs in N processes at once and the aggregate rate is reported.
"""

from __future__ import annotations

import argparse
import json
import time
from concurrent.futures import ProcessPoolExecutor
from dataclasses import replace

from brickcraft.sim.world import WorldConfig


def _plan(design: str):
    from brickcraft.bricks.io import load_design
    from brickcraft.reasoning.planner import plan_assembly

    return plan_assembly(load_design(design))


def run_once(args: tuple[str, int, int, bool]) -> dict:
    """One episode: (design, image size, seed, render both views every cycle) -> timing dict.

    With rendering, every control cycle (pick and assembly alike) renders the workspace and wrist views; the
    render calls are timed inside the same run, so the overhead beyond rendering is measured, not estimated.
    """
    from brickcraft.sim.execute import ExecConfig, execute_plan
    from brickcraft.sim.trial import build_world, make_trial
    from brickcraft.skills.scripted import ScriptedExpert

    design, size, seed, render = args
    plan = _plan(design)
    world = build_world(make_trial(plan.structure, seed), replace(WorldConfig(), workspace_size=size, wrist_size=size))
    timing = {"render_s": 0.0, "frames": 0}
    if render:
        step = world.step

        def step_and_render(action):
            step(action)
            t = time.perf_counter()
            world.render("workspace")
            world.render("wrist")
            timing["render_s"] += time.perf_counter() - t
            timing["frames"] += 2

        world.step = step_and_render  # the benchmark's camera-consuming loop
    try:
        t0 = time.perf_counter()
        ep = execute_plan(world, plan, ScriptedExpert(seed=seed), ExecConfig(), seed)
        wall = time.perf_counter() - t0
        cycles = world.t // world.cfg.substeps
        return {"cycles": cycles, "wall_s": wall, "sim_s": world.t * world.cfg.time_step_s,
                "render_s": timing["render_s"], "frames": timing["frames"], "completion_rate": ep.completion_rate}
    finally:
        world.close()


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--design", default="designs/pyramid.yaml")
    ap.add_argument("--size", type=int, default=96)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--workers", type=int, nargs="*", default=[1])
    ap.add_argument("--json", default=None, help="also write the results here")
    a = ap.parse_args(argv)
    res: dict = {"design": a.design, "size": a.size}
    phys = run_once((a.design, a.size, a.seed, False))
    both = run_once((a.design, a.size, a.seed, True))
    res["physics_only"] = {"cycles_per_s": phys["cycles"] / phys["wall_s"], "realtime_x": phys["sim_s"] / phys["wall_s"],
                           "ms_per_cycle": phys["wall_s"] / phys["cycles"] * 1000}
    res["both_cameras"] = {"cycles_per_s": both["cycles"] / both["wall_s"], "realtime_x": both["sim_s"] / both["wall_s"],
                           "ms_per_cycle": both["wall_s"] / both["cycles"] * 1000}
    res["render_only"] = {"ms_per_frame": both["render_s"] / both["frames"] * 1000,
                          "ms_per_cycle_two_views": both["render_s"] / both["cycles"] * 1000,
                          "cycles_per_s_bound": both["cycles"] / both["render_s"]}
    res["overhead_beyond_rendering"] = (both["wall_s"] - both["render_s"]) / both["wall_s"]
    res["completion_rate"] = both["completion_rate"]
    for w in a.workers:
        if w <= 1:
            continue
        t0 = time.perf_counter()
        with ProcessPoolExecutor(w) as pool:
            outs = list(pool.map(run_once, [(a.design, a.size, a.seed + i, True) for i in range(w)]))
        wall = time.perf_counter() - t0
        res[f"pool_{w}"] = {"cycles_per_s": sum(o["cycles"] for o in outs) / wall,
                            "realtime_x": sum(o["sim_s"] for o in outs) / wall}
    print(json.dumps(res, indent=2))
    if a.json:
        import os

        tmp = a.json + ".tmp"
        with open(tmp, "w") as f:
            json.dump(res, f, indent=2)
        os.replace(tmp, a.json)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
