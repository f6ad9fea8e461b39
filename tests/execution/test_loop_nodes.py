"""The closed loop as recipe nodes (recipes/castle.yaml) against the same loop in one node (castle_opaque.yaml)."""

from __future__ import annotations

import json
import textwrap
from pathlib import Path

import pytest

from brickcraft.engine.graph import LoopNode
from brickcraft.engine.recipe import load_recipe, run_recipe

REPO = Path(__file__).resolve().parents[2]

def _timing(key: str) -> bool:
    """Keys that measure time (or the cache), not behaviour."""
    return key.endswith(("_s", "_ms")) or key.startswith("cache/")

#: one plan step after the hand-placed first brick (a stack): small enough to run both layouts twice
TWO = textwrap.dedent("""\
    name: two
    baseplate: [24, 24]
    bricks:
      - {id: b1, type: duplo_2x2, pos: [0, 0, 0], rot: 0, color: yellow}
      - {id: b2, type: duplo_2x2, pos: [0, 0, 1], rot: 0, color: yellow}
    """)


def _metrics(recipe: str, tmp_path: Path, tag: str, overrides: list[str]) -> dict:
    run_dir = tmp_path / tag
    run_recipe(REPO / "recipes" / recipe, ["policy=scripted", "cache=false", f"design={tmp_path / 'two.yaml'}",
                                           "sim.record=false", "sim.step_pictures=false", "seed=2",
                                           f"hydra.run.dir={run_dir}", *overrides])
    metrics = json.loads((run_dir / "metrics.json").read_text())
    return {k: v for k, v in metrics.items() if not _timing(k)}


def test_castle_composes_the_loop_as_nodes():
    rec = load_recipe(REPO / "recipes" / "castle.yaml", ["policy=scripted"])
    steps = rec.pipeline.nodes["steps"]
    assert isinstance(steps, LoopNode)
    attempts = steps.body.nodes["attempts"]
    assert isinstance(attempts, LoopNode)
    assert list(attempts.body.nodes) == ["pick", "ground", "cycles", "verify"]
    cycles = attempts.body.nodes["cycles"]
    assert isinstance(cycles, LoopNode) and list(cycles.body.nodes) == ["policy", "act", "track"]
    assert cycles.max_cycles == 200  # sim.max_cycles: the loop's bound is the runner's


@pytest.mark.parametrize("overrides", [[], ["sim.max_cycles=12", "sim.retries=1"]], ids=["ok", "retries"])
def test_node_recipe_gives_the_opaque_nodes_results(tmp_path: Path, overrides: list[str]):
    (tmp_path / "two.yaml").write_text(TWO)
    nodes = _metrics("castle.yaml", tmp_path, "nodes", overrides)
    opaque = _metrics("castle_opaque.yaml", tmp_path, "opaque", overrides)
    assert nodes == opaque
    assert nodes["privileged"] == 1 and nodes["perception/groundings"] > 0
    if overrides:  # 12 cycles are too few for the skill: every attempt fails, the step is retried, the run stops
        assert nodes["retries"] == 1 and nodes["bricks_placed"] == 1 and nodes["failures/misalignment"] == 2
    else:
        assert nodes["bricks_placed"] == 2 and nodes["retries"] == 0
