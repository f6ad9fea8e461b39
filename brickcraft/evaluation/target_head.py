"""How well a checkpoint's target head finds the reference, offline, on look demonstrations it was not trained on.

``python -m brickcraft.evaluation.target_head --checkpoint PATH --store DIR [--out FILE]``: for every successful
episode of a ``collect.start=look`` store (for example one recorded with ``collect.split=unseen``), the head's
reference centre from the episode's top view against its label (the expert's release pose less tau's designed
offset; :func:`brickcraft.data.store.episode_reference_label`). Reports the error's median, 90th percentile and
the share under 1 and 3 mm (the capture the engagement allows), overall and per skill. The label carries how
the brick sat in the expert's hand, so it bounds the error from above, not below.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

from brickcraft.atomic import atomic_write_text
from brickcraft.data.head_train import look_head_samples
from brickcraft.data.store import StoreError


def _summary(err_m: np.ndarray) -> dict[str, float]:
    mm = np.asarray(err_m, dtype=np.float64) * 1000.0
    return {"n": int(len(mm)), "median_mm": float(np.median(mm)), "p90_mm": float(np.percentile(mm, 90)),
            "under_1mm": float(np.mean(mm < 1.0)), "under_3mm": float(np.mean(mm < 3.0))}


def target_head_errors(checkpoint: str | Path, store: str | Path) -> dict:
    """Per-episode errors (m) of the head of ``checkpoint`` on the look episodes of ``store``, and their summary.

    Raises:
        ValueError: the checkpoint has no target head; StoreError: the store holds no successful look episode.
    """
    from brickcraft.skills.diffusion import DiffusionPolicy

    policy = DiffusionPolicy.load_checkpoint(checkpoint)
    if not policy.config.target_head.enabled:
        raise ValueError(f"{checkpoint}: this checkpoint has no target head (preset small_look_target has one)")
    views, labels, conds, infos = look_head_samples(store)
    rows = []
    for view, label, cond, info in zip(views, labels, conds, infos):
        pred = policy.predict_reference_xy_m(view, cond)
        rows.append({"episode": int(info["episode"]), "skill": str(info.get("skill", "")),
                     "structure": str(info.get("structure", "")), "split": str(info.get("split", "")),
                     "error_m": float(np.linalg.norm(pred - label)), "pred_m": pred.tolist(), "label_m": label.tolist()})
    err = np.array([x["error_m"] for x in rows])
    out = {"checkpoint": str(checkpoint), "store": str(store), "all": _summary(err), "episodes": rows}
    for skill in sorted({x["skill"] for x in rows}):
        out[skill] = _summary(np.array([x["error_m"] for x in rows if x["skill"] == skill]))
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m brickcraft.evaluation.target_head", description=__doc__.split("\n")[0])
    ap.add_argument("--checkpoint", required=True, help="a small_look_target policy.pt")
    ap.add_argument("--store", required=True, help="an episode store recorded with collect.start=look")
    ap.add_argument("--out", default="", help="write the per-episode errors and summary here (JSON)")
    args = ap.parse_args(argv)
    try:
        res = target_head_errors(args.checkpoint, args.store)
    except (ValueError, StoreError, FileNotFoundError) as e:
        print(f"target head: {e}", file=sys.stderr)
        return 2
    for key in ["all"] + [k for k in res if k not in ("all", "episodes", "checkpoint", "store")]:
        s = res[key]
        print(f"{key:14s} n={s['n']:4d}  median {s['median_mm']:.2f} mm  p90 {s['p90_mm']:.2f} mm  "
              f"<1 mm {100 * s['under_1mm']:.1f} %  <3 mm {100 * s['under_3mm']:.1f} %")
    if args.out:
        Path(args.out).parent.mkdir(parents=True, exist_ok=True)
        atomic_write_text(args.out, json.dumps(res, indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
