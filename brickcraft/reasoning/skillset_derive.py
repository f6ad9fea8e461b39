"""Derive the skill set a design class needs (issue 17): ``T_general`` from a generated corpus.

1. A corpus of tier designs (:mod:`brickcraft.reasoning.tiers`, seeds apart from the committed evaluation set) is
   planned with the ``reach`` set (every interlocking, abutting or nearby placement; grasp-aware). The designs
   that plan are the buildable ones (the rest a top grasp cannot build in any order the planner finds).
2. Greedy growth (:func:`derive`): starting from the paper's set, each round plans the buildable designs the
   set does not yet cover with the ``reach`` set while *preferring references whose tau is already in the set*,
   and adds the canonical tau (the target's turn reduced by its symmetry) that most of them need. Coverage is
   the share of buildable designs that plan with the listed set alone; the rounds stop at ``target`` (99 %).
3. The curve of coverage against ``|T|`` is the report.

``python -m brickcraft.reasoning.skillset_derive --per-tier 50 --seed 1 --out stages/reasoning/t_general.yaml``
writes the set as a reasoning option (``reasoning=t_general``) with the coverage curve in its header.
"""

from __future__ import annotations

import argparse
import sys
import time
from collections import Counter
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Sequence

from brickcraft.bricks.model import Structure
from brickcraft.bricks.tau import REACH_STUDS, Tau
from brickcraft.reasoning.config import PlannerConfig
from brickcraft.reasoning.planner import PlanningError, plan_assembly


@dataclass
class Derived:
    """The derivation's result: taus ranked by use, the chosen size, the coverage curve, the corpus counts."""

    ranked: list[Tau]
    uses: dict[Tau, int]
    k: int
    curve: list[tuple[int, float]]
    corpus: int
    buildable: int
    seconds: float

    def rows(self) -> list[list[int]]:
        """The chosen set ``T_general`` in the paper's row form."""
        return [t.paper() for t in self.ranked[: self.k]]

    def curve_at(self, n: int) -> float:
        """The coverage measured at ``|T| = n`` (0 when not sampled)."""
        return dict(self.curve).get(n, 0.0)


def _plans(designs: Sequence[Structure], cfg: PlannerConfig) -> list:
    out = []
    for s in designs:
        try:
            out.append(plan_assembly(s, cfg))
        except PlanningError:
            out.append(None)
    return out


def coverage(designs: Sequence[Structure], taus: Sequence[Tau], base: PlannerConfig) -> float:
    """Share of ``designs`` that plan with the listed set ``taus`` (far references allowed as in ``reach``)."""
    if not designs:
        return 0.0
    cfg = replace(base, skills="derived", taus=[t.paper() for t in taus], reach=REACH_STUDS)
    return sum(p is not None for p in _plans(designs, cfg)) / len(designs)


def derive(designs: Sequence[Structure], target: float = 0.99, base: PlannerConfig | None = None,
           start: Sequence[Sequence[int]] = (), max_size: int = 200) -> Derived:
    """Grow ``T`` greedily until it plans ``target`` of the buildable designs of ``designs``.

    Each round plans the buildable designs that ``T`` does not yet plan with the ``reach`` set, preferring
    references whose tau is in ``T`` (reuse what the set has), and adds the tau that the most of them need and
    ``T`` lacks. ``start``: paper-form rows to begin with (e.g. the paper's set).
    """
    t0 = time.perf_counter()
    base = base or PlannerConfig(skills="reach", camera_anchor="structure")
    reach = replace(base, skills="reach", taus=None)
    plans = _plans(designs, reach)
    buildable = [s for s, p in zip(designs, plans) if p is not None]
    chosen: list[Tau] = [Tau.from_paper(r).canonical() for r in start]
    uses: Counter = Counter()
    curve: list[tuple[int, float]] = []
    left = list(buildable)
    while True:
        cov = 1.0 - len(left) / max(1, len(buildable))
        curve.append((len(chosen), cov))
        if cov >= target or len(chosen) >= max_size or not left:
            break
        need: Counter = Counter()
        pref = replace(reach, prefer_taus=[t.paper() for t in chosen])
        for p in _plans(left, pref):
            if p is not None:
                need.update({st.tau.canonical() for st in p.steps if st.tau is not None} - set(chosen))
        if not need:
            break
        best = sorted(need.items(), key=lambda kv: (-kv[1], kv[0].paper()))[0][0]
        chosen.append(best)
        uses[best] = need[best]
        listed = replace(base, skills="derived", taus=[t.paper() for t in chosen], reach=REACH_STUDS, prefer_taus=None)
        left = [s for s, p in zip(left, _plans(left, listed)) if p is None]
    return Derived(chosen, dict(uses), len(chosen), curve, len(designs), len(buildable), time.perf_counter() - t0)


def corpus(per_tier: int, seed: int, tiers: Sequence[int] = (1, 2, 3, 4)) -> list[Structure]:
    """``per_tier`` generated designs of each tier from ``seed`` (keep it apart from the evaluation set's 2026)."""
    from brickcraft.reasoning.tiers import generate_tier

    return [s for t in tiers for s in generate_tier(t, seed, per_tier)]


def option_yaml(d: Derived, command: str) -> str:
    """The derived set as a ``stages/reasoning`` option (the general option's keys, ``taus`` and ``reach``)."""
    head = [f"# T_general (issue 17): the {d.k} taus that plan {d.curve[-1][1]:.1%} of the buildable designs of a "
            f"generated corpus", f"# ({d.buildable} of {d.corpus} plan with the reach set). Made by: {command}",
            "# coverage against |T|: " + ", ".join(f"{n}: {c:.1%}" for k, (n, c) in enumerate(d.curve)
                                                    if k % 10 == 0 or k == len(d.curve) - 1),
            "_stage_: reasoning.dfs", "skills: t_general", f"reach: {REACH_STUDS}", "taus:"]
    rows = [f"  - {r}" for r in d.rows()]
    tail = ["grasp_axis: y", "grasp_choice: any", "camera_anchor: structure", "write_files: true", "pictures: false"]
    return "\n".join(head + rows + tail) + "\n"


def main(argv: Sequence[str] | None = None) -> int:
    """``python -m brickcraft.reasoning.skillset_derive``: derive T_general and write it as a reasoning option."""
    ap = argparse.ArgumentParser(prog="python -m brickcraft.reasoning.skillset_derive",
                                 description="Derive the smallest tau set that plans a generated corpus.")
    ap.add_argument("--per-tier", type=int, default=50, help="designs per tier in the corpus (default 50)")
    ap.add_argument("--seed", type=int, default=1, help="corpus seed (keep it apart from the evaluation set's 2026)")
    ap.add_argument("--target", type=float, default=0.99, help="coverage to reach (default 0.99)")
    ap.add_argument("--max-size", type=int, default=400, help="stop growing the set at this many taus (default 400)")
    ap.add_argument("--out", default=None, help="write the set as a reasoning option YAML here")
    args = ap.parse_args(argv)
    if args.per_tier < 1 or not 0 < args.target <= 1:
        print("error: --per-tier must be >= 1 and --target in (0, 1]", file=sys.stderr)
        return 2
    from brickcraft.bricks.tau import PAPER_TAUS

    d = derive(corpus(args.per_tier, args.seed), args.target, start=PAPER_TAUS, max_size=args.max_size)
    print(f"corpus {d.corpus} designs, {d.buildable} buildable (reach set); {len(d.ranked)} distinct taus; "
          f"T_general: {d.k} taus; {d.seconds:.1f} s")
    shown = [(n, c) for k, (n, c) in enumerate(d.curve) if k % 10 == 0 or k == len(d.curve) - 1]
    for n, c in shown:
        print(f"  |T| = {n:3d}: coverage {c:.1%}")
    if args.out:
        from brickcraft.atomic import atomic_write_text

        cmd = "python -m brickcraft.reasoning.skillset_derive " + " ".join(sys.argv[1:] if argv is None else argv)
        atomic_write_text(Path(args.out), option_yaml(d, cmd))
        print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
