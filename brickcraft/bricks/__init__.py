"""Brick library, Brick and Structure, task encoding, design I/O."""

from brickcraft.bricks.library import BRICK_TYPES, BrickType, get_brick_type
from brickcraft.bricks.model import Brick, Structure
from brickcraft.bricks.tau import SkillSet, Tau, get_skill_set, skill_name
from brickcraft.bricks.validate import DesignError, build_structure, validate_structure

__all__ = ["BRICK_TYPES", "BrickType", "Brick", "Structure", "get_brick_type", "Tau", "SkillSet",
           "get_skill_set", "skill_name", "DesignError", "build_structure", "validate_structure"]
