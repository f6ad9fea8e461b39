"""Bad policy checkpoint files: each gets one message naming the file and what was expected; nothing runs."""

from __future__ import annotations

import os
import stat
from pathlib import Path

import pytest
import torch
from diffusion_synth import tiny_config

from brickcraft.checkpoint_io import CheckpointError, CheckpointNotFound
from brickcraft.skills.diffusion import DiffusionPolicy, load_checkpoint, read_checkpoint, save_checkpoint

PACKAGE = Path(__file__).resolve().parents[3] / "brickcraft"
POLICIES = sorted((PACKAGE / "skills" / "weights").glob("*.pt"))
UNET = PACKAGE / "perception" / "weights" / "unet_seg.pt"


@pytest.fixture(scope="module")
def saved(tmp_path_factory) -> Path:
    return save_checkpoint(DiffusionPolicy(tiny_config()), tmp_path_factory.mktemp("ckpt") / "p.pt")


@pytest.mark.parametrize("path", POLICIES, ids=lambda p: p.name)
def test_the_committed_policy_checkpoints_still_load(path):
    assert load_checkpoint(path).config.variant in ("brickcraft", "gi_dp")


def _expect(exc: pytest.ExceptionInfo, path: Path, problem: str) -> None:
    msg = str(exc.value)
    assert str(path) in msg and problem in msg and "expected a diffusion-policy checkpoint" in msg, msg
    assert exc.value.bad_input


def test_an_empty_file(tmp_path):
    p = tmp_path / "empty.pt"
    p.write_bytes(b"")
    with pytest.raises(CheckpointError) as err:  # was: EOFError with no message
        load_checkpoint(p)
    _expect(err, p, "empty file (0 bytes)")


def test_a_u_net_checkpoint_where_a_policy_is_expected():
    with pytest.raises(CheckpointError) as err:
        load_checkpoint(UNET)
    _expect(err, UNET, "this is a U-Net segmenter checkpoint")


@pytest.mark.parametrize("content, problem", [
    (b"pipeline:\n  plan: {stage: design.load}\n", "not a PyTorch checkpoint"),   # was: KeyError: 101
    (bytes(range(256)) * 4, "not a PyTorch checkpoint"),
])
def test_a_file_that_is_not_a_torch_checkpoint(tmp_path, content, problem):
    p = tmp_path / "policy.pt"
    p.write_bytes(content)
    with pytest.raises(CheckpointError) as err:
        read_checkpoint(p)
    _expect(err, p, problem)


def test_a_truncated_checkpoint(saved, tmp_path):
    p = tmp_path / "cut.pt"
    p.write_bytes(saved.read_bytes()[:4000])
    with pytest.raises(CheckpointError) as err:  # was: RuntimeError from the zip reader
        load_checkpoint(p)
    _expect(err, p, "truncated")


def test_a_missing_file_is_also_a_file_not_found_error(tmp_path):
    p = tmp_path / "nowhere.pt"
    with pytest.raises(CheckpointNotFound) as err:
        load_checkpoint(p)
    assert isinstance(err.value, FileNotFoundError)
    _expect(err, p, "no such file")


def test_weights_that_do_not_fit_the_config(saved, tmp_path):
    payload = torch.load(saved, weights_only=True)
    payload["state_dict"].pop(next(iter(payload["state_dict"])))
    p = tmp_path / "holes.pt"
    torch.save(payload, p)
    with pytest.raises(CheckpointError) as err:  # was: RuntimeError: Error(s) in loading state_dict
        load_checkpoint(p)
    _expect(err, p, "its weights do not fit the policy")


class _Plant:
    """Unpickling this would create a file: a weights-only load must refuse it unread."""

    def __init__(self, target: Path) -> None:
        self.target = str(target)

    def __reduce__(self):
        return (Path.touch, (Path(self.target),))


def test_a_checkpoint_that_names_code_is_refused_without_running_it(tmp_path):
    planted = tmp_path / "planted"
    p = tmp_path / "evil.pt"
    torch.save({"format": "brickcraft.diffusion_policy/1", "config": {}, "x": _Plant(planted)}, p)
    with pytest.raises(CheckpointError) as err:
        load_checkpoint(p)
    _expect(err, p, "it names Python objects")
    assert not planted.exists()


def test_a_saved_checkpoint_gets_the_usual_permissions(saved):
    umask = os.umask(0)
    os.umask(umask)
    assert stat.S_IMODE(saved.stat().st_mode) == 0o666 & ~umask  # was 0600 (mkstemp's mode)
    assert [p.name for p in saved.parent.iterdir()] == ["p.pt"]


@pytest.mark.parametrize("which", ["empty", "u-net"])
def test_the_cli_reports_a_bad_checkpoint_as_bad_input(tmp_path, monkeypatch, capsys, which):
    """``brickcraft run recipes/bench_policy.yaml checkpoint=...``: one line naming the file, exit 2 (was 1)."""
    from brickcraft.cli import main

    bad = tmp_path / "empty.pt"
    bad.write_bytes(b"")
    if which == "u-net":
        bad = UNET
    monkeypatch.chdir(PACKAGE.parent)
    rc = main(["run", "recipes/bench_policy.yaml", f"checkpoint={bad}", f"hydra.run.dir={tmp_path / 'run'}"])
    err = capsys.readouterr().err
    assert rc == 2, err
    line = [x for x in err.splitlines() if x.startswith("error:")]
    assert len(line) == 1 and str(bad) in line[0] and "expected a diffusion-policy checkpoint" in line[0]
