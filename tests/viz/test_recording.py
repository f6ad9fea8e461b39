import os
import stat

import numpy as np
import pytest

from brickcraft.atomic import FILE_MODE
from brickcraft.viz.recording import Recorder, recorded_entities


def test_recording_roundtrip(tmp_path):
    path = tmp_path / "run.rrd"
    with Recorder(path, recording_id="t") as rec:
        for i in range(3):
            rec.set_frame(i, sim_time_s=0.1 * i)
            rec.image("cameras/workspace", np.full((8, 8, 3), i, np.uint8))
            rec.bricks("world/bricks", [[0, 0, 0.01]], [[0.016, 0.016, 0.0096]], labels=["b1"])
            rec.scalars("wrist_force", {"x": 0.0, "y": 1.0, "z": -2.0 * i})
            rec.text("plan/step", f"step {i}")
    assert path.exists() and not list(tmp_path.glob("*.tmp*"))
    ents = recorded_entities(path)
    for e in ["/cameras/workspace", "/world/bricks", "/wrist_force/z", "/plan/step"]:
        assert e in ents, (e, ents)


def test_disabled_recorder_writes_nothing(tmp_path):
    rec = Recorder(None)
    rec.image("x", np.zeros((2, 2, 3), np.uint8))
    rec.close()
    assert not rec.enabled and list(tmp_path.iterdir()) == []


def test_a_recording_interrupted_by_an_exception_leaves_nothing(tmp_path):
    path = tmp_path / "run.rrd"
    with pytest.raises(RuntimeError, match="episode crashed"):
        with Recorder(path, recording_id="t") as rec:
            rec.set_frame(0)
            rec.image("cameras/workspace", np.zeros((8, 8, 3), np.uint8))
            raise RuntimeError("episode crashed")
    assert list(tmp_path.iterdir()) == []


def test_recording_in_progress_is_a_hidden_temporary_naming_its_process(tmp_path):
    path = tmp_path / "run.rrd"
    rec = Recorder(path, recording_id="t")
    rec.image("cameras/workspace", np.zeros((8, 8, 3), np.uint8))
    (tmp,) = list(tmp_path.iterdir())
    # what a SIGKILL would leave: hidden, and named so brickcraft.atomic.sweep_stale can tell it is orphaned
    assert tmp.name.startswith(".run.rrd.tmp-") and f"-{os.getpid()}-" in tmp.name
    rec.close()
    assert list(tmp_path.iterdir()) == [path] and stat.S_IMODE(path.stat().st_mode) == FILE_MODE
