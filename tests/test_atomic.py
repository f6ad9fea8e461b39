"""brickcraft.atomic: whole files or none, usual permissions, no temporaries left behind."""

from __future__ import annotations

import os
import stat
import subprocess
import sys

import numpy as np
import pytest

from brickcraft import atomic


def _mode(p) -> int:
    return stat.S_IMODE(os.stat(p).st_mode)


def test_written_file_has_umask_permissions_not_0600(tmp_path):
    p = atomic.atomic_write_text(tmp_path / "plan.json", "{}")
    assert p.read_text() == "{}"
    assert _mode(p) == atomic.FILE_MODE
    assert atomic.FILE_MODE != 0o600  # the test machine's umask (022) gives 0644


def test_failed_writer_leaves_old_file_and_no_temporary(tmp_path):
    target = tmp_path / "a.npz"
    atomic.atomic_savez(target, x=np.arange(3))

    def broken(tmp):
        tmp.write_bytes(b"half")
        raise RuntimeError("disk full")

    with pytest.raises(RuntimeError):
        atomic.atomic_save(target, broken)
    assert np.load(target, allow_pickle=False)["x"].tolist() == [0, 1, 2]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.npz"]


def test_writer_that_writes_nothing_is_an_error(tmp_path):
    with pytest.raises(FileNotFoundError):
        atomic.atomic_save(tmp_path / "x.png", lambda tmp: None)
    assert not (tmp_path / "x.png").exists()


def test_temporary_keeps_suffix_and_is_hidden(tmp_path):
    t = atomic.temp_path(tmp_path / "step_01.png")
    assert t.name.startswith(".step_01.png.tmp-") and t.suffix == ".png"


def test_sweep_removes_dead_writers_temporaries_only(tmp_path):
    dead = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"], capture_output=True, text=True)
    dead_pid = int(dead.stdout)
    stale = tmp_path / f".run.rrd.tmp-{dead_pid}-0123abcd.rrd"
    live = tmp_path / f".run.rrd.tmp-{os.getpid()}-89abcdef.rrd"
    keep = tmp_path / "run.rrd"
    for p in (stale, live, keep):
        p.write_bytes(b"x")
    removed = atomic.sweep_stale(tmp_path)
    assert removed == [stale]
    assert live.exists() and keep.exists() and not stale.exists()
