"""Measurements of the scripted expert: long-horizon completion and single-step skill success.

    python -m brickcraft.evaluation.measure episodes --designs pyramid stairs house castle --seeds 6 [--workers 2]
    python -m brickcraft.evaluation.measure skills --cases designs/eval --placements 5 [--workers 2]

Each episode / trial runs in a fresh seeded trial world (placement, camera jitter, light, distractors,
feeder noise); the scripted expert uses simulator state. Prints a table and writes JSON with ``--json``.
"""

from __future__ import annotations

import argparse
import json
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

from brickcraft.atomic import atomic_write_text
from brickcraft.evaluation.completion import skill_trial_metrics
from brickcraft.execution.jobs import EpisodeJob, SkillTrialJob, run_job
from brickcraft.sim.world import WorldConfig


def _map(fn, jobs, workers: int):
    if workers > 1:
        with ProcessPoolExecutor(workers) as pool:
            return list(pool.map(fn, jobs))
    return [fn(j) for j in jobs]


def _write(path: str | None, obj) -> None:
    if not path:
        return
    atomic_write_text(path, json.dumps(obj, indent=2, default=str))


def episodes(designs: list[str], seeds: int, workers: int, out: str | None, robot: str = "panda_long") -> dict:
    from brickcraft.bricks.io import load_design
    from brickcraft.reasoning.planner import plan_assembly

    res = {}
    for name in designs:
        path = name if name.endswith(".yaml") else f"designs/{name}.yaml"
        plan = plan_assembly(load_design(path))
        t0 = time.perf_counter()
        wc = WorldConfig(robot=robot)
        eps = _map(run_job, [EpisodeJob(plan, s, wc) for s in range(seeds)], workers)
        wall = time.perf_counter() - t0
        fails: dict[str, int] = {}
        for e in eps:
            for k, v in e.failures.items():
                fails[k] = fails.get(k, 0) + v
        res[Path(path).stem] = {
            "completion_rate": sum(e.completion_rate for e in eps) / len(eps),
            "per_seed": [round(e.completion_rate, 3) for e in eps],
            "retries": sum(e.retries for e in eps), "failures": {k: v for k, v in fails.items() if v},
            "episode_wall_s": [round(e.wall_s, 1) for e in eps], "wall_s": round(wall, 1),
            "details": [[(s.target_id, s.detail) for s in e.steps if s.detail] for e in eps],
        }
        r = res[Path(path).stem]
        print(f"{Path(path).stem:8s} completion {r['completion_rate'] * 100:5.1f} %  per seed {r['per_seed']}  "
              f"retries {r['retries']}  failures {r['failures']}  mean episode {sum(r['episode_wall_s']) / seeds:.1f} s",
              flush=True)
    _write(out, res)
    return res


def skills(cases_dir: str, placements: int, workers: int, out: str | None, robot: str = "panda_long") -> dict:
    from brickcraft.execution.cases import as_skill_case
    from brickcraft.reasoning.evalset import load_eval_case

    files = sorted(p for p in Path(cases_dir).glob("*.yaml") if p.name != "index.yaml")
    cases = [as_skill_case(load_eval_case(p)) for p in files]
    wc = WorldConfig(robot=robot)
    jobs = [SkillTrialJob(c, 1000 + i * 17 + k, wc) for i, c in enumerate(cases) for k in range(placements)]
    t0 = time.perf_counter()
    results = _map(run_job, jobs, workers)
    wall = time.perf_counter() - t0
    m = skill_trial_metrics(results)
    m["wall_s"] = round(wall, 1)
    m["failed"] = [(r.name, r.seed, r.failure) for r in results if not r.success]
    for k, v in m.items():
        if k.startswith("success_rate") or k == "trials":
            print(f"{k:32s} {v * 100:6.1f} %" if k != "trials" else f"{k:32s} {v}")
    print("failures:", {k: v for k, v in m.items() if k.startswith("failures/") and v}, "wall", m["wall_s"], "s")
    _write(out, m)
    return m


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = ap.add_subparsers(dest="cmd", required=True)
    e = sub.add_parser("episodes")
    e.add_argument("--designs", nargs="+", default=["pyramid", "stairs", "house", "castle"])
    e.add_argument("--seeds", type=int, default=6)
    s = sub.add_parser("skills")
    s.add_argument("--cases", default="designs/eval")
    s.add_argument("--placements", type=int, default=5)
    for p in (e, s):
        p.add_argument("--workers", type=int, default=1)
        p.add_argument("--json", default=None)
        p.add_argument("--robot", default="panda_long", help="panda_long (default) or panda")
    a = ap.parse_args(argv)
    if a.cmd == "episodes":
        episodes(a.designs, a.seeds, a.workers, a.json, a.robot)
    else:
        skills(a.cases, a.placements, a.workers, a.json, a.robot)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
