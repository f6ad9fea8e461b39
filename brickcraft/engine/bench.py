"""Benchmarks of the engine's per-cycle loop overhead (not tests).

    python -m brickcraft.engine.bench [--cycles N] [--stages K]          # trivial stages
    python -m brickcraft.engine.bench --phases [--cycles N] [--repeats R]  # the loop's per-cycle phases

:func:`bench`: a loop body of K stages (K-1 ``util.identity`` + one ``util.count_step``) runs N cycles through
the engine (the loop node's wall time, as recorded in timings); the same stages are then called in a plain
Python loop. The difference per cycle is the engine's cost: input fetch, output check, per-node timing, carry,
condition.

:func:`phase_bench`: the same comparison on the closed loop's per-cycle phases (recorded frames -> tracking ->
overlay, the castle recipe's ``tracking.flow`` + ``overlay.dim``), through ports in a loop node without the
content cache against the same stage instances' ``run`` called directly; engine and direct runs alternate, and
the medians over ``repeats`` are compared (``make bench`` runs it in ``recipes/bench_perception.yaml``).
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
import time
from typing import Any

from brickcraft.engine.calls import StageCall
from brickcraft.engine.context import make_context
from brickcraft.engine.graph import LoopNode, StageNode, Value
from brickcraft.engine.pipeline import Pipeline
from brickcraft.engine.plugins import registry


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
    reg = registry()
    ids = [reg["util.identity"]() for _ in range(k - 1)]
    count_step = reg["util.count_step"]
    step = count_step(count_step.Config(target=10 ** 12))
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


def phase_bench(source: str = "bench.track_frames", track: str = "tracking.flow", overlay: str = "overlay.dim",
                cycles: int = 200, repeats: int = 5) -> dict[str, Any]:
    """Milliseconds per cycle of ``track`` + ``overlay`` on the frames of stage ``source`` (outputs ``frames``,
    ``grounding``, ``masks``): through a loop node (no cache) and called directly, alternating, medians."""
    reg = registry()
    src = reg[source]().run(make_context("bench"))
    frames, grounding, masks0 = src["frames"], src["grounding"], src["masks"]
    body = {"cam": StageNode("util.index", inputs={"values": "frames", "index": "i"}),
            "track": StageNode(track, inputs={"frame": "cam.value", "grounding": "grounding", "masks": "masks0",
                                              "state": "state"}),
            "overlay": StageNode(overlay, inputs={"frame": "cam.value", "masks": "track.masks"}),
            "step": StageNode("util.count_step", inputs={"count": "i"}, config={"target": cycles})}
    loop = LoopNode(until="step.done", max_cycles=cycles, body=body, carry={"state": "track.state", "i": "step.count"},
                    inputs={"frames": Value(frames), "grounding": Value(grounding), "masks0": Value(masks0),
                            "state": Value(None), "i": Value(0)}, out={"manual": "overlay.manual"})
    p = Pipeline({"lp": loop})
    errors = p.validate()
    if errors:
        raise ValueError("; ".join(map(str, errors)))
    ctx = make_context("bench")
    step = reg["util.count_step"]

    def direct(via_calls: bool) -> float:
        """The same stages, wired by hand: their ``run`` directly, or as :class:`StageCall` phases (how the
        perception pipeline calls them: only the declared inputs of the offered ones are passed)."""
        tr, ov = reg[track](), reg[overlay]()
        if via_calls:
            tc, oc = StageCall(track, tr.config), StageCall(overlay, ov.config)
            run_tr, run_ov = (lambda **kw: tc(**kw)), (lambda **kw: oc(**kw))
        else:
            run_tr, run_ov = (lambda **kw: tr.run(ctx, **kw)), (lambda **kw: ov.run(ctx, **kw))
        st = step(step.Config(target=cycles))
        state, i = None, 0
        t0 = time.perf_counter()
        while True:
            frame = frames[i % len(frames)]
            out = run_tr(frame=frame, grounding=grounding, masks=masks0, state=state)
            state = out["state"]
            run_ov(frame=frame, masks=out["masks"])
            s = st.run(ctx, count=i)
            i = s["count"]
            if s["done"]:
                break
        return time.perf_counter() - t0

    times: dict[str, list[float]] = {"engine": [], "direct": [], "calls": []}
    with tempfile.TemporaryDirectory() as d:
        p.run(run_dir=d, cache_dir=None)  # warm-up (model weights, first allocations), not timed
        direct(False)
        for _ in range(repeats):  # alternate, so that drifts of the machine's load hit all three alike
            r = p.run(run_dir=d, cache_dir=None)
            assert r["lp.cycles"] == cycles
            times["engine"].append(r.timings["lp"]["wall_s"])
            times["direct"].append(direct(False))
            times["calls"].append(direct(True))
    med = {k: statistics.median(v) / cycles * 1e3 for k, v in times.items()}
    return {"cycles": cycles, "repeats": repeats, "stages": f"util.index, {track}, {overlay}, util.count_step",
            "engine_ms_per_cycle": med["engine"], "direct_ms_per_cycle": med["direct"],
            "calls_ms_per_cycle": med["calls"], "overhead_ms_per_cycle": med["engine"] - med["direct"],
            "calls_overhead_ms_per_cycle": med["calls"] - med["direct"],
            "spread_ms_per_cycle": max((max(v) - min(v)) / cycles * 1e3 for v in times.values()),
            # the engine's own cost for a body of as many trivial stages: below the noise of the real ones
            "trivial_overhead_ms_per_cycle": bench(20000, len(body))["overhead_us_per_cycle"] / 1e3}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--cycles", type=int, default=None)
    ap.add_argument("--stages", type=int, default=10)
    ap.add_argument("--phases", action="store_true", help="the closed loop's per-cycle phases (tracking, overlay)")
    ap.add_argument("--repeats", type=int, default=5)
    a = ap.parse_args(argv)
    if a.phases:
        rep = phase_bench(cycles=a.cycles or 200, repeats=a.repeats)
        for k, v in rep.items():
            print(f"  {k}: {v:.3f}" if isinstance(v, float) else f"  {k}: {v}")
        return 0
    a.cycles = a.cycles or 20000
    res = bench(a.cycles, a.stages)
    print(f"loop of {a.stages} stages x {a.cycles} cycles")
    for k, v in res.items():
        print(f"  {k}: {v:.2f}")
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
