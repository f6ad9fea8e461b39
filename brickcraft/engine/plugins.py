"""Stage discovery: built-ins and third-party packages through the ``brickcraft.stages`` entry-point group.

An entry point names a module (importing it registers its stages) or a Stage subclass.
"""

from __future__ import annotations

import importlib
from importlib.metadata import entry_points

ENTRY_POINT_GROUP = "brickcraft.stages"
_loaded = False


def load_plugins() -> None:
    """Import built-in stage modules and every entry point once."""
    global _loaded
    if _loaded:
        return
    _loaded = True
    importlib.import_module("brickcraft.stages_builtin")
    for ep in entry_points(group=ENTRY_POINT_GROUP):
        if ep.value == "brickcraft.stages_builtin":
            continue
        ep.load()
