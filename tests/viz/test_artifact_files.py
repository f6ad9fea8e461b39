"""Picture writers outside matplotlib: whole files with the usual permissions, no temporaries left."""

import os
import stat

import numpy as np
import pytest

from brickcraft.atomic import FILE_MODE
from brickcraft.perception.sheet import save_png


def test_save_png_gives_the_usual_permissions_and_leaves_no_temporary(tmp_path):
    path = save_png(tmp_path / "sheets" / "step_00.png", np.zeros((4, 6, 3), np.uint8))
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert stat.S_IMODE(os.stat(path).st_mode) == FILE_MODE  # not mkstemp's 0600
    assert os.listdir(path.parent) == ["step_00.png"]


def test_save_png_that_cannot_encode_writes_nothing(tmp_path):
    with pytest.raises(Exception):
        save_png(tmp_path / "bad.png", np.zeros((0, 0, 3), np.uint8))
    assert list(tmp_path.iterdir()) == []


def test_step_strip_is_written_whole_under_its_name_only(tmp_path):
    from types import SimpleNamespace

    from brickcraft.sim.record import EpisodeRecorder

    er = EpisodeRecorder(None, image_every=0, steps_dir=tmp_path / "steps")
    world = SimpleNamespace(render=lambda name: SimpleNamespace(rgb=np.full((4, 4, 3), 9, np.uint8)))
    step = SimpleNamespace(step_id=3)
    er.on_step(world, step, SimpleNamespace(success=True, failure=None))
    (png,) = (tmp_path / "steps").iterdir()
    assert png.name == "step_03.png" and png.read_bytes()[:4] == b"\x89PNG"  # no .tmpPID.png beside it
    assert stat.S_IMODE(png.stat().st_mode) == FILE_MODE
