"""The pick evaluation (issue #16): a judged trial per mode, the summary, the report."""

from __future__ import annotations

import pytest

from brickcraft.evaluation.pick_eval import (PickTrialResult, PickTrialSpec, pick_report_markdown, pick_summary,
                                             plot_pick_errors, run_pick_trial)
from brickcraft.skills.pixel_pick import PixelPickConfig


@pytest.mark.parametrize("mode", ["pixels", "oracle"])
def test_a_pick_trial_is_judged_by_ground_truth(mode):
    r = run_pick_trial(PickTrialSpec(5), PixelPickConfig(), mode)
    assert r.mode == mode and r.ok and r.identified and r.grasped, r.reason
    assert 5 <= r.n_bricks <= 10
    if mode == "pixels":
        assert r.pos_err_m < 0.004 and r.yaw_err_deg < 5.0 and len(r.localize_s) >= 2
    else:
        assert r.pos_err_m < 1e-9 and r.localize_s == []


def _result(seed, ok=True, err=0.001, yaw=1.0):
    return PickTrialResult(seed, "pixels", "red duplo_2x2", 6, ok, ok, ok, err, yaw, None if ok else "grasp",
                           "", [0.005, 0.007], [0.007], 1, 50)


def test_the_summary_and_report_give_each_target(tmp_path):
    rs = [_result(0), _result(1, err=0.003), _result(2, ok=False, err=None, yaw=None)]
    s = pick_summary(rs)
    assert s["trials"] == 3 and s["grasp_success_rate"] == pytest.approx(2 / 3)
    assert s["pos_err_mm/median"] == pytest.approx(2.0) and s["failures/grasp"] == 1
    assert s["localize_ms/median"] == pytest.approx(6.0)
    md = pick_report_markdown({"pixels": s, "oracle": s}, {"pixels": ["seed 2: grasp"]})
    assert "| position error median (mm) | 2.00 | 2.00 | <= 1.5 |" in md and "seed 2: grasp" in md
    plot_pick_errors(rs, tmp_path / "e.png")
    assert (tmp_path / "e.png").stat().st_size > 1000
    with pytest.raises(ValueError, match="no trial results"):
        pick_summary([])
