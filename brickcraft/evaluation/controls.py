"""The method beside its controls on the same single-step trials: rates, paired differences, standard errors.

Every control runs the very same trial specs (case, placement seed, start) as the method, so a trial's outcome
under the method and under a control form a pair. For each policy: its success rate ``p`` over ``n`` trials with
the binomial standard error ``sqrt(p (1 - p) / n)``; for each control: the method's rate minus the control's,
with the paired standard error ``std(d, ddof=1) / sqrt(n)`` of the per-trial differences ``d`` (ties count 0),
and, per skill, the same rates. :func:`controls_markdown` writes the table, :func:`plot_controls` the bars.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Sequence

import numpy as np


@dataclass(frozen=True)
class Rate:
    """A success rate with its binomial standard error (``n`` trials)."""

    p: float
    se: float
    n: int


def rate(successes: Sequence[bool]) -> Rate:
    """The success rate of ``successes`` and its binomial standard error."""
    s = np.asarray(list(successes), dtype=float)
    if s.size == 0:
        return Rate(float("nan"), float("nan"), 0)
    p = float(s.mean())
    return Rate(p, math.sqrt(p * (1.0 - p) / s.size), int(s.size))


def paired_difference(a: Sequence[bool], b: Sequence[bool]) -> Rate:
    """``rate(a) - rate(b)`` over paired trials, with the standard error of the mean per-trial difference."""
    x, y = np.asarray(list(a), dtype=float), np.asarray(list(b), dtype=float)
    if x.shape != y.shape:
        raise ValueError(f"controls: paired runs differ in length ({x.size} vs {y.size} trials)")
    d = x - y
    if d.size == 0:
        return Rate(float("nan"), float("nan"), 0)
    se = float(d.std(ddof=1) / math.sqrt(d.size)) if d.size > 1 else float("nan")
    return Rate(float(d.mean()), se, int(d.size))


def _key(t) -> tuple:
    return t.name, int(t.seed)


def _check_paired(runs: Sequence[Sequence]) -> None:
    """Every run holds the same trials (case name, seed) in the same order, or ValueError naming the first gap."""
    first = [_key(t) for t in runs[0]]
    for i, r in enumerate(runs[1:], start=1):
        keys = [_key(t) for t in r]
        if keys != first:
            extra = sorted(set(keys) ^ set(first))[:3]
            raise ValueError(f"controls: run {i} is not on the same trials as run 0 (differs at {extra or 'order'})")


def compare_controls(runs: Sequence[Sequence], labels: Sequence[str]) -> dict[str, float]:
    """Flat metrics: ``<label>/success_rate`` (+ ``_se``), ``<label>/success_rate/<skill>``, and for every run after
    the first (the method) ``<label>/diff`` and ``<label>/diff_se`` (method minus control, paired); also
    ``<label>/privileged`` and the trial count ``trials``."""
    if not runs or len(runs) != len(labels):
        raise ValueError(f"controls: {len(runs)} runs for {len(labels)} labels")
    if len(set(labels)) != len(labels):
        raise ValueError(f"controls: duplicate labels {sorted(labels)}")
    _check_paired(runs)
    method = [bool(t.success) for t in runs[0]]
    out: dict[str, float] = {"trials": len(method)}
    skills = sorted({t.skill for t in runs[0]})
    for label, r in zip(labels, runs):
        succ = [bool(t.success) for t in r]
        rt = rate(succ)
        out[f"{label}/success_rate"] = rt.p
        out[f"{label}/success_rate_se"] = rt.se
        out[f"{label}/privileged"] = int(any(getattr(t, "privileged", 0) for t in r))
        for sk in skills:
            out[f"{label}/success_rate/{sk}"] = rate([bool(t.success) for t in r if t.skill == sk]).p
        for split in ("seen", "unseen"):
            sub = [bool(t.success) for t in r if t.split == split]
            if sub:
                out[f"{label}/success_rate/{split}"] = rate(sub).p
        if label != labels[0]:
            d = paired_difference(method, succ)
            out[f"{label}/diff"] = d.p
            out[f"{label}/diff_se"] = d.se
    return out


#: the per-trial fields :func:`trial_rows` keeps (those a trial result lacks are left out of its row)
TRIAL_FIELDS = ("name", "skill", "split", "seed", "success", "failure", "cycles", "privileged", "start",
                "start_to_target_xy_m")


def trial_rows(runs: Sequence[Sequence], labels: Sequence[str]) -> list[dict]:
    """One JSON-ready row per trial of every run, labelled with its policy (``trials.jsonl``): two evaluation runs
    on the same trial specs can then be compared trial by trial (paired) later."""
    if len(runs) != len(labels):
        raise ValueError(f"controls: {len(runs)} runs for {len(labels)} labels")
    rows = []
    for label, r in zip(labels, runs):
        for t in r:
            row = {"policy": label}
            row.update({k: getattr(t, k) for k in TRIAL_FIELDS if hasattr(t, k)})
            rows.append(row)
    return rows


def failure_counts(runs: Sequence[Sequence], labels: Sequence[str]) -> dict[str, int]:
    """``<label>/failures/<class>``: how many of each run's trials failed by each class (``unknown`` when a failed
    trial names none)."""
    out: dict[str, int] = {}
    for label, r in zip(labels, runs):
        for t in r:
            if not t.success:
                k = f"{label}/failures/{getattr(t, 'failure', None) or 'unknown'}"
                out[k] = out.get(k, 0) + 1
    return out


def controls_markdown(metrics: dict, labels: Sequence[str], title: str = "The method beside its controls") -> str:
    """Markdown table: per policy all / seen / unseen / per-skill rates (± SE) and the paired difference."""
    skills = sorted({k.rsplit("/", 1)[1] for k in metrics if k.startswith(f"{labels[0]}/success_rate/")} -
                    {"seen", "unseen"})
    head = ["policy", "all (± SE)", "seen / unseen", " / ".join(skills), f"{labels[0]} minus it (± paired SE)",
            "privileged"]
    lines = [f"# {title}", "", f"{int(metrics.get('trials', 0))} trials per policy, the same specs for each.", "",
             "| " + " | ".join(head) + " |", "|" + "---|" * len(head)]

    def pct(x: float | None) -> str:
        return "—" if x is None or (isinstance(x, float) and math.isnan(x)) else f"{x * 100:.1f}"

    for lb in labels:
        g = lambda k: metrics.get(f"{lb}/{k}")  # noqa: E731
        diff = "—" if lb == labels[0] else f"{pct(g('diff'))} ± {pct(g('diff_se'))} points"
        lines.append(f"| {lb} | {pct(g('success_rate'))} ± {pct(g('success_rate_se'))} % | "
                     f"{pct(g('success_rate/seen'))} / {pct(g('success_rate/unseen'))} % | "
                     + " / ".join(pct(g(f'success_rate/{s}')) for s in skills) + " % | "
                     f"{diff} | {int(g('privileged') or 0)} |")
    fails = sorted({k.split("/failures/", 1)[1] for k in metrics if "/failures/" in k})
    if fails:
        lines += ["", "Failed trials by class:", "", "| policy | " + " | ".join(fails) + " |",
                  "|" + "---|" * (len(fails) + 1)]
        for lb in labels:
            lines.append(f"| {lb} | " + " | ".join(str(int(metrics.get(f"{lb}/failures/{f}", 0))) for f in fails)
                         + " |")
    return "\n".join(lines) + "\n"


def plot_controls(metrics: dict, labels: Sequence[str], path: Path, title: str = "Single-step success") -> Path:
    """Bar chart: each policy's success rate (percent) with ± 1 SE error bars; privileged ones hatched."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from brickcraft.viz.figures import save_figure

    p = [100 * metrics[f"{lb}/success_rate"] for lb in labels]
    se = [100 * metrics[f"{lb}/success_rate_se"] for lb in labels]
    fig, ax = plt.subplots(figsize=(1.2 + 1.1 * len(labels), 3.4))
    bars = ax.bar(range(len(labels)), p, yerr=se, capsize=4, color="#4c72b0")
    for b, lb in zip(bars, labels):
        if metrics.get(f"{lb}/privileged"):
            b.set_facecolor("#cccccc")
            b.set_edgecolor("#555555")
            b.set_hatch("//")
    ax.set_xticks(range(len(labels)), labels, rotation=20, ha="right")
    ax.set_ylim(0, 105)
    ax.set_ylabel("success (%)")
    ax.set_title(f"{title}\n(same trials; ±1 SE; hatched: privileged)", fontsize=9)
    for i, v in enumerate(p):
        ax.text(i, min(v + 3, 100), f"{v:.0f}", ha="center", fontsize=8)
    fig.tight_layout()
    return save_figure(fig, path)
