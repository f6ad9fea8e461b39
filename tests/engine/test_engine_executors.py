"""Serial, process and Ray executors give identical results for the same seeds."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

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


def test_ray_connects_to_a_running_cluster_when_told_where():
    from brickcraft.engine.executors import ray_init_kwargs

    local = ray_init_kwargs(4, env={})
    assert local["num_cpus"] == 4 and "address" not in local
    assert next(p for p in sys.path if p) in local["runtime_env"]["env_vars"]["PYTHONPATH"]
    cluster = ray_init_kwargs(4, env={"RAY_ADDRESS": "ray://head:10001"})
    # a cluster brings its own CPUs and installs: no num_cpus (Ray refuses it there), no local path
    assert cluster["address"] == "ray://head:10001"
    assert "num_cpus" not in cluster and "runtime_env" not in cluster


# --- workers die with their parent ---------------------------------------------------------------------------------
_HERE = Path(__file__).resolve().parent

_ORPHAN_SCRIPT = """
import sys
sys.path.insert(0, {here!r})
import engine_toy_stages, engine_worker_stages  # noqa: F401  (register the toy stages)
from brickcraft.engine import MapNode, Pipeline, StageNode

Pipeline({{
    "items": StageNode("enginetest.items", config={{"n": 4}}),
    "slow": MapNode(over="items.items", item="i", executor="process", workers=2,
                    body={{"s": StageNode("enginetest.sleep", inputs={{"item": "i"}},
                                         config={{"pid_dir": {pid_dir!r}, "seconds": 60.0}})}},
                    out={{"pids": "s.pid"}}),
}}).run(seed=0, run_dir={run_dir!r})
"""


def _running(pid: int) -> bool:
    """Whether ``pid`` runs (a zombie waiting for init to reap it counts as gone)."""
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    try:
        return Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0] not in ("Z", "X")
    except OSError:
        return True


def _wait_for(cond, seconds: float) -> bool:
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        if cond():
            return True
        time.sleep(0.05)
    return cond()


@pytest.mark.skipif(sys.platform == "win32", reason="SIGKILL")
def test_process_workers_die_when_their_parent_is_killed(tmp_path):
    pid_dir = tmp_path / "pids"
    pid_dir.mkdir()
    script = _ORPHAN_SCRIPT.format(here=str(_HERE), pid_dir=str(pid_dir), run_dir=str(tmp_path / "run"))
    parent = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    pids: list[int] = []
    try:
        assert _wait_for(lambda: len(list(pid_dir.iterdir())) >= 2 or parent.poll() is not None, 10.0), \
            "the two workers did not start within 10 s"
        assert parent.poll() is None, parent.stderr.read().decode()[-2000:]
        pids = [int(p.name) for p in pid_dir.iterdir()]
        assert parent.pid not in pids and len(pids) == 2
        parent.kill()  # SIGKILL: no atexit, no pool shutdown
        parent.wait()
        assert _wait_for(lambda: not any(_running(p) for p in pids), 3.0), \
            f"orphaned workers still running: {[p for p in pids if _running(p)]}"
    finally:
        if parent.poll() is None:
            parent.kill()
            parent.wait()
        for p in pids:  # only the workers this test started
            if _running(p):
                os.kill(p, signal.SIGKILL)


_WATCHED_CHILD = """
import sys, time
from brickcraft.engine.executors import die_with_parent
die_with_parent({ppid}, pdeathsig=False, interval=0.1)
print("armed", flush=True)
time.sleep(60)
"""

_MIDDLE = """
import subprocess, sys, time, os
child = subprocess.Popen([sys.executable, "-c", sys.argv[1].format(ppid=os.getpid())], stdout=subprocess.PIPE)
assert child.stdout.readline().strip() == b"armed"
print(child.pid, flush=True)
time.sleep(60)
"""


@pytest.mark.skipif(sys.platform == "win32", reason="SIGKILL")
def test_parent_watch_without_the_death_signal(tmp_path):
    """The portable fallback alone (no PR_SET_PDEATHSIG): the orphan notices its parent changed and exits."""
    middle = subprocess.Popen([sys.executable, "-c", _MIDDLE, _WATCHED_CHILD], stdout=subprocess.PIPE)
    child = 0
    try:
        child = int(middle.stdout.readline())
        assert _running(child)
        middle.kill()
        middle.wait()
        assert _wait_for(lambda: not _running(child), 3.0), "the watched child outlived its parent"
    finally:
        if middle.poll() is None:
            middle.kill()
            middle.wait()
        if child and _running(child):
            os.kill(child, signal.SIGKILL)


# --- bad input raised in a worker stays bad input (the CLI exits 2 for it) ------------------------------------------
@pytest.mark.parametrize("executor", ["serial", "process"])
def test_bad_input_from_a_map_item_is_reported_as_bad_input(tmp_path, executor):
    import engine_worker_stages  # noqa: F401  (registers enginetest.reject)

    from brickcraft.engine.errors import StageFailed

    def run(**config: int) -> StageFailed:
        p = Pipeline({
            "items": StageNode("enginetest.items", config={"n": 3}),
            "check": MapNode(over="items.items", item="i", executor=executor, workers=2,
                             body={"r": StageNode("enginetest.reject", inputs={"item": "i"}, config=config)},
                             out={"oks": "r.ok"}),
        })
        with pytest.raises(StageFailed) as err:
            p.run(seed=0, run_dir=tmp_path / "run")
        return err.value

    bad = run(bad=2)
    assert bad.bad_input and bad.node == "check/r" and "not a checkpoint" in str(bad) and "item 2" in str(bad)
    bug = run(bug=1)
    assert not bug.bad_input and "a bug" in str(bug)


def test_bad_input_from_a_top_level_stage_is_reported_as_bad_input(tmp_path):
    import engine_worker_stages  # noqa: F401

    from brickcraft.engine.errors import StageFailed

    p = Pipeline({"r": StageNode("enginetest.reject", inputs={"item": {"value": 5}}, config={"bad": 5})})
    with pytest.raises(StageFailed) as err:
        p.run(seed=0, run_dir=tmp_path / "run")
    assert err.value.bad_input and err.value.node == "r"


def test_a_nested_map_that_dispatches_to_workers_reports_progress():
    from brickcraft.engine.runner import shows_progress

    assert shows_progress(False, None, "serial")  # top level
    assert shows_progress(False, 3, "process") and shows_progress(False, 0, "ray")  # nested, own workers
    assert not shows_progress(False, 3, "serial")  # nested, run inline in the item: the outer map reports
    assert not shows_progress(True, None, "process")  # inside a loop body: once per cycle would flood the log
