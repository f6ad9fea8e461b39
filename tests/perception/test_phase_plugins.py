"""Perception phases are registered stages: one from another installed package is swapped into the castle
recipe by an override and called in the loop; a stage whose ports do not fit is refused before the run."""

from __future__ import annotations

import json
import sys
import textwrap
from pathlib import Path

import pytest

from brickcraft.engine import plugins, registry
from brickcraft.engine.recipe import load_recipe, run_recipe
from brickcraft.engine.errors import RecipeInvalid
from brickcraft.engine.stage import unregister

REPO = Path(__file__).resolve().parents[2]

# A third-party package: a segmenter that wraps the colour segmenter and counts its calls in a marker file.
PLUGIN = '''
import os
from brickcraft.engine import Stage, register
from brickcraft.perception.segmentation import ColorConfig, segment_color
from brickcraft.perception.types import EntityMasks
from brickcraft.sim.camera import Frame


@register("minepkg.segmenter")
class MineSegmenter(Stage):
    """The colour segmenter, counting its calls."""

    seeded = False
    inputs = {"frame": Frame}
    outputs = {"masks": EntityMasks}
    Config = ColorConfig

    def run(self, ctx, frame):
        with open(os.environ["MINEPKG_MARKER"], "a") as f:
            f.write("x")
        return {"masks": segment_color(frame.rgb, self.config)}


@register("minepkg.wrong")
class WrongSegmenter(Stage):
    """Ports of an overlay, not of a segmenter."""

    inputs = {"frame": Frame, "masks": EntityMasks}
    outputs = {"picture": Frame}

    def run(self, ctx, frame, masks):
        return {"picture": frame}
'''


@pytest.fixture
def plugin(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    """``minepkg`` installed on sys.path with a dist-info declaring its ``brickcraft.stages`` entry point, and a
    project folder whose ``stages/`` holds the repository's options plus ``segmentation/mine.yaml``."""
    site = tmp_path / "site"
    (site / "minepkg").mkdir(parents=True)
    (site / "minepkg" / "__init__.py").write_text("")
    (site / "minepkg" / "stages.py").write_text(PLUGIN)
    dist = site / "minepkg-0.1.dist-info"
    dist.mkdir()
    (dist / "METADATA").write_text("Metadata-Version: 2.1\nName: minepkg\nVersion: 0.1\n")
    (dist / "entry_points.txt").write_text("[brickcraft.stages]\nminepkg = minepkg.stages\n")
    monkeypatch.syspath_prepend(str(site))
    monkeypatch.setenv("MINEPKG_MARKER", str(tmp_path / "calls.txt"))

    proj = tmp_path / "proj"
    (proj / "recipes").mkdir(parents=True)
    (proj / "stages").mkdir()
    (proj / "recipes" / "castle.yaml").write_text((REPO / "recipes" / "castle.yaml").read_text())
    for group in (REPO / "stages").iterdir():  # the repository's options; segmentation gets one more
        if group.is_dir() and group.name != "segmentation":
            (proj / "stages" / group.name).symlink_to(group, target_is_directory=True)
    seg = proj / "stages" / "segmentation"
    seg.mkdir()
    for f in (REPO / "stages" / "segmentation").glob("*.yaml"):
        (seg / f.name).write_text(f.read_text())
    (seg / "mine.yaml").write_text("_stage_: minepkg.segmenter\nmin_area_px: 4\n")
    (seg / "wrong.yaml").write_text("_stage_: minepkg.wrong\n")
    (proj / "one_step.yaml").write_text(textwrap.dedent("""\
        name: one_step
        baseplate: [24, 24]
        bricks:
          - {id: b1, type: duplo_2x2, pos: [0, 0, 0], rot: 0, color: yellow}
          - {id: b2, type: duplo_2x2, pos: [2, 0, 0], rot: 0, color: yellow}
        """))
    monkeypatch.chdir(proj)
    plugins.reset_plugins()
    yield proj
    for name in ("minepkg.segmenter", "minepkg.wrong"):
        unregister(name)
    for mod in ("minepkg.stages", "minepkg"):  # the next test imports it afresh through the entry point
        sys.modules.pop(mod, None)
    plugins.reset_plugins()


def test_plugin_segmenter_is_swapped_into_castle_and_called(plugin: Path, tmp_path: Path):
    assert "minepkg.segmenter" in registry()  # found through the entry point, not imported by the test
    run_dir = tmp_path / "run"
    run_recipe(plugin / "recipes" / "castle.yaml",
               ["policy=scripted", "segmentation=mine", "tracking=reseg", "cache=false",
                f"design={plugin / 'one_step.yaml'}", "sim.record=false", "sim.step_pictures=false",
                f"hydra.run.dir={run_dir}"])
    calls = (tmp_path / "calls.txt").read_text()
    # grounding + re-segmentation every tracked cycle + the post-condition: far more than one call per step
    assert len(calls) > 10, calls
    metrics = json.loads((run_dir / "metrics.json").read_text())
    assert metrics["perception/groundings"] == 1 and metrics["perception/frames"] > 0
    assert "segmentation=minepkg.segmenter" in (run_dir / "run.log").read_text()


def test_plugin_stage_with_wrong_ports_is_refused_before_the_run(plugin: Path, tmp_path: Path):
    with pytest.raises(RecipeInvalid) as err:
        load_recipe(plugin / "recipes" / "castle.yaml", ["policy=scripted", "segmentation=wrong"])
    msg = str(err.value)
    assert "perception: config.segmentation: stage 'minepkg.wrong' does not fit the segmentation phase" in msg
    assert "in.masks: required input 'masks' (EntityMasks) is not offered" in msg
    assert "out.masks: it gives no output 'masks'" in msg
    assert "segmentation.color" in msg  # the fix: stages that fit
    assert not (tmp_path / "calls.txt").exists()
