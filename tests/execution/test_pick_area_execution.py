"""Plan execution from the pick area (issue #16): pick=pixels (not privileged) and pick=oracle, side by side."""

from __future__ import annotations

import pytest

from brickcraft.execution.jobs import EpisodeJob, SimConfig, pick_area_config, run_job
from brickcraft.execution.step import ExecConfig
from brickcraft.sim.pick_area import LayoutError, PickAreaConfig
from brickcraft.skills.oracle_pick import OraclePickConfig
from brickcraft.skills.pick import PickConfig
from brickcraft.skills.pixel_pick import PixelPickConfig


@pytest.mark.parametrize("pick, privileged_pick", [(PixelPickConfig(), 0), (OraclePickConfig(), 1)],
                         ids=["pixels", "oracle"])
def test_the_pyramid_is_built_from_the_pick_area(pyramid_plan, pick, privileged_pick):
    ep = run_job(EpisodeJob(pyramid_plan, 3, exec=ExecConfig(pick=pick, pick_area=PickAreaConfig())))
    assert ep.completion_rate == 1.0, [(s.target_id, s.detail) for s in ep.steps]
    m = ep.metrics()
    assert m["pick/attempts"] == m["pick/ok"] == 5
    assert m["privileged/pick"] == privileged_pick
    assert ("pick.pose" in ep.privileged_parts) is False
    if privileged_pick == 0:
        assert 0 < m["pick/localize_median_ms"] < 1000
    assert ep.privileged == 1  # the scripted demonstrator assembles


def test_the_pick_and_the_scene_must_fit(pyramid_plan):
    with pytest.raises(ValueError, match="pick=pose takes the brick from the feeder"):
        run_job(EpisodeJob(pyramid_plan, 0, exec=ExecConfig(pick=PickConfig(), pick_area=PickAreaConfig())))
    with pytest.raises(ValueError, match="pick=pixels takes the bricks from a pick area"):
        run_job(EpisodeJob(pyramid_plan, 0, exec=ExecConfig(pick=PixelPickConfig())))


def test_the_sim_keys_choose_the_pick_area(tmp_path):
    assert pick_area_config(SimConfig()) is None
    assert pick_area_config(SimConfig(pick_area="scatter", pick_spares=1)).spares == 1
    (tmp_path / "bad.json").write_text('[{"type": "duplo_2x2", "color": "red", "x_m": 2.0, "y_m": 0.0}]')
    with pytest.raises(LayoutError, match="leaves the pick area"):
        pick_area_config(SimConfig(pick_area=str(tmp_path / "bad.json")))


def test_the_pick_follows_the_plans_grasp_axis():
    from brickcraft.bricks.model import Brick
    from brickcraft.execution.picking import grasp_across

    assert grasp_across(Brick.make("a", "duplo_2x2", (0, 0, 0)), "x") is None  # a square: either side
    long0 = Brick.make("b", "duplo_2x4", (0, 0, 0))
    assert grasp_across(long0, "y") is None and grasp_across(long0, None) is None  # across its width (along y)
    assert grasp_across(long0, "x") == "length"
    long1 = Brick.make("c", "duplo_2x4", (0, 0, 0), rot=1)
    assert grasp_across(long1, "x") is None and grasp_across(long1, "y") == "length"
