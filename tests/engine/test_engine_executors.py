"""Serial, process and Ray executors give identical results for the same seeds."""

from __future__ import annotations

import os

import pytest

from brickcraft.engine import MapNode, Pipeline, StageNode, get_executor


def _pipeline(executor: str) -> Pipeline:
    return Pipeline({
        "items": StageNode("enginetest.items", config={"n": 6}),
        "draws": MapNode(over="items.items", item="i", inputs={"off": "goal.value"}, executor=executor, workers=2,
                         body={"d": StageNode("enginetest.draw", inputs={"item": "i", "offset": "off"}),
                               "make": StageNode("enginetest.make", config={"n": 3}),
                               "t": StageNode("enginetest.total", inputs={"blob": "make.blob"})},
                         out={"values": "d.value", "pids": "d.pid", "totals": "t.total"}),
        "goal": StageNode("util.power", config={"exponent": 1.0}, inputs={"x": {"value": 3.0}}),
    })


def test_unknown_executor():
    with pytest.raises(ValueError, match="unknown executor 'gpu'"):
        get_executor("gpu")


def test_serial_and_process_identical(tmp_path):
    serial = _pipeline("serial").run(seed=11, run_dir=tmp_path / "s", cache_dir=tmp_path / "c1")
    proc = _pipeline("process").run(seed=11, run_dir=tmp_path / "p", cache_dir=tmp_path / "c2")
    assert proc["draws.values"] == serial["draws.values"]
    assert proc["draws.totals"] == serial["draws.totals"]
    assert len(set(serial["draws.totals"])) == 6  # per-item seeds differ
    assert set(serial["draws.pids"]) == {os.getpid()}
    assert os.getpid() not in set(proc["draws.pids"])
    # body nodes of a map are cached per item, also from worker processes
    assert proc.cache_misses == 14 and proc.timings["draws/make"]["calls"] == 6
    again = _pipeline("process").run(seed=11, run_dir=tmp_path / "p2", cache_dir=tmp_path / "c2")
    assert again.cache_hits == 14 and again["draws.totals"] == serial["draws.totals"]


def test_ray_identical(tmp_path):
    ray = pytest.importorskip("ray")
    started_here = not ray.is_initialized()
    serial = _pipeline("serial").run(seed=5, run_dir=tmp_path / "s")
    ray_r = _pipeline("ray").run(seed=5, run_dir=tmp_path / "r")
    assert ray_r["draws.values"] == serial["draws.values"]
    assert ray_r["draws.totals"] == serial["draws.totals"]
    assert os.getpid() not in set(ray_r["draws.pids"])
    if started_here:
        ray.shutdown()
