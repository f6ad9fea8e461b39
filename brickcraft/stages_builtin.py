"""Imports every built-in stage module so its stages register."""

import importlib

# Each domain package keeps its engine adapters in `stages.py`; a package without one is skipped.
_MODULES = [
    "brickcraft.engine.builtin_stages",
    "brickcraft.bricks.stages",
    "brickcraft.reasoning.stages",
    "brickcraft.perception.stages",
    "brickcraft.skills.stages",
    "brickcraft.execution.stages",
    "brickcraft.data.stages",
    "brickcraft.evaluation.stages",
]

for _name in _MODULES:
    try:
        importlib.import_module(_name)
    except ModuleNotFoundError as exc:  # only a missing module itself is tolerated, not its broken imports
        if exc.name != _name:
            raise
