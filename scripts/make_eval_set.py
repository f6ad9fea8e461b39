"""Write the single-step evaluation set (3 skills x 8 seen + 8 unseen) to designs/eval/.

    .venv/bin/python scripts/make_eval_set.py [--seed 0] [--out designs/eval]

Same seed, same files.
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
    a = p.parse_args(argv)
    cases = make_eval_set(a.seed)
    paths = write_eval_set(cases, Path(a.out), a.seed)
    print(f"wrote {len(paths)} evaluation structures and index.yaml to {a.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
