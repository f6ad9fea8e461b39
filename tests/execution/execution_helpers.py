"""Plain helpers of the closed-loop tests (a uniquely named module: ``conftest`` clashes across test folders)."""

from __future__ import annotations

from brickcraft.bricks.model import Brick, Structure

PYRAMID = [(0, 0, 0), (2, 0, 0), (4, 0, 0), (1, 0, 1), (3, 0, 1), (2, 0, 2)]
PYRAMID_ORDER = [("b0", None), ("b1", "b0"), ("b2", "b1"), ("b3", "b0"), ("b4", "b3"), ("b5", "b3")]


def row(positions, name="s", type_="duplo_2x2") -> Structure:
    return Structure(tuple(Brick.make(f"b{i}", type_, p) for i, p in enumerate(positions)), name=name)
