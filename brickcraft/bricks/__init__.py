"""Brick library, Brick and Structure, task encoding, design I/O."""

from brickcraft.bricks.library import BRICK_TYPES, BrickType, get_brick_type
from brickcraft.bricks.model import Brick, Structure

__all__ = ["BRICK_TYPES", "BrickType", "Brick", "Structure", "get_brick_type"]
