"""Running pipelines: maps, loops, seeds, caching, interrupted cache writes, digests."""

from __future__ import annotations

import dataclasses
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

import engine_toy_stages as toy
from brickcraft.engine import (Cache, LoopNode, MapNode, Pipeline, StageFailed, StageNode, UndigestableError,
                               derive_seed, digest)


def _map_pipeline(n: int = 5, executor: str = "serial", workers: int | None = None) -> Pipeline:
    return Pipeline({
        "items": StageNode("enginetest.items", config={"n": n}),
        "draws": MapNode(over="items.items", item="i", inputs={"off": {"value": 10.0}},
                         body={"d": StageNode("enginetest.draw", inputs={"item": "i", "offset": "off"})},
                         out={"values": "d.value", "pids": "d.pid"}, executor=executor, workers=workers),
        "mean": StageNode("enginetest.mean", inputs={"values": "draws.values"}),
    })


def test_map_runs_body_per_item_in_order_with_derived_seeds(tmp_path):
    r = _map_pipeline(5).run(seed=7, run_dir=tmp_path)
    values = r["draws.values"]
    expected = [i * 10.0 + float(np.random.default_rng(derive_seed(7, i)).random()) for i in range(5)]
    assert values == expected
    assert r["mean.mean"] == pytest.approx(np.mean(expected))
    assert r.metrics["drawn"] == 1.0  # numeric item metrics are averaged over items
    assert r.timings["draws/d"]["calls"] == 5
    other = _map_pipeline(5).run(seed=8, run_dir=tmp_path / "b")
    assert other["draws.values"] != values


def test_loop_until_condition_carries_values_and_builds_stages_once(tmp_path):
    toy.Step.instances = 0
    p = Pipeline({
        "ctl": LoopNode(until="s.done", max_cycles=100, inputs={"x": {"value": 0.0}, "goal": {"value": 1.0}},
                        carry={"x": "s.x"},
                        body={"s": StageNode("enginetest.step", config={"gain": 0.5},
                                             inputs={"x": "x", "goal": "goal"})},
                        out={"final": "x", "last_cycle": "s.cycle"}),
    })
    r = p.run(run_dir=tmp_path)
    # x_k = 1 - 0.5^k; |1 - x| < 0.01 first at k = 7
    assert r["ctl.cycles"] == 7 and r["ctl.stopped_by"] == "until"
    assert r["ctl.final"] == pytest.approx(1 - 0.5 ** 7)
    assert r["ctl.last_cycle"] == 6
    assert toy.Step.instances == 1
    assert r.timings["ctl/s"]["calls"] == 7


def test_loop_stops_at_max_cycles(tmp_path):
    p = Pipeline({"ctl": {"loop": {"until": "s.done", "max_cycles": 3},
                          "in": {"x": {"value": 0.0}, "goal": {"value": 1.0}}, "carry": {"x": "s.x"},
                          "body": {"s": {"stage": "enginetest.step", "in": {"x": "x", "goal": "goal"}}},
                          "out": {"final": "s.x"}}})
    r = p.run(run_dir=tmp_path)
    assert (r["ctl.cycles"], r["ctl.stopped_by"]) == (3, "max_cycles")
    assert r["ctl.final"] == pytest.approx(1 - 0.5 ** 3)


def test_loop_inside_map(tmp_path):
    p = Pipeline({
        "items": {"stage": "enginetest.items", "config": {"n": 3}},
        "trials": {"map": {"over": "items.items", "item": "i"},
                   "body": {"goal": {"stage": "util.power", "in": {"x": "i"}, "config": {"exponent": 1.0}},
                            "ctl": {"loop": {"until": "s.done", "max_cycles": 50},
                                    "in": {"x": {"value": 0.0}, "goal": "goal.value"}, "carry": {"x": "s.x"},
                                    "body": {"s": {"stage": "enginetest.step", "in": {"x": "x", "goal": "goal"}}},
                                    "out": {"x": "x"}}},
                   "out": {"final": "ctl.x", "cycles": "ctl.cycles"}},
    })
    r = p.run(run_dir=tmp_path)
    assert r["trials.final"][0] == 0.0 and r["trials.cycles"][0] == 1
    assert r["trials.final"][2] == pytest.approx(2.0, abs=0.01)
    assert r["trials.cycles"][2] > r["trials.cycles"][1] > 1


def test_stage_failure_names_the_node(tmp_path):
    with pytest.raises(StageFailed, match="node 'f' failed: RuntimeError: boom from the toy stage") as ei:
        Pipeline({"f": StageNode("enginetest.fail")}).run(run_dir=tmp_path)
    assert "Traceback" in ei.value.details


def _cache_pipeline(n: int = 4, label: str = "a") -> Pipeline:
    return Pipeline({"make": StageNode("enginetest.make", config={"n": n, "label": label}),
                     "total": StageNode("enginetest.total", inputs={"blob": "make.blob"})})


def _calls(run_dir: Path) -> int:
    f = run_dir / "calls.txt"
    return len(f.read_text().splitlines()) if f.exists() else 0


def test_cache_hit_on_rerun_and_miss_after_changes(tmp_path):
    cache = tmp_path / "cache"
    r1 = _cache_pipeline().run(seed=1, run_dir=tmp_path / "r1", cache_dir=cache)
    assert (r1.cache_hits, r1.cache_misses) == (0, 2) and _calls(tmp_path / "r1") == 1
    r2 = _cache_pipeline().run(seed=1, run_dir=tmp_path / "r2", cache_dir=cache)
    assert (r2.cache_hits, r2.cache_misses) == (2, 0) and _calls(tmp_path / "r2") == 0
    assert r2["total.total"] == r1["total.total"]
    assert r2.metrics["total"] == r1.metrics["total"]  # metrics of a cached stage are replayed
    assert r2.timings["make"]["cache"] == "hit"
    # a config change misses at make; its output changes, so total misses too (an input change)
    r3 = _cache_pipeline(n=5).run(seed=1, run_dir=tmp_path / "r3", cache_dir=cache)
    assert (r3.cache_hits, r3.cache_misses) == (0, 2)
    # cache=false recomputes every node (and refreshes the stored entries)
    r4 = _cache_pipeline(label="a").run(seed=1, run_dir=tmp_path / "r4", cache_dir=cache, cache=False)
    assert (r4.cache_hits, r4.cache_misses) == (0, 2) and _calls(tmp_path / "r4") == 1
    # seeded stage: another seed is another key
    r5 = _cache_pipeline().run(seed=2, run_dir=tmp_path / "r5", cache_dir=cache)
    assert r5.cache_misses == 2 and r5["total.total"] != r1["total.total"]


def test_per_node_cache_false_and_undigestable_inputs(tmp_path):
    cache = tmp_path / "cache"
    p = lambda: Pipeline({"make": StageNode("enginetest.make", cache=False),  # noqa: E731
                          "h": StageNode("enginetest.handle"),
                          "u": StageNode("enginetest.use_handle", inputs={"handle": "h.handle"})})
    p().run(run_dir=tmp_path / "a", cache_dir=cache)
    r = p().run(run_dir=tmp_path / "b", cache_dir=cache)
    assert r.cache_hits == 0 and _calls(tmp_path / "b") == 1
    assert r.timings["u"]["cache"] == "uncacheable" and r.timings["h"]["cache"] == "off"
    assert r["u.ok"] is True


def test_corrupt_cache_entry_is_not_reused(tmp_path):
    cache = tmp_path / "cache"
    r1 = _cache_pipeline().run(run_dir=tmp_path / "r1", cache_dir=cache)
    entries = sorted(cache.glob("*/*.entry"))
    assert len(entries) == 2
    for e in entries:  # a torn write: the tail of the file is missing
        e.write_bytes(e.read_bytes()[:-7])
    r2 = _cache_pipeline().run(run_dir=tmp_path / "r2", cache_dir=cache)
    assert (r2.cache_hits, r2.cache_misses) == (0, 2) and _calls(tmp_path / "r2") == 1
    assert r2["total.total"] == r1["total.total"]


KILL_SCRIPT = textwrap.dedent("""
    import os, signal, sys
    sys.path.insert(0, sys.argv[1])
    import engine_toy_stages
    from brickcraft import atomic
    from brickcraft.engine import cache as cache_mod
    from brickcraft.engine import Pipeline, StageNode

    def dying_write(path, data, **kw):  # killed after half the entry reached its temporary file
        atomic.temp_path(path).write_bytes(data[: len(data) // 2])
        os.kill(os.getpid(), signal.SIGKILL)

    cache_mod.atomic_write_bytes = dying_write
    Pipeline({"make": StageNode("enginetest.make")}).run(run_dir=sys.argv[2], cache_dir=sys.argv[3])
""")


def test_artifact_killed_mid_write_is_not_reused(tmp_path):
    cache = tmp_path / "cache"
    script = tmp_path / "kill.py"
    script.write_text(KILL_SCRIPT)
    proc = subprocess.run([sys.executable, str(script), str(Path(toy.__file__).parent), str(tmp_path / "r1"),
                           str(cache)], capture_output=True, text=True, timeout=120)
    assert proc.returncode == -9, proc.stderr
    assert _calls(tmp_path / "r1") == 1
    assert not [e for e in cache.rglob("*.entry") if not e.name.startswith(".")]
    (stray,) = cache.rglob(".*.tmp-*")  # only a hidden temporary naming the dead process remains
    r2 = Pipeline({"make": StageNode("enginetest.make")}).run(run_dir=tmp_path / "r2", cache_dir=cache)
    assert (r2.cache_hits, r2.cache_misses) == (0, 1) and _calls(tmp_path / "r2") == 1
    assert not stray.exists()  # swept by the next write into that folder
    r3 = Pipeline({"make": StageNode("enginetest.make")}).run(run_dir=tmp_path / "r3", cache_dir=cache)
    assert r3.cache_hits == 1


def test_cache_roundtrip_and_checksum(tmp_path):
    c = Cache(tmp_path)
    c.put("ab" * 32, {"x": np.arange(3)})
    assert np.array_equal(c.get("ab" * 32)["x"], np.arange(3))
    p = c.path("ab" * 32)
    blob = bytearray(p.read_bytes())
    blob[-1] ^= 0xFF
    p.write_bytes(bytes(blob))
    assert c.get("ab" * 32) is None
    assert c.get("cd" * 32) is None


@dataclasses.dataclass
class _DC:
    a: int
    b: np.ndarray


class _WithDigest:
    def __init__(self, v):
        self.v = v

    def digest(self):
        return self.v


def test_digest_distinguishes_types_and_content():
    assert digest(1) != digest(1.0) != digest(True) != digest("1")
    assert digest([1, 2]) != digest((1, 2))
    assert digest({"a": 1, "b": 2}) == digest({"b": 2, "a": 1})
    assert digest(np.zeros(3, np.float32)) != digest(np.zeros(3, np.float64))
    assert digest(np.zeros((2, 3))) != digest(np.zeros((3, 2)))
    assert digest(_DC(1, np.arange(3))) == digest(_DC(1, np.arange(3)))
    assert digest(_DC(1, np.arange(3))) != digest(_DC(1, np.arange(4)))
    assert digest(Path("a/b")) == digest(Path("a/b")) != digest("a/b")
    assert digest(_WithDigest(3)) == digest(_WithDigest(3)) != digest(_WithDigest(4))
    assert digest(np.float64(2.5)) == digest(np.asarray(2.5))
    with pytest.raises(UndigestableError):
        digest(object())
    with pytest.raises(UndigestableError):
        digest({"f": lambda: 0})


def test_run_context_folders(tmp_path):
    r = _map_pipeline(2).run(run_dir=tmp_path)
    assert r.run_dir == tmp_path
    assert not (tmp_path / "draws").exists()  # folders are made only when a stage asks for ctx.run_dir
    Pipeline({"make": StageNode("enginetest.make")}).run(run_dir=tmp_path / "x")
    assert (tmp_path / "x" / "make").is_dir()


def test_failure_inside_a_map_names_item_and_node(tmp_path):
    p = Pipeline({"items": StageNode("enginetest.items", config={"n": 2}),
                  "m": MapNode(over="items.items", item="i", body={"f": StageNode("enginetest.fail")},
                               out={"x": "f.never"})})
    with pytest.raises(StageFailed,
                       match=r"node 'm/f' failed: RuntimeError: boom from the toy stage \(map 'm' item 0\)"):
        p.run(run_dir=tmp_path)


def test_cache_salt_changes_the_key(tmp_path):
    data = tmp_path / "data.txt"

    class Reader(toy.Stage):
        version = "1"
        seeded = False
        outputs = {"text": str}
        calls = 0

        @dataclasses.dataclass
        class Config:
            path: str = ""

        def run(self, ctx):
            type(self).calls += 1
            return {"text": Path(self.config.path).read_text()}

        def cache_salt(self):
            return Path(self.config.path).read_bytes()

    Reader.name = "test.reader"
    mk = lambda: Pipeline({"r": StageNode(Reader, config={"path": str(data)})})  # noqa: E731
    data.write_text("one")
    assert mk().run(run_dir=tmp_path / "a", cache_dir=tmp_path / "c")["r.text"] == "one"
    assert mk().run(run_dir=tmp_path / "b", cache_dir=tmp_path / "c").cache_hits == 1
    data.write_text("two")
    r = mk().run(run_dir=tmp_path / "d", cache_dir=tmp_path / "c")
    assert r["r.text"] == "two" and r.cache_misses == 1 and Reader.calls == 2


def test_recipe_options_node_overrides_and_engine_keys(project):
    from brickcraft.engine import load_recipe, run_recipe

    project("stages/maker/small.yaml", "_stage_: enginetest.make\nn: 2\nlabel: s\n")
    path = project("recipes/r.yaml", """
        defaults: [{maker: small}, _self_]
        pipeline:
          make: {uses: maker, config: {n: 6}}
          items: {stage: enginetest.items}
          m:
            map: {over: items.items, item: i}
            body: {d: {stage: enginetest.draw, in: {item: i}}}
            out: {v: d.value}
    """)
    rec = load_recipe(path, ["seed=5", "executor=process", "+extra.key=1"])
    node = rec.pipeline.nodes["make"]
    assert node._config.n == 6 and node._config.label == "s" and node.option == "maker/small"
    assert rec.cfg.seed == 5 and rec.cfg.executor == "process" and rec.cfg.extra.key == 1
    (res,) = run_recipe(path, ["seed=5", "hydra.run.dir=outputs/x"])
    assert len(res["make.blob"].data) == 6
    assert res["m.v"][1] == pytest.approx(1 + float(np.random.default_rng(derive_seed(5, 1)).random()))
    assert (project.root / "outputs/x/make").is_dir()


def test_output_port_typed_any_accepts_any_value(tmp_path):
    from typing import Any

    from brickcraft.engine import Stage

    class AnyOut(Stage):
        outputs = {"state": Any}

        def run(self, ctx):
            return {"state": {"anything": 1}}

    res = Pipeline({"a": StageNode(AnyOut)}).run(seed=0, run_dir=tmp_path, cache=False)
    assert res["a.state"] == {"anything": 1}
