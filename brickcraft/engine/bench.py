"""Benchmark of the engine's per-cycle loop overhead (not a test).

    python -m brickcraft.engine.bench [--cycles N] [--stages K]

A loop body of K stages (K-1 ``util.identity`` + one ``util.count_step``) runs N cycles through the engine
(the loop node's wall time, as recorded in timings); the same stages are then called in a plain Python loop.
The difference per cycle is the engine's cost: input fetch, output check, per-node timing, carry, condition.
"""

from __future__ import annotations

import argparse
import tempfile
import time

from brickcraft.engine.builtin_stages import CountStepStage, IdentityStage
from brickcraft.engine.context import make_context
from brickcraft.engine.graph import LoopNode, StageNode
from brickcraft.engine.pipeline import Pipeline


def _body(k: int) -> dict[str, StageNode]:
    body = {"s0": StageNode("util.identity", inputs={"x": "count"})}
    for i in range(1, k - 1):
        body[f"s{i}"] = StageNode("util.identity", inputs={"x": f"s{i - 1}.value"})
    body["step"] = StageNode("util.count_step", inputs={"count": f"s{k - 2}.value"},
                             config={"target": 10 ** 12})
    return body


def bench(cycles: int, k: int) -> dict[str, float]:
    """Seconds per cycle through the engine and for the bare calls."""
    p = Pipeline({"lp": LoopNode(until="step.done", max_cycles=cycles, inputs={"count": {"value": 0}},
                                 carry={"count": "step.count"}, body=_body(k), out={"final": "count"})})
    with tempfile.TemporaryDirectory() as d:
        r = p.run(run_dir=d)
    engine_s = r.timings["lp"]["wall_s"]  # the loop node alone: no validation, imports or set-up
    assert r["lp.cycles"] == cycles
    ids = [IdentityStage() for _ in range(k - 1)]
    step = CountStepStage(CountStepStage.Config(target=10 ** 12))
    ctx = make_context("bench")
    count = 0
    t0 = time.perf_counter()
    for _ in range(cycles):
        x = count
        for s in ids:
            x = s.run(ctx, x=x)["value"]
        out = step.run(ctx, count=x)
        count = out["count"]
        if out["done"]:
            break
    bare_s = time.perf_counter() - t0
    return {"engine_us_per_cycle": engine_s / cycles * 1e6, "bare_us_per_cycle": bare_s / cycles * 1e6,
            "overhead_us_per_cycle": (engine_s - bare_s) / cycles * 1e6,
            "overhead_us_per_stage_call": (engine_s - bare_s) / cycles / k * 1e6}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--cycles", type=int, default=20000)
    ap.add_argument("--stages", type=int, default=10)
    a = ap.parse_args(argv)
    res = bench(a.cycles, a.stages)
    print(f"loop of {a.stages} stages x {a.cycles} cycles")
    for k, v in res.items():
        print(f"  {k}: {v:.2f}")
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
