"""The BrickCraft engine: typed stages, Hydra recipes, map/loop composites, content cache, executors.

Public surface::

    Stage, register, registry          the stage contract (brickcraft.engine.stage) and registry (.plugins)
    RunContext, make_context           what ``Stage.run`` receives as ``ctx``
    Pipeline, StageNode, MapNode, LoopNode, Ref, Name, Value   programmatic pipelines
    load_recipe, validate_recipe, run_recipe, compose           recipes through Hydra
    run_pipeline, RunResult, derive_seed
    digest, Cache, cache_key           content digests and the cache
    get_executor                       serial / process / ray
    ValidationError, RecipeInvalid, RecipeLoadError, StageFailed
"""

from brickcraft.engine.cache import Cache, cache_key
from brickcraft.engine.context import RunContext, make_context
from brickcraft.engine.digest import UndigestableError, digest
from brickcraft.engine.errors import EngineError, RecipeInvalid, RecipeLoadError, StageFailed, ValidationError
from brickcraft.engine.executors import get_executor
from brickcraft.engine.graph import LoopNode, MapNode, Name, Ref, StageNode, Value
from brickcraft.engine.pipeline import Pipeline
from brickcraft.engine.plugins import registry
from brickcraft.engine.recipe import compose, load_recipe, run_recipe, validate_recipe
from brickcraft.engine.runner import RunResult, derive_seed, run_pipeline
from brickcraft.engine.stage import NoConfig, Stage, register

__all__ = [
    "Cache", "EngineError", "LoopNode", "MapNode", "Name", "NoConfig", "Pipeline", "RecipeInvalid", "RecipeLoadError",
    "Ref", "RunContext", "RunResult", "Stage", "StageFailed", "StageNode", "UndigestableError", "ValidationError",
    "Value", "cache_key", "compose", "derive_seed", "digest", "get_executor", "load_recipe", "make_context",
    "register", "registry", "run_pipeline", "run_recipe", "validate_recipe",
]
