"""Stage discovery: built-ins and third-party packages through the ``brickcraft.stages`` entry-point group.

An entry point names a module (importing it registers its stages) or a Stage subclass (registered under the
entry point's name unless it registered itself)::

    [project.entry-points."brickcraft.stages"]
    mypkg = "mypkg.stages"                 # a module of @register'ed stages
    "mypkg.fancy" = "mypkg.fancy:Fancy"    # one Stage subclass
"""

from __future__ import annotations

import importlib
import logging
from importlib.metadata import entry_points

from brickcraft.engine.stage import Stage, register, registered_stages

ENTRY_POINT_GROUP = "brickcraft.stages"
_loaded = False
log = logging.getLogger("brickcraft.engine")


def load_plugins() -> None:
    """Import built-in stage modules and every entry point once.

    A plugin that fails to import is reported as a warning (naming the entry point) and skipped, so one broken
    third-party package does not disable the others.
    """
    global _loaded
    if _loaded:
        return
    _loaded = True
    importlib.import_module("brickcraft.stages_builtin")
    for ep in entry_points(group=ENTRY_POINT_GROUP):
        if ep.value == "brickcraft.stages_builtin":
            continue
        try:
            obj = ep.load()
        except Exception as exc:
            log.warning("stage plugin %r (%s) failed to load: %s: %s", ep.name, ep.value, type(exc).__name__, exc)
            continue
        # a class that registered itself on import keeps its own name
        if isinstance(obj, type) and issubclass(obj, Stage) and obj not in registered_stages().values():
            register(ep.name)(obj)


def registry() -> dict[str, type[Stage]]:
    """Every registered stage (built-ins and entry points loaded)."""
    load_plugins()
    return registered_stages()


def reset_plugins() -> None:
    """Forget that plugins were loaded (tests; a later ``registry()`` loads them again)."""
    global _loaded
    _loaded = False
