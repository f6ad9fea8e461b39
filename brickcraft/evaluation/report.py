"""Evaluation reports: per-skill / per-design tables (markdown) and bar charts (PNG, matplotlib Agg)."""

from __future__ import annotations

from collections import defaultdict
from pathlib import Path
from typing import Sequence

import numpy as np

from brickcraft.execution.failures import FAILURE_CLASSES
from brickcraft.evaluation.completion import visual_check_metrics
from brickcraft.viz.figures import save_figure

SKILL_ORDER = ("stack", "stack_offset", "beside")


def _skills(metrics: dict) -> list[str]:
    found = {k.split("/")[1] for k in metrics if k.startswith("success_rate/") and k.count("/") == 2}
    return [s for s in SKILL_ORDER if s in found] + sorted(found - set(SKILL_ORDER))


def _titled(title: str, policy: str) -> str:
    return f"{title} — policy: {policy}" if policy else title


def skill_report_markdown(metrics: dict, trials: Sequence = (), policy: str = "") -> str:
    """A markdown report of single-step skill trials: success per skill and split, failures, failed trials.

    ``policy`` (e.g. ``scripted``, ``diffusion (policy.pt, overlay dim)``) is appended to the title.
    """
    lines = ["# " + _titled("Single-step skill trials", policy), "", f"{metrics.get('trials', 0)} trials, overall success "
             f"{metrics.get('success_rate', 0.0) * 100:.1f} %", "", "| skill | seen | unseen | all |", "|---|---|---|---|"]
    for s in _skills(metrics):
        cell = lambda k: f"{metrics[k] * 100:.1f} %" if k in metrics else "-"  # noqa: E731
        lines.append(f"| {s} | {cell(f'success_rate/{s}/seen')} | {cell(f'success_rate/{s}/unseen')} | "
                     f"{cell(f'success_rate/{s}')} |")
    fails = {k.split("/", 1)[1]: v for k, v in metrics.items() if k.startswith("failures/") and v}
    lines += ["", "Failures by class: " + (", ".join(f"{k} {v}" for k, v in sorted(fails.items())) or "none")]
    bad = [t for t in trials if not t.success]
    if bad:
        lines += ["", "| failed trial | seed | class |", "|---|---|---|"]
        lines += [f"| {t.name} | {t.seed} | {t.failure} |" for t in bad]
    return "\n".join(lines) + "\n"


def plot_skill_bars(metrics: dict, path: Path, title: str = "Single-step success") -> Path:
    """Bar chart like the paper's figure: per skill, seen vs unseen success rate (percent)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    skills = _skills(metrics)
    x = np.arange(len(skills))
    fig, ax = plt.subplots(figsize=(1.8 + 1.6 * len(skills), 3.2))
    for k, (split, color) in enumerate((("seen", "#4c72b0"), ("unseen", "#dd8452"))):
        vals = [metrics.get(f"success_rate/{s}/{split}", np.nan) * 100 for s in skills]
        bars = ax.bar(x + (k - 0.5) * 0.38, vals, 0.36, label=split, color=color)
        for b, v in zip(bars, vals):
            if np.isfinite(v):
                ax.text(b.get_x() + b.get_width() / 2, v + 1, f"{v:.0f}", ha="center", va="bottom", fontsize=8)
    ax.set_xticks(x, skills)
    ax.set_ylim(0, 122)
    ax.set_yticks(range(0, 101, 20))
    ax.set_ylabel("success rate (%)")
    ax.set_title(title)
    ax.legend(loc="upper center", ncol=2, fontsize=8, frameon=False)
    return save_figure(fig, path, dpi=120, bbox_inches="tight")


def completion_by_design(episodes: Sequence) -> dict[str, float]:
    """Flat metrics over EpisodeResults grouped by design: ``completion_rate/<design>`` (mean),
    ``completion_rate_std/<design>`` (population std), ``episodes/<design>``, plus the overall mean, the episode
    count and ``failures/<class>`` totals."""
    groups: dict[str, list[float]] = defaultdict(list)
    fails = {k: 0 for k in FAILURE_CLASSES}
    for e in episodes:
        groups[e.design or "design"].append(float(e.completion_rate))
        for k, v in e.failures.items():
            fails[k] = fails.get(k, 0) + int(v)
    out: dict[str, float] = {"completion_rate": float(np.mean([e.completion_rate for e in episodes]))
                             if episodes else 0.0, "episodes": len(episodes),
                             "retries": int(sum(e.retries for e in episodes)),
                             "privileged": int(any(getattr(e, "privileged", 0) for e in episodes))}
    for d, v in groups.items():
        out[f"completion_rate/{d}"] = float(np.mean(v))
        out[f"completion_rate_std/{d}"] = float(np.std(v))
        out[f"episodes/{d}"] = len(v)
    out.update({f"failures/{k}": v for k, v in fails.items()})
    # the visual post-condition against ground truth, where pixels decided the retries
    out.update(visual_check_metrics(c for e in episodes for r in e.steps for c in getattr(r, "checks", ())))
    # the picks (issue 16): attempts, successes, failures by class, localization time, whether one was privileged
    from brickcraft.execution.episode import pick_metrics

    parts = {n for e in episodes for n in getattr(e, "privileged_parts", ())}
    out.update(pick_metrics([p for e in episodes for r in e.steps for p in getattr(r, "picks", ())], parts))
    return out


def _designs(metrics: dict) -> list[str]:
    return [k.split("/", 1)[1] for k in metrics if k.startswith("completion_rate/")]


def completion_report_markdown(metrics: dict, episodes: Sequence = (), policy: str = "") -> str:
    """Markdown table: completion mean +- std per design, per-seed values, failures by class (``policy`` in the
    title)."""
    per: dict[str, list[str]] = defaultdict(list)
    for e in episodes:
        per[e.design or "design"].append(f"{e.completion_rate:.2f}")
    lines = ["# " + _titled("Long-horizon completion", policy), "", "| design | completion (mean +- std) | episodes | per seed |",
             "|---|---|---|---|"]
    for d in _designs(metrics):
        lines.append(f"| {d} | {metrics[f'completion_rate/{d}'] * 100:.1f} +- "
                     f"{metrics[f'completion_rate_std/{d}'] * 100:.1f} % | {metrics[f'episodes/{d}']} | "
                     f"{', '.join(per.get(d, []))} |")
    fails = {k.split("/", 1)[1]: v for k, v in metrics.items() if k.startswith("failures/") and v}
    lines += ["", f"Overall {metrics.get('completion_rate', 0.0) * 100:.1f} % over {metrics.get('episodes', 0)} "
              f"episodes; failures by class: " + (", ".join(f"{k} {v}" for k, v in sorted(fails.items())) or "none")]
    if metrics.get("visual/checks"):
        fa, fr = metrics.get("visual/false_accept_rate"), metrics.get("visual/false_reject_rate")
        lines += ["", f"Visual post-condition (decided the retries; judged by ground truth): "
                  f"{metrics['visual/checks']} checks, false accepts {metrics['visual/false_accepts']} of "
                  f"{metrics['visual/truth_failed']} failed attempts"
                  + (f" ({fa * 100:.1f} %)" if fa is not None else "")
                  + f", false rejects {metrics['visual/false_rejects']} of {metrics['visual/truth_ok']} placed"
                  + (f" ({fr * 100:.1f} %)" if fr is not None else "")]
    return "\n".join(lines) + "\n"


def plot_completion_bars(metrics: dict, path: Path, title: str = "Long-horizon completion") -> Path:
    """Bar chart: mean completion per design with std error bars (percent)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    designs = _designs(metrics)
    means = [metrics[f"completion_rate/{d}"] * 100 for d in designs]
    stds = [metrics[f"completion_rate_std/{d}"] * 100 for d in designs]
    fig, ax = plt.subplots(figsize=(1.8 + 1.2 * len(designs), 3.2))
    ax.bar(np.arange(len(designs)), means, 0.6, yerr=stds, capsize=4, color="#55a868")
    ax.set_xticks(np.arange(len(designs)), designs)
    ax.set_ylim(0, 110)
    ax.set_ylabel("completion rate (%)")
    ax.set_title(title)
    return save_figure(fig, path, dpi=120, bbox_inches="tight")
