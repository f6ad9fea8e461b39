"""Atomic figure saving: the PNG appears whole, or not at all."""

import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import pytest  # noqa: E402

from brickcraft.viz.figures import save_figure  # noqa: E402


def test_save_figure_writes_a_readable_png_and_closes_the_figure(tmp_path):
    fig, ax = plt.subplots()
    ax.plot([0, 1], [1, 0])
    path = save_figure(fig, tmp_path / "sub" / "a.png", dpi=50)
    assert path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and oct(os.stat(path).st_mode & 0o777) == "0o644"
    assert not plt.fignum_exists(fig.number) and os.listdir(path.parent) == ["a.png"]


def test_a_failed_save_leaves_neither_the_file_nor_a_temporary(tmp_path):
    fig, _ = plt.subplots()
    with pytest.raises(ValueError):
        save_figure(fig, tmp_path / "b.png", format="no-such-format")
    assert os.listdir(tmp_path) == [] and not plt.fignum_exists(fig.number)
