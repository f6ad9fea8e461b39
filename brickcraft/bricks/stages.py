"""Stage adapters of the bricks package: ``design.load``."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

from brickcraft.bricks.io import load_design
from brickcraft.bricks.library import BrickType
from brickcraft.bricks.model import Brick, Structure
from brickcraft.bricks.tau import SkillSet, Tau
from brickcraft.engine.codec import register_dataclass, register_dataclasses
from brickcraft.engine.stage import Stage, register
from brickcraft.paths import resolve_repo_path

# Cache codecs of the bricks artifacts (stable names; the derived brick index is rebuilt by Structure itself).
register_dataclasses("bricks", BrickType, Brick, Tau, SkillSet)
register_dataclass("bricks.Structure", Structure, exclude=("_index",))


@register("design.load")
class DesignLoad(Stage):
    """Load and validate a design file (.yaml/.yml, .ldr/.mpd, .txt BrickGPT, .json StableLego)."""

    version = "1"
    seeded = False
    cacheable = False  # reads a file: always re-read so edits are seen; downstream caches key on its value
    outputs = {"structure": Structure}
    input_files = {"path": "file"}

    @classmethod
    def resolve_input(cls, key: str, value: str) -> Path:
        """As given when it exists, else relative to the repository root (as the stage itself looks)."""
        return resolve_repo_path(value)

    @dataclass
    class Config:
        path: str = "designs/castle.yaml"

    def run(self, ctx: Any) -> dict[str, Any]:
        s = load_design(resolve_repo_path(self.config.path))
        log = getattr(ctx, "log", None)
        if log is not None:
            log.info("loaded %s: %d bricks", s.name, len(s))
        return {"structure": s}
