"""The tier evaluation of issue 17: plan every design of a tier set, build the planned ones, report per tier.

:func:`plan_designs` plans each design file (a planning failure is a result, not an error) and :func:`tier_of`
names its tier (``tierN`` folder or ``tN_`` file prefix); the long-horizon episodes of the planned designs run
through the usual episode map; :func:`tier_metrics` reports per tier the planning success, the full-build
success (every brick placed), the mean completion over every design (an unplanned design completes 0) and the
failure classes; :func:`tier_report_markdown` and :func:`plot_tiers` show them.
"""

from __future__ import annotations

import re
import time
from collections import Counter, defaultdict
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Sequence

import numpy as np

from brickcraft.evaluation.completion import visual_check_metrics


@dataclass
class PlannedDesign:
    """One design of the set: its file, tier, whether it planned (the plan, or why not) and the planning time."""

    path: str
    name: str
    tier: str
    bricks: int
    plan: Any = None
    reason: str = ""
    plan_s: float = 0.0

    @property
    def planned(self) -> bool:
        return self.plan is not None


def tier_of(path: Path) -> str:
    """``tier3`` from a ``tier3`` folder or a ``t3_`` file prefix, else ``design``."""
    for part in (path.parent.name, path.stem):
        m = re.match(r"^(?:tier(\d+)|t(\d+)_)", part)
        if m:
            return f"tier{m.group(1) or m.group(2)}"
    return "design"


def design_paths(entries: Sequence[str], resolve=lambda p: Path(p)) -> list[Path]:
    """Design files of ``entries`` (files, or folders expanded to their ``.yaml`` / ``.yml`` files, sorted)."""
    out: list[Path] = []
    for e in entries:
        p = resolve(e)
        if p.is_dir():
            found = sorted(f for f in p.iterdir() if f.suffix.lower() in (".yaml", ".yml"))
            if not found:
                raise ValueError(f"{p}: no design files in the folder")
            out += found
        elif p.is_file():
            out.append(p)
        else:
            raise ValueError(f"{e}: no such design file or folder")
    return out


def plan_designs(paths: Sequence[Path], config: Any) -> list[PlannedDesign]:
    """Load and plan every design (``config``: a PlannerConfig); a design that does not plan keeps the reason."""
    from brickcraft.bricks.io import load_design
    from brickcraft.reasoning.planner import PlanningError, plan_assembly

    out = []
    for p in paths:
        s = load_design(p)  # a file that does not load is bad input: it raises, naming the file
        t0 = time.perf_counter()
        try:
            plan, why = plan_assembly(s, config), ""
        except PlanningError as exc:
            plan, why = None, str(exc).splitlines()[1].strip() if len(str(exc).splitlines()) > 1 else str(exc)
        out.append(PlannedDesign(str(p), s.name, tier_of(Path(p)), len(s), plan, why, time.perf_counter() - t0))
    return out


def tier_metrics(designs: Sequence[PlannedDesign], episodes: Sequence[Any]) -> dict[str, float]:
    """Per tier: ``planned/<tier>``, ``full_build/<tier>`` and ``completion/<tier>`` (over every design: an
    unplanned one builds nothing; a design built under several seeds counts the mean of its episodes),
    ``designs/<tier>``, ``failures/<tier>/<class>``, ``episodes/<tier>`` and the visual post-condition's verdicts
    against ground truth (``visual/<tier>/false_accept_rate`` ... as ``visual_check_metrics``); plus the same
    overall, the planning time's median and ``privileged`` (1 when a privileged part ran in any episode: the
    scripted expert, a pose pick)."""
    by_name: dict[str, list[Any]] = defaultdict(list)
    for e in episodes:
        by_name[e.design].append(e)
    groups: dict[str, list[PlannedDesign]] = defaultdict(list)
    for d in designs:
        groups[d.tier].append(d)
    out: dict[str, float] = {"designs": len(designs), "planned": sum(d.planned for d in designs) / max(1, len(designs)),
                             "plan_median_ms": float(np.median([d.plan_s for d in designs]) * 1000) if designs else 0.0}
    full_all, comp_all, checks_all = [], [], []
    for tier, ds in sorted(groups.items()):
        full, comp, fails, checks, n_eps = [], [], Counter(), [], 0
        for d in ds:
            eps = by_name.get(d.name, []) if d.planned else []
            n_eps += len(eps)
            full.append(float(np.mean([e.bricks_placed == e.bricks_total for e in eps])) if eps else 0.0)
            comp.append(float(np.mean([e.completion_rate for e in eps])) if eps else 0.0)
            if not d.planned:
                fails["planning"] += 1
            for e in eps:
                fails.update({k: v for k, v in e.failures.items() if v})
                checks += [c for r in getattr(e, "steps", ()) for c in getattr(r, "checks", ())]
        out[f"designs/{tier}"] = len(ds)
        out[f"episodes/{tier}"] = n_eps
        out[f"planned/{tier}"] = sum(d.planned for d in ds) / len(ds)
        out[f"full_build/{tier}"] = float(np.mean(full))
        out[f"completion/{tier}"] = float(np.mean(comp))
        out.update({f"failures/{tier}/{k}": int(v) for k, v in sorted(fails.items())})
        out.update({f"visual/{tier}/{k.split('/', 1)[1]}": v for k, v in visual_check_metrics(checks).items()})
        full_all += full
        comp_all += comp
        checks_all += checks
    out["full_build"] = float(np.mean(full_all)) if full_all else 0.0
    out["completion"] = float(np.mean(comp_all)) if comp_all else 0.0
    out.update(visual_check_metrics(checks_all))
    out["privileged"] = int(any(getattr(e, "privileged", 0) for e in episodes))
    return out


def _rate(m: dict, key: str) -> str:
    return f"{m[key]:.1%}" if key in m else "–"


def _tiers(m: dict) -> list[str]:
    return sorted(k.split("/", 1)[1] for k in m if k.startswith("designs/"))


def tier_report_markdown(m: dict, designs: Sequence[PlannedDesign], policy: str = "") -> str:
    """The per-tier table, the failure classes and each unplanned design's reason."""
    lines = [f"# Tier evaluation{' — ' + policy if policy else ''}", "",
             "| tier | designs | planned | full build | completion | failures | visual check: false accept / "
             "false reject |", "|---|---|---|---|---|---|---|"]
    for t in _tiers(m):
        fails = ", ".join(f"{k.rsplit('/', 1)[1]} {v}" for k, v in m.items() if k.startswith(f"failures/{t}/"))
        lines.append(f"| {t} | {m[f'designs/{t}']} | {m[f'planned/{t}']:.0%} | {m[f'full_build/{t}']:.0%} | "
                     f"{m[f'completion/{t}']:.1%} | {fails or 'none'} | "
                     f"{_rate(m, f'visual/{t}/false_accept_rate')} / {_rate(m, f'visual/{t}/false_reject_rate')} |")
    lines += ["", f"Overall: {m['designs']} designs, planned {m['planned']:.0%}, full build {m['full_build']:.0%}, "
              f"completion {m['completion']:.1%}; planning time median {m['plan_median_ms']:.1f} ms"
              + ("; privileged parts ran (a reference, not a result from observations)." if m.get("privileged")
                 else "; nothing privileged ran."), ""]
    unplanned = [d for d in designs if not d.planned]
    if unplanned:
        lines += ["## Designs without a plan", ""] + [f"- {d.name} ({d.tier}): {d.reason}" for d in unplanned]
    return "\n".join(lines) + "\n"


def plot_tiers(m: dict, path, title: str = "Tier evaluation") -> None:
    """Grouped bars per tier: planned, full build, completion."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from brickcraft.atomic import atomic_save

    tiers = _tiers(m)
    x = np.arange(len(tiers))
    fig, ax = plt.subplots(figsize=(6.5, 3.2))
    for k, (key, label, color) in enumerate((("planned", "planned", "#9ab973"), ("full_build", "full build", "#3574b3"),
                                              ("completion", "completion", "#e07b39"))):
        vals = [m[f"{key}/{t}"] * 100 for t in tiers]
        ax.bar(x + (k - 1) * 0.27, vals, 0.27, label=label, color=color)
    ax.set_xticks(x, tiers)
    ax.set_ylim(0, 105)
    ax.set_ylabel("%")
    ax.set_title(title, fontsize=10)
    ax.legend(fontsize=8)
    fig.tight_layout()
    atomic_save(path, lambda tmp: fig.savefig(tmp, dpi=110, format="png"))
    plt.close(fig)
