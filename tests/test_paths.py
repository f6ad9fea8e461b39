"""brickcraft.paths: repository-relative inputs and committed weights resolve from any working directory."""

from __future__ import annotations

from pathlib import Path

import pytest

from brickcraft import paths

ROOT = Path(__file__).resolve().parents[1]


def test_repo_root_is_this_checkout():
    assert paths.REPO_ROOT == ROOT
    assert paths.weights_dir("perception") == ROOT / "brickcraft" / "perception" / "weights"


def test_repo_relative_paths_resolve_from_another_folder(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert paths.resolve_repo_path("designs/castle.yaml") == ROOT / "designs" / "castle.yaml"
    (tmp_path / "designs").mkdir()
    (tmp_path / "designs" / "castle.yaml").write_text("mine")
    assert paths.resolve_repo_path("designs/castle.yaml") == Path("designs/castle.yaml")  # the caller's own first
    assert paths.resolve_repo_path("no/such/file.yaml") == Path("no/such/file.yaml")  # errors name what was given


def test_weights_by_file_name_and_a_clear_error(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert paths.resolve_weights("unet_seg.pt", "perception") == ROOT / "brickcraft/perception/weights/unet_seg.pt"
    assert paths.resolve_weights("brickcraft/skills/weights/policy_small_dim.pt", "skills").is_file()
    with pytest.raises(FileNotFoundError, match=r"'nope\.pt' are neither a path nor a file in .*perception"):
        paths.resolve_weights("nope.pt", "perception")


def test_portable_path_drops_the_machine_folders(tmp_path):
    assert paths.portable_path(ROOT / "brickcraft" / "perception" / "weights" / "unet_seg.pt") == \
        "brickcraft/perception/weights/unet_seg.pt"
    outside = tmp_path / "w.pt"
    assert paths.portable_path(outside) == str(outside)
