"""Fixtures for the engine tests: toy stages and a recipe folder builder."""

from __future__ import annotations

import textwrap
from pathlib import Path

import pytest

import engine_toy_stages  # noqa: F401  (registers the enginetest.* stages)


@pytest.fixture
def project(tmp_path: Path, monkeypatch: pytest.MonkeyPatch):
    """A throwaway project: ``recipes/`` and ``stages/`` under tmp_path, cwd set there.

    Returns a function ``write(relpath, text) -> Path``.
    """
    (tmp_path / "recipes").mkdir()
    (tmp_path / "stages").mkdir()
    monkeypatch.chdir(tmp_path)

    def write(rel: str, text: str) -> Path:
        p = tmp_path / rel
        p.parent.mkdir(parents=True, exist_ok=True)
        p.write_text(textwrap.dedent(text))
        return p

    write.root = tmp_path  # type: ignore[attr-defined]
    return write
