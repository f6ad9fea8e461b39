"""Two evaluation runs on the same trial specs, compared trial by trial (paired) from their ``trials.jsonl``.

``eval.compare_controls`` writes one row per trial and policy (``compare/trials.jsonl``). Two runs of the same
recipe with the same seeds hold the same trials (case name, placement seed), so a checkpoint can be compared
with another measured in an earlier run without rerunning it: the per-trial differences give a standard error
far smaller than two unpaired rates. Trials are matched by (name, seed); a trial in one run only is an error,
never silently dropped (``--common`` compares the shared trials and prints how many were left out).

    python -m brickcraft.evaluation.paired A/compare/trials.jsonl B/compare/trials.jsonl@brickcraft [--common]

``PATH@POLICY`` picks one policy of a file that holds several; without it the file must hold one.
"""

from __future__ import annotations

import argparse
import json
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Sequence

from .controls import Rate, paired_difference, rate

_REQUIRED = ("name", "seed", "success")


@dataclass(frozen=True)
class TrialRun:
    """One policy's trials from a ``trials.jsonl``: rows keyed by (name, seed)."""

    label: str
    rows: dict[tuple[str, int], dict]


def parse_spec(spec: str) -> tuple[Path, str | None]:
    """``PATH`` or ``PATH@POLICY`` -> (path, policy or None)."""
    path, sep, policy = spec.rpartition("@")
    if not sep or "/" in policy:  # no '@', or an '@' inside a folder name
        return Path(spec), None
    if not policy:
        raise ValueError(f"paired: {spec!r} names no policy after '@'")
    return Path(path), policy


def load_trials(path: Path, policy: str | None = None) -> TrialRun:
    """The rows of ``policy`` in ``path`` (a ``trials.jsonl``); ValueError naming the file and line on bad input."""
    if not path.is_file():
        raise ValueError(f"paired: {path} is not a file (expected a run's compare/trials.jsonl)")
    by_policy: dict[str, dict[tuple[str, int], dict]] = {}
    for i, line in enumerate(path.read_text().splitlines(), start=1):
        if not line.strip():
            continue
        try:
            row = json.loads(line)
        except json.JSONDecodeError as e:
            raise ValueError(f"paired: {path}:{i} is not JSON ({e.msg})") from None
        if not isinstance(row, dict):
            raise ValueError(f"paired: {path}:{i} is not a JSON object")
        missing = [k for k in _REQUIRED if k not in row]
        if missing:
            raise ValueError(f"paired: {path}:{i} lacks {', '.join(missing)}")
        if not isinstance(row["success"], bool):
            raise ValueError(f"paired: {path}:{i} success must be true or false, got {row['success']!r}")
        try:
            key = (str(row["name"]), int(row["seed"]))
        except (TypeError, ValueError):
            raise ValueError(f"paired: {path}:{i} seed must be an integer, got {row['seed']!r}") from None
        rows = by_policy.setdefault(str(row.get("policy", "")), {})
        if key in rows:
            raise ValueError(f"paired: {path}:{i} repeats trial {key[0]} seed {key[1]}")
        rows[key] = row
    if not by_policy:
        raise ValueError(f"paired: {path} holds no trials")
    if policy is None:
        if len(by_policy) > 1:
            raise ValueError(f"paired: {path} holds policies {sorted(by_policy)}; pick one as {path}@POLICY")
        policy = next(iter(by_policy))
    if policy not in by_policy:
        raise ValueError(f"paired: {path} has no policy {policy!r} (it holds {sorted(by_policy)})")
    return TrialRun(label=policy, rows=by_policy[policy])


def compare_runs(a: TrialRun, b: TrialRun, common: bool = False) -> dict[str, Rate | int]:
    """Rates of ``a`` and ``b`` and ``a - b`` paired, overall and per skill and split; discordant pair counts.

    Keys: ``a``, ``b``, ``diff`` and ``a/<group>``, ``b/<group>``, ``diff/<group>`` for each skill and split present,
    ``a_only`` (trials only ``a`` won), ``b_only``, and ``left_out_a`` / ``left_out_b`` (trials of one run only).
    ValueError when the runs are not on the same trials, unless ``common`` (then only the shared trials count, and
    the left-out counts say how many were not compared).
    """
    ka, kb = set(a.rows), set(b.rows)
    only_a, only_b = sorted(ka - kb), sorted(kb - ka)
    if (only_a or only_b) and not common:
        raise ValueError(f"paired: the runs are not on the same trials: {len(only_a)} only in the first "
                         f"{only_a[:3]}, {len(only_b)} only in the second {only_b[:3]} (--common compares the "
                         "shared ones)")
    keys = sorted(ka & kb)
    if not keys:
        raise ValueError("paired: the runs share no trial (name, seed)")
    out: dict[str, Rate | int] = {"left_out_a": len(only_a), "left_out_b": len(only_b)}

    def put(suffix: str, sel: Sequence[tuple[str, int]]) -> None:
        sa = [a.rows[k]["success"] for k in sel]
        sb = [b.rows[k]["success"] for k in sel]
        out["a" + suffix], out["b" + suffix], out["diff" + suffix] = rate(sa), rate(sb), paired_difference(sa, sb)

    put("", keys)
    for field in ("skill", "split"):
        for group in sorted({str(a.rows[k].get(field)) for k in keys if a.rows[k].get(field) is not None}):
            put(f"/{group}", [k for k in keys if str(a.rows[k].get(field)) == group])
    out["a_only"] = sum(a.rows[k]["success"] and not b.rows[k]["success"] for k in keys)
    out["b_only"] = sum(b.rows[k]["success"] and not a.rows[k]["success"] for k in keys)
    return out


def _pct(r: Rate) -> str:
    return f"{100 * r.p:.1f} ± {100 * r.se:.1f}"


def paired_markdown(result: dict, label_a: str, label_b: str) -> str:
    """The comparison as a markdown table: one row per group (all, each skill, each split)."""
    groups = [""] + [k[len("diff"):] for k in result if k.startswith("diff/")]  # skills, then splits
    lines = [f"| trials | n | {label_a} % | {label_b} % | difference (paired), points |", "|---|---|---|---|---|"]
    for g in groups:
        name = g[1:] if g else "all"
        d = result["diff" + g]
        lines.append(f"| {name} | {d.n} | {_pct(result['a' + g])} | {_pct(result['b' + g])} | {_pct(d)} |")
    lines.append("")
    lines.append(f"Won by {label_a} only: {result['a_only']}; by {label_b} only: {result['b_only']}.")
    if result["left_out_a"] or result["left_out_b"]:
        lines.append(f"Not compared (in one run only): {result['left_out_a']} trials of {label_a}, "
                     f"{result['left_out_b']} of {label_b}.")
    return "\n".join(lines)


def main(argv: Sequence[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m brickcraft.evaluation.paired", description=__doc__.split("\n")[0])
    ap.add_argument("a", help="first run: PATH or PATH@POLICY (a compare/trials.jsonl)")
    ap.add_argument("b", help="second run: PATH or PATH@POLICY")
    ap.add_argument("--common", action="store_true",
                    help="compare only the trials both runs hold (the counts left out are printed)")
    args = ap.parse_args(argv)
    try:
        (pa, pol_a), (pb, pol_b) = parse_spec(args.a), parse_spec(args.b)
        ra, rb = load_trials(pa, pol_a), load_trials(pb, pol_b)
        result = compare_runs(ra, rb, common=args.common)
    except ValueError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    la, lb = f"A ({ra.label})", f"B ({rb.label})"
    print(f"A = {pa}\nB = {pb}\n")
    print(paired_markdown(result, la, lb))
    return 0


if __name__ == "__main__":
    sys.exit(main())
