"""Measurements of execution by pixels (docs/pixels.md).

``python -m brickcraft.evaluation.pixels post --n 200``: false-accept / false-reject of the visual
post-condition for each ``post_warp`` (step / after / either) on the randomized steps of
``perception.evaluate.eval_verification`` (same seed, same scenes).

``python -m brickcraft.evaluation.pixels episodes --designs castle --seeds 6 --pipeline pixel``: whole
plans with the scripted expert in the same seeded trial worlds as ``sim.execute_plan`` (seed k = trial k), the
perception pipeline in the loop; completion per design and the in-loop grounding / verification counts against
the simulator's ground truth.

``python -m brickcraft.evaluation.pixels summarize DIR``: the same table from a ``brickcraft run -m`` sweep
folder (every ``*/metrics.json`` below it).
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np

from brickcraft.perception.pipeline import POST_WARPS, PerceptionPipeline, visual_postcondition
from brickcraft.perception.stages import oracle_config, perception_config  # phases resolved from the registry


def eval_post_warps(segmenter: str = "unet", n: int = 200, seed: int = 7, checkpoint: str = "",
                    fill_holes_px: int = 0, added_ious: tuple[float, ...] = (),
                    rank_margins: tuple[float, ...] = (), overturn_fracs: tuple[float, ...] = ()) -> dict:
    """Post-condition false-accept / false-reject per ``post_warp`` over ``n`` randomized steps.

    The scenes are drawn exactly as in :func:`brickcraft.perception.evaluate.eval_verification` (same rng calls),
    so ``step`` reproduces that function's post-condition numbers. ``checkpoint``: U-Net weights (a path or a
    name in ``weights/``); ``fill_holes_px``: :func:`fill_structure_holes` on the masks (0: off, as the raw
    segmenter); ``added_ious``: also report these ``added_iou`` thresholds (keys ``<warp>@<threshold>``).
    Each warp is reported with the default ranking check (key ``<warp>``, ``post_rank`` on) and without it
    (``<warp>/norank``, the rule before); ``rank_margins``: also these ``post_rank_margin`` values
    (``<warp>/rank<margin>``). The default rule ranks by depth where the silhouette cannot see the added brick
    (``post_depth: fallback``); ``<warp>/nodepth`` is the rule without depth; ``overturn_fracs``: also these
    ``depth_overturn_max_frac`` values (``<warp>/overturn<frac>``).
    """
    import dataclasses

    from brickcraft.paths import resolve_weights
    from brickcraft.perception.segmentation import fill_structure_holes
    from brickcraft.perception.evaluate import make_segmenter, verification_cases
    from brickcraft.perception.render import ReferenceRenderer
    from brickcraft.perception.scenes import SceneGenerator
    from brickcraft.perception.verification import VerifyConfig, check_precondition

    seg0 = make_segmenter(segmenter, str(resolve_weights(checkpoint, "perception")) if checkpoint else None)

    def seg(sc):
        return fill_structure_holes(seg0(sc), fill_holes_px)

    cfg = VerifyConfig()
    variants = {w: (w, cfg) for w in POST_WARPS}
    for w in POST_WARPS:
        variants[f"{w}/norank"] = (w, dataclasses.replace(cfg, post_rank=False))
    for m in rank_margins:
        for w in POST_WARPS:
            variants[f"{w}/rank{m:g}"] = (w, dataclasses.replace(cfg, post_rank_margin=float(m)))
    for w in POST_WARPS:
        variants[f"{w}/nodepth"] = (w, dataclasses.replace(cfg, post_depth="off"))
    for f in overturn_fracs:
        for w in POST_WARPS:
            variants[f"{w}/overturn{f:g}"] = (w, dataclasses.replace(cfg, depth_overturn_max_frac=float(f)))
    for a in added_ious:
        for w in POST_WARPS:
            variants[f"{w}@{a:g}"] = (w, dataclasses.replace(cfg, added_iou=float(a)))
    rng = np.random.default_rng(seed)
    counts = {w: {"fa": 0, "fr": 0, "right": 0, "wrong": 0} for w in variants}
    by_kind: dict[str, dict[str, list[int]]] = {w: {} for w in variants}
    with SceneGenerator() as gen, ReferenceRenderer() as rr:
        for case in verification_cases(rng, gen, rr, n):
            _, g = check_precondition(case.reference, seg(case.before), None, cfg)
            m1 = seg(case.after)
            for w, (warp, vcfg) in variants.items():
                ok = visual_postcondition(case.reference, m1, g, vcfg, warp, depth_m=case.after.depth_m).ok
                c = counts[w]
                by_kind[w].setdefault(case.kind, []).append(int(ok))
                c["right" if case.right else "wrong"] += 1
                c["fr" if case.right else "fa"] += int((not ok) if case.right else ok)
    out = {"segmenter": segmenter, "n": n, "seed": seed, "checkpoint": checkpoint or "unet_seg.pt",
           "fill_holes_px": fill_holes_px}
    for w, c in counts.items():
        out[w] = {"false_accept": c["fa"] / max(1, c["wrong"]), "false_reject": c["fr"] / max(1, c["right"]),
                  "n_right": c["right"], "n_wrong": c["wrong"],
                  "accept_by_kind": {k: float(np.mean(v)) for k, v in sorted(by_kind[w].items())}}
    return out


def run_episodes(designs: list[str], seeds: int, pipeline: str = "pixel", first_seed: int = 0) -> dict:
    """Execute each design's plan under trial seeds ``first_seed..first_seed+seeds-1`` with perception in the loop.

    ``pipeline``: ``pixel`` (unet / ecc / reseg / dim / visual), ``oracle`` (simulator-state options) or
    ``none`` (no perception object: the plain simulator-state runner).
    """
    from brickcraft.bricks.io import load_design
    from brickcraft.reasoning.planner import plan_assembly
    from brickcraft.execution.jobs import EpisodeJob, SimConfig, run_job, trial_config, world_config
    from brickcraft.execution.step import ExecConfig

    sc = SimConfig()
    rows, totals = [], {}
    for d in designs:
        plan = plan_assembly(load_design(f"designs/{d}.yaml"))
        for seed in range(first_seed, first_seed + seeds):
            job = EpisodeJob(plan, seed, world_config(sc), trial_config(sc),
                             exec=ExecConfig(max_cycles=sc.max_cycles, retries=sc.retries))
            pp = None if pipeline == "none" else PerceptionPipeline(
                oracle_config() if pipeline == "oracle" else perception_config())
            t0 = time.perf_counter()
            try:
                ep = run_job(job, perception=pp)
            finally:
                if pp is not None:
                    pp.close()
            m = pp.metrics() if pp is not None else {}
            rows.append({"design": d, "seed": seed, "completion": ep.completion_rate, "retries": ep.retries,
                         "failures": {k: v for k, v in ep.failures.items() if v}, "wall_s": time.perf_counter() - t0,
                         **{k.split("/", 1)[1]: v for k, v in m.items()}})
            for k, v in (pp.stats.items() if pp is not None else ()):
                totals[k] = totals.get(k, 0) + v
            print(json.dumps(rows[-1]), flush=True)
    return {"pipeline": pipeline, "rows": rows, "totals": totals, "by_design": _by_design(rows)}


def _by_design(rows: list[dict]) -> dict:
    out: dict[str, dict] = {}
    for d in dict.fromkeys(r["design"] for r in rows):
        rs = [r for r in rows if r["design"] == d]
        out[d] = {"completion_mean": float(np.mean([r["completion"] for r in rs])),
                  "per_seed": [round(r["completion"], 3) for r in rs],
                  "retries": int(sum(r["retries"] for r in rs)), "episodes": len(rs)}
    return out


def summarize(sweep_dir: str | Path) -> dict:
    """Completion and perception counts from the ``metrics.json`` files of a ``brickcraft run -m`` sweep."""
    files = sorted(Path(sweep_dir).glob("*/metrics.json"))
    if not files:
        raise FileNotFoundError(f"no */metrics.json under {sweep_dir}")
    ms = [json.loads(f.read_text()) for f in files]
    keys = ("groundings", "grounded_rate", "pre_fail", "post_checks", "post_reject", "post_false_reject",
            "post_false_accept", "post_truth_fail", "track_ms")
    per = {k: [m.get(f"perception/{k}") for m in ms] for k in keys}
    return {"runs": len(ms), "completion_mean": float(np.mean([m["completion_rate"] for m in ms])),
            "per_run": [m["completion_rate"] for m in ms], "retries": sum(m.get("retries", 0) for m in ms),
            "perception": {k: (sum(v) if k not in ("grounded_rate", "track_ms") else float(np.mean(v)))
                           for k, v in per.items() if all(x is not None for x in v)}}


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(prog="python -m brickcraft.evaluation.pixels")
    sub = ap.add_subparsers(dest="what", required=True)
    p = sub.add_parser("post")
    p.add_argument("--segmenter", default="unet")
    p.add_argument("--n", type=int, default=200)
    p.add_argument("--seed", type=int, default=7)
    p.add_argument("--checkpoint", default="", help="U-Net weights (path or name in weights/; default unet_seg.pt)")
    p.add_argument("--fill-holes", type=int, default=0, help="fill structure holes up to this many px (0: off)")
    p.add_argument("--added-iou", type=float, nargs="*", default=[], help="extra added_iou thresholds to report")
    p.add_argument("--rank-margins", type=float, nargs="*", default=[], help="extra post_rank_margin values to report")
    p.add_argument("--overturn", type=float, nargs="*", default=[],
                   help="extra depth_overturn_max_frac values to report")
    e = sub.add_parser("episodes")
    e.add_argument("--designs", nargs="+", default=["castle"])
    e.add_argument("--seeds", type=int, default=6)
    e.add_argument("--first-seed", type=int, default=0)
    e.add_argument("--pipeline", choices=("pixel", "oracle", "none"), default="pixel")
    s = sub.add_parser("summarize")
    s.add_argument("dir")
    ap.add_argument("--out", default="")
    a = ap.parse_args(argv)
    if a.what == "post":
        rep = eval_post_warps(a.segmenter, a.n, a.seed, a.checkpoint, a.fill_holes, tuple(a.added_iou),
                              tuple(a.rank_margins), tuple(a.overturn))
    elif a.what == "episodes":
        rep = run_episodes(a.designs, a.seeds, a.pipeline, a.first_seed)
        rep = {k: v for k, v in rep.items() if k != "rows"}
    else:
        rep = summarize(a.dir)
    text = json.dumps(rep, indent=1)
    print(text)
    if a.out:
        Path(a.out).write_text(text)


if __name__ == "__main__":
    main()
