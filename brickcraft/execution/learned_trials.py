"""Single-step skill trials with the learned policy (a small plumbing check, not the paper's evaluation).

The trials use the demonstration setup (as ``brickcraft.data.collect`` records it: same world/trial randomization,
base structure built, the target held at the ``start``: a staging pose drawn from the trial seed by default, or
``held`` above the target, the old privileged start), with trial seeds drawn from ``seed`` so they differ from the collected
ones, and run through the one job runner (:func:`brickcraft.execution.jobs.run_job`). Run::

    python -m brickcraft.execution.learned_trials --checkpoint outputs/train_small/policy.pt --split seen --per-case 1
"""

from __future__ import annotations

import argparse
import json
import time
from dataclasses import asdict
from typing import Any, Callable

from brickcraft.execution.cases import seen_cases, trial_seed
from brickcraft.execution.jobs import SkillTrialJob, run_job
from brickcraft.execution.step import ExecConfig
from brickcraft.sim.trial import TrialConfig
from brickcraft.sim.config import WorldConfig
from brickcraft.skills.learned import LearnedConfig, LearnedPolicy, load_learned_policy, set_config_key


def run_learned_trials(make_policy: Callable[[], LearnedPolicy], eval_dir: str = "designs/eval",
                       split: str = "seen", skills: list[str] | None = None, per_case: int = 1, seed: int = 1000,
                       image_size: int = 96, max_cycles: int = 200, limit: int = 0,
                       spread: int = 0, start: str = "staging") -> list[dict[str, Any]]:
    """One row per trial: case, skill, split, seed, success, failure, cycles, chunks, wall_s.

    ``spread`` > 0 keeps that many cases, evenly spaced over the split's list (which is ordered by skill), so a
    short run still covers every skill; ``limit`` stops after that many trials.
    """
    world_cfg = WorldConfig(workspace_size=image_size, wrist_size=image_size)
    exec_cfg = ExecConfig(retries=0, max_cycles=max_cycles)
    cases = seen_cases(eval_dir, skills, split)
    if 0 < spread < len(cases):
        cases = [cases[int(j * len(cases) / spread)] for j in range(spread)]
    rows = []
    for i, (case, _file) in enumerate(cases):
        for k in range(per_case):
            if limit and len(rows) >= limit:
                return rows
            job = SkillTrialJob(case, trial_seed(seed, i, k), world_cfg, TrialConfig(), exec=exec_cfg, start=start)
            policy = make_policy()
            t0 = time.perf_counter()
            r = run_job(job, policy)
            rows.append({"case": case.name, "skill": case.skill, "split": case.split, "seed": job.seed,
                         "success": bool(r.success), "failure": r.failure, "cycles": int(r.cycles),
                         "chunks": policy.chunks, "wall_s": round(time.perf_counter() - t0, 2),
                         "start": r.start, "start_to_target_xy_m": r.start_to_target_xy_m})
    return rows


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--checkpoint", required=True)
    ap.add_argument("--preset", default=LearnedConfig.preset)
    ap.add_argument("--overlay", default="dim")
    ap.add_argument("--approach", default=LearnedConfig.approach, choices=["staging", "coarse", "look"],
                    help="look: behind the look approach (the committed design); staging: the network from the start")
    ap.add_argument("--split", default="seen")
    ap.add_argument("--skills", nargs="*", default=None)
    ap.add_argument("--per-case", type=int, default=1)
    ap.add_argument("--limit", type=int, default=0, help="stop after this many trials (0 = all)")
    ap.add_argument("--seed", type=int, default=1000)
    ap.add_argument("--start", default="staging", choices=["staging", "held"],
                    help="staging: a pose drawn from the trial seed (issue 15); held: above the target (privileged)")
    ap.add_argument("--out", default="", help="write the rows and a summary as JSON here")
    ap.add_argument("--set", nargs="*", default=[], metavar="KEY=VALUE",
                    help="LearnedConfig overrides by dotted key, e.g. sampler.execute_steps=4 "
                         "rules.force_guard.enabled=false")
    a = ap.parse_args(argv)
    cfg = LearnedConfig(checkpoint=a.checkpoint, preset=a.preset, overlay=a.overlay, approach=a.approach)
    for item in a.set:
        import yaml

        key, sep, value = item.partition("=")
        if not sep:
            ap.error(f"--set {item!r}: expected KEY=VALUE")
        try:
            set_config_key(cfg, key, yaml.safe_load(value))
        except (KeyError, ValueError) as exc:
            ap.error(f"--set {item!r}: {exc}")
    load_learned_policy(cfg)  # fail fast on a bad checkpoint
    rows = run_learned_trials(lambda: load_learned_policy(LearnedConfig(**asdict(cfg))), split=a.split,
                              skills=a.skills, per_case=a.per_case, seed=a.seed, limit=a.limit, start=a.start)
    n = len(rows)
    ok = sum(r["success"] for r in rows)
    fails: dict[str, int] = {}
    for r in rows:
        if r["failure"]:
            fails[r["failure"]] = fails.get(r["failure"], 0) + 1
    summary = {"trials": n, "success": ok, "success_rate": ok / n if n else 0.0, "failures": fails}
    for r in rows:
        print(json.dumps(r))
    print(json.dumps(summary))
    if a.out:
        from pathlib import Path

        Path(a.out).write_text(json.dumps({"summary": summary, "rows": rows}, indent=1))


if __name__ == "__main__":
    main()
