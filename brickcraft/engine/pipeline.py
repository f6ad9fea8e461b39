"""Pipelines: a :class:`~brickcraft.engine.graph.Graph` of nodes that can validate and run itself.

Build one from recipe-shaped dicts with :meth:`Pipeline.from_dict` or from node objects directly::

    p = Pipeline({
        "n": StageNode("util.range", config={"n": 4}),
        "sq": MapNode(over="n.values", item="x",
                      body={"s": StageNode("util.power", inputs={"x": "x"})}, out={"squares": "s.value"}),
        "total": StageNode("util.sum", inputs={"values": "sq.squares"}),
    })
    result = p.run(seed=0)

The node model lives in :mod:`brickcraft.engine.graph` (below validation and the runner); this module sits
above both, so no engine module imports one that imports it back.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, Mapping

from brickcraft.engine.errors import ValidationError
from brickcraft.engine.graph import Graph
from brickcraft.engine.runner import RunResult, run_pipeline
from brickcraft.engine.validate import check_pipeline


class Pipeline(Graph):
    """A top-level graph of nodes (StageNode, MapNode, LoopNode, or recipe-shaped dicts) with validate and run."""

    def validate(self, inputs: Mapping[str, Any] | None = None) -> list[ValidationError]:
        """Every problem in this pipeline (``inputs``: bare name -> type visible to it)."""
        return check_pipeline(self, dict(inputs or {}))

    def run(self, seed: int = 0, run_dir: str | Path | None = None, inputs: Mapping[str, Any] | None = None,
            **options: Any) -> RunResult:
        """Validate, then run (see :func:`brickcraft.engine.runner.run_pipeline` for ``options``)."""
        return run_pipeline(self, seed=seed, run_dir=run_dir, inputs=inputs, **options)
