"""Write the single-step evaluation set (3 skills x 8 seen + 8 unseen) to designs/eval/.

    .venv/bin/python scripts/make_eval_set.py [--seed 0] [--out designs/eval] [--press-n 10 | --press-n 0]

Every case's next step is valid under the planner's four criteria with the default robot's hand
(operability) and, unless ``--press-n 0``, the structure survives a press of ``--press-n`` N on the target
in the simulator (brickcraft.sim.press). Same seed, same files.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from brickcraft.reasoning.evalset import make_eval_set, write_eval_set


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--out", default=str(Path(__file__).resolve().parents[1] / "designs" / "eval"))
    p.add_argument("--press-n", type=float, default=10.0, help="insertion press the next step must survive (0: off)")
    a = p.parse_args(argv)
    if a.press_n > 0:
        from brickcraft.sim.press import PressChecker

        with PressChecker(force_n=a.press_n) as check:
            cases = make_eval_set(a.seed, press_check=check)
    else:
        cases = make_eval_set(a.seed)
    paths = write_eval_set(cases, Path(a.out), a.seed,
                           {"operability": "fingers + hand (PlannerConfig defaults)", "press_n": a.press_n})
    print(f"wrote {len(paths)} evaluation structures and index.yaml to {a.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
