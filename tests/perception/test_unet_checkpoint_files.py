"""Bad U-Net checkpoint files: each gets one message naming the file and what was expected."""

from __future__ import annotations

from pathlib import Path

import pytest
import torch

from brickcraft.checkpoint_io import CheckpointError, CheckpointNotFound
from brickcraft.perception.unet import UNet, load_checkpoint, save_checkpoint

PACKAGE = Path(__file__).resolve().parents[2] / "brickcraft"
UNETS = sorted((PACKAGE / "perception" / "weights").glob("*.pt"))
POLICY = PACKAGE / "skills" / "weights" / "policy_small_gi_dp.pt"


@pytest.mark.parametrize("path", UNETS, ids=lambda p: p.name)
def test_the_committed_u_net_checkpoints_still_load(path):
    model, meta = load_checkpoint(path)
    assert not model.training and isinstance(meta, dict)


def _expect(exc: pytest.ExceptionInfo, path: Path, problem: str) -> None:
    msg = str(exc.value)
    assert str(path) in msg and problem in msg and "expected a U-Net segmenter checkpoint" in msg, msg
    assert exc.value.bad_input


def test_a_policy_checkpoint_where_a_u_net_is_expected():
    with pytest.raises(CheckpointError) as err:  # was: KeyError: 'channels'
        load_checkpoint(POLICY)
    _expect(err, POLICY, "this is a diffusion-policy checkpoint")


def test_an_empty_file(tmp_path):
    p = tmp_path / "seg.pt"
    p.write_bytes(b"")
    with pytest.raises(CheckpointError) as err:  # was: EOFError
        load_checkpoint(p)
    _expect(err, p, "empty file (0 bytes)")


def test_a_file_that_is_not_a_torch_checkpoint(tmp_path):
    p = tmp_path / "seg.pt"
    p.write_text("channels: [16, 32, 64]\n")
    with pytest.raises(CheckpointError) as err:
        load_checkpoint(p)
    _expect(err, p, "not a PyTorch checkpoint")


def test_a_missing_file(tmp_path):
    with pytest.raises(CheckpointNotFound) as err:
        load_checkpoint(tmp_path / "none.pt")
    _expect(err, tmp_path / "none.pt", "no such file")


def test_weights_that_do_not_fit_the_declared_architecture(tmp_path):
    p = tmp_path / "seg.pt"
    save_checkpoint(UNet((8, 16)), p)
    blob = torch.load(p, weights_only=True)
    assert blob["format"] == "brickcraft.unet_segmenter/1"
    blob["channels"] = [8, 16, 32]
    torch.save(blob, p)
    with pytest.raises(CheckpointError) as err:  # was: RuntimeError: Error(s) in loading state_dict
        load_checkpoint(p)
    _expect(err, p, "its weights do not fit the U-Net it declares")
