"""Aggregate metrics of long-horizon episodes and single-step skill trials."""

from __future__ import annotations

from collections import defaultdict
from typing import Iterable, Sequence

import numpy as np

from brickcraft.execution.failures import FAILURE_CLASSES
from brickcraft.execution.staging import distance_summary


def episode_metrics(episodes: Sequence) -> dict[str, float]:
    """Flat metrics over EpisodeResults: mean completion, bricks, retries, failures by class."""
    if not episodes:
        return {"completion_rate": 0.0, "episodes": 0}
    out: dict[str, float] = {
        "completion_rate": float(np.mean([e.completion_rate for e in episodes])),
        "completion_rate_min": float(np.min([e.completion_rate for e in episodes])),
        "bricks_placed": float(np.mean([e.bricks_placed for e in episodes])),
        "bricks_total": float(np.mean([e.bricks_total for e in episodes])),
        "retries": int(sum(e.retries for e in episodes)),
        "episodes": len(episodes),
        "privileged": int(any(getattr(e, "privileged", 0) for e in episodes)),  # any privileged part ran
    }
    for k in FAILURE_CLASSES:
        out[f"failures/{k}"] = int(sum(e.failures.get(k, 0) for e in episodes))
    out.update(visual_check_metrics(c for e in episodes for r in e.steps for c in getattr(r, "checks", ())))
    return out


def visual_check_metrics(checks: Iterable[tuple[bool, bool]]) -> dict[str, float]:
    """False accept / false reject rates of the visual post-condition from ``(placed, accepted)`` pairs.

    ``visual/false_accept_rate``: accepted among the attempts ground truth says failed; ``visual/false_reject_rate``:
    rejected among those it says succeeded (NaN-free: a rate with no such attempt is left out). Empty dict when no
    visual check ran (ground truth decided the retries).
    """
    checks = [(bool(p), bool(a)) for p, a in checks]
    if not checks:
        return {}
    placed = [a for p, a in checks if p]
    failed = [a for p, a in checks if not p]
    out: dict[str, float] = {"visual/checks": len(checks), "visual/truth_ok": len(placed),
                             "visual/truth_failed": len(failed),
                             "visual/false_accepts": sum(failed), "visual/false_rejects": len(placed) - sum(placed)}
    if failed:
        out["visual/false_accept_rate"] = float(np.mean(failed))
    if placed:
        out["visual/false_reject_rate"] = 1.0 - float(np.mean(placed))
    return out


def skill_trial_metrics(trials: Iterable) -> dict[str, float]:
    """``success_rate``, ``success_rate/<skill>/<split>``, ``success_rate/<skill>``, ``trials``, failures."""
    trials = list(trials)
    groups: dict[str, list[bool]] = defaultdict(list)
    fails: dict[str, int] = {k: 0 for k in FAILURE_CLASSES}
    for t in trials:
        groups[f"success_rate/{t.skill}/{t.split}"].append(t.success)
        groups[f"success_rate/{t.skill}"].append(t.success)
        if t.failure:
            fails[t.failure] += 1
    out: dict[str, float] = {"success_rate": float(np.mean([t.success for t in trials])) if trials else 0.0,
                             "trials": len(trials),
                             "privileged": int(any(getattr(t, "privileged", 0) for t in trials))}
    out.update({k: float(np.mean(v)) for k, v in sorted(groups.items())})
    out.update({f"failures/{k}": v for k, v in fails.items()})
    # staging starts only: their recorded start-to-target x/y distance (median, max)
    out.update(distance_summary(d for t in trials if (d := getattr(t, "start_to_target_xy_m", None)) is not None))
    return out
