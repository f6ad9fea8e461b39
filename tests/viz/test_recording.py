import numpy as np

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
