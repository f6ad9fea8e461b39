"""The method beside its controls: paired rates, standard errors, the report, the recipe's wiring."""

from __future__ import annotations

import math
from types import SimpleNamespace

import pytest

from brickcraft.evaluation.controls import compare_controls, controls_markdown, paired_difference, plot_controls, rate

from evaltest_helpers import REPO


def _trials(successes, skill="stack", priv=0):
    return [SimpleNamespace(name=f"c{i % 3}", seed=1000 + i, skill=skill, split="seen" if i % 2 else "unseen",
                            success=bool(s), privileged=priv) for i, s in enumerate(successes)]


def test_rate_and_paired_difference_standard_errors():
    r = rate([1, 1, 0, 0])
    assert r.p == 0.5 and r.se == pytest.approx(0.25) and r.n == 4
    d = paired_difference([1, 1, 1, 0], [1, 0, 0, 0])
    assert d.p == pytest.approx(0.5) and d.se == pytest.approx(math.sqrt(1 / 3) / 2)
    with pytest.raises(ValueError, match="differ in length"):
        paired_difference([1], [1, 0])


def test_compare_controls_refuses_runs_on_other_trials():
    a = _trials([1, 0, 1])
    b = _trials([1, 1, 1])
    b[1].seed = 77
    with pytest.raises(ValueError, match="not on the same trials"):
        compare_controls([a, b], ["method", "ctrl"])
    with pytest.raises(ValueError, match="duplicate"):
        compare_controls([a, a], ["x", "x"])


def test_compare_controls_table_and_figure(tmp_path):
    method, null, oracle = _trials([1, 1, 1, 0]), _trials([0, 0, 0, 0]), _trials([1, 1, 1, 1], priv=1)
    m = compare_controls([method, null, oracle], ["brickcraft", "null", "scripted"])
    assert m["trials"] == 4 and m["brickcraft/success_rate"] == 0.75 and m["null/diff"] == 0.75
    assert m["scripted/diff"] == -0.25 and m["scripted/privileged"] == 1 and "brickcraft/diff" not in m
    assert m["brickcraft/success_rate/seen"] == 0.5 and m["brickcraft/success_rate/unseen"] == 1.0
    md = controls_markdown(m, ["brickcraft", "null", "scripted"])
    assert "| null | 0.0 ± 0.0 % |" in md and "75.0 ± 25.0 points" in md
    assert plot_controls(m, ["brickcraft", "null", "scripted"], tmp_path / "c.png").stat().st_size > 1000


def test_controls_recipe_validates_and_refuses_an_unknown_control():
    from brickcraft.engine.recipe import load_recipe

    path = REPO / "recipes" / "eval_controls.yaml"
    load_recipe(path, [])
    from brickcraft.evaluation.stages import PolicySpecsConfig

    with pytest.raises(ValueError, match="unknown label.*nul"):
        PolicySpecsConfig(policies={"null": {"_stage_": "policy.null"}}, select=["nul"])
    with pytest.raises(ValueError, match="policies.bad"):
        PolicySpecsConfig(policies={"bad": {"_stage_": "policy.diffusion", "chekpoint": "x"}})
    assert PolicySpecsConfig(policies={"null": {"_stage_": "policy.null"}}, select=[None]).select == ["null"]


def test_trial_rows_and_failure_classes_are_kept_per_policy():
    from brickcraft.evaluation.controls import failure_counts, trial_rows

    method, null = _trials([1, 0, 0]), _trials([0, 0, 0])
    method[1].failure, method[2].failure = "misalignment", None
    for t in null:
        t.failure = "grasp"
    rows = trial_rows([method, null], ["brickcraft", "null"])
    assert len(rows) == 6 and rows[0] == {"policy": "brickcraft", "name": "c0", "seed": 1000, "skill": "stack",
                                          "split": "unseen", "success": True, "privileged": 0}
    assert rows[4]["policy"] == "null" and rows[4]["failure"] == "grasp"
    f = failure_counts([method, null], ["brickcraft", "null"])
    assert f == {"brickcraft/failures/misalignment": 1, "brickcraft/failures/unknown": 1, "null/failures/grasp": 3}
    m = compare_controls([method, null], ["brickcraft", "null"])
    md = controls_markdown({**m, **f}, ["brickcraft", "null"])
    assert "| brickcraft | 0 | 1 | 1 |" in md and "| null | 3 | 0 | 0 |" in md
