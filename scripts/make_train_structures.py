"""Write extra demonstration structures (split ``train``) apart from the evaluation set, to designs/train_extra/.

    .venv/bin/python scripts/make_train_structures.py [--seeds 1 2 3] [--exclude designs/eval] [--out DIR]

The evaluation set's generator (scripts/make_eval_set.py) run with other seeds; both of its splits become training
structures, and any base structure of the evaluation set (seen or unseen, up to a shift along x) or one repeated
across seeds is left out, so the evaluation's unseen structures stay unseen. Same seeds, same files. Collect on
them with ``collect.eval_dir=designs/train_extra collect.split=train``.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from brickcraft.reasoning.evalset import load_eval_case, make_training_set, write_eval_set

REPO = Path(__file__).resolve().parents[1]


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--seeds", type=int, nargs="+", default=[1, 2, 3])
    p.add_argument("--exclude", default=str(REPO / "designs" / "eval"), help="evaluation set whose structures to keep out")
    p.add_argument("--out", default=str(REPO / "designs" / "train_extra"))
    p.add_argument("--press-n", type=float, default=10.0, help="insertion press the next step must survive (0: off)")
    a = p.parse_args(argv)
    ex = sorted(Path(a.exclude).glob("*.yaml"))
    exclude = [load_eval_case(f).structure for f in ex if f.name != "index.yaml"]
    if not exclude:
        print(f"error: no evaluation structures in {a.exclude}", file=sys.stderr)
        return 2
    if a.press_n > 0:
        from brickcraft.sim.press import PressChecker

        with PressChecker(force_n=a.press_n) as check:
            cases = make_training_set(a.seeds, exclude, press_check=check)
    else:
        cases = make_training_set(a.seeds, exclude)
    extra = {"generator": "scripts/make_train_structures.py", "seeds": list(a.seeds),
             "excluded": f"the {len(exclude)} structures of {Path(a.exclude).name}",
             "operability": "fingers + hand (PlannerConfig defaults)", "press_n": a.press_n}
    paths = write_eval_set(cases, Path(a.out), a.seeds[0], extra)
    print(f"wrote {len(paths)} training structures and index.yaml to {a.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
