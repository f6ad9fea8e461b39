"""Evaluation recipes with any policy: the policy spec node, policy-agnostic trials, executors, validation."""

from __future__ import annotations

import pytest

import brickcraft.stages_builtin  # noqa: F401  (registers the stages)
from brickcraft.execution.failures import FAILURE_CLASSES

from evaltest_helpers import REPO, eval_cases, tiny_checkpoint

CASES = ["stack_seen_00", "beside_unseen_00"]


def _pipeline(policy: dict, policy_input: bool = True):
    """The eval_skills recipe as a pipeline; without ``policy_input`` the map body runs the jobs' own expert."""
    from brickcraft.engine import Pipeline

    body_in = {"spec": "spec", "policy": "policy"} if policy_input else {"spec": "spec"}
    trials = {"map": {"over": "cases.specs", "item": "spec"},
              "body": {"trial": {"stage": "eval.skill_trial", "in": body_in}}, "out": {"results": "trial.result"}}
    if policy_input:
        trials["in"] = {"policy": "policy.spec"}
    return Pipeline({
        "policy": {"stage": "eval.policy_spec", "config": {"policy": policy, "overlay": "overlay.dim"}},
        "cases": {"stage": "sim.skill_cases", "in": {"cases": "cases"}, "config": {"placements": 1}},
        "trials": trials,
        "metrics": {"stage": "eval.skill_metrics", "in": {"results": "trials.results", "label": "policy.label"}},
    })


def _key(r):
    return r.name, r.skill, r.split, r.seed, r.success, r.failure, r.cycles


def test_scripted_policy_same_on_serial_and_process_and_as_the_jobs_own_expert(tmp_path):
    """The policy.scripted spec, the map body without a policy and the job runner alone give the same trials."""
    from brickcraft.engine.runner import run_pipeline
    from brickcraft.execution.jobs import run_job

    cases = eval_cases(CASES)
    runs = {}
    for ex in ("serial", "process"):
        runs[ex] = run_pipeline(_pipeline({"_stage_": "policy.scripted"}), seed=1, run_dir=tmp_path / ex,
                                inputs={"cases": cases}, cache_dir=None, executor=ex, workers=2)
    bare = run_pipeline(_pipeline({"_stage_": "policy.scripted"}, policy_input=False), seed=1,
                        run_dir=tmp_path / "bare", inputs={"cases": cases}, cache_dir=None, executor="serial")
    direct = [_key(run_job(spec)) for spec in bare["cases.specs"]]
    serial, proc, old = ([_key(t) for t in r["trials.results"]] for r in (runs["serial"], runs["process"], bare))
    assert len(serial) == 2 and serial == proc == old == direct
    assert [k[3] for k in serial] == [1000, 1017]  # the recipe's trial seeds
    m = runs["serial"]["metrics.metrics"]
    assert m["trials"] == 2 and m["success_rate"] == 1.0
    report = (tmp_path / "serial" / "metrics" / "skill_report.md").read_text()
    assert report.startswith("# Single-step skill trials — policy: scripted")
    assert (tmp_path / "serial" / "metrics" / "skill_success.png").stat().st_size > 1000


def test_tiny_untrained_diffusion_policy_runs_end_to_end(tmp_path, monkeypatch):
    """The policy fails (untrained, never releases), but every trial is recorded with a failure class; the
    checkpoint is loaded once per stage instance, and a trial's result does not depend on the trial before it."""
    import brickcraft.evaluation.stages as st
    from brickcraft.engine.context import make_context
    from brickcraft.engine.runner import run_pipeline

    builds = []
    real_build = st.build_policy
    monkeypatch.setattr(st, "build_policy", lambda *a, **k: builds.append(a[0].stage) or real_build(*a, **k))
    ckpt = tiny_checkpoint(tmp_path / "tiny.pt")
    pol = {"_stage_": "policy.diffusion", "checkpoint": str(ckpt), "preset": "", "approach": "staging",
           "rules": {"termination": {"max_cycles": 5}}}
    r = run_pipeline(_pipeline(pol), seed=1, run_dir=tmp_path / "run", inputs={"cases": eval_cases(CASES)},
                     cache_dir=None, executor="serial")
    results = r["trials.results"]
    assert [(t.name, t.seed) for t in results] == [("stack_seen_00", 1000), ("beside_unseen_00", 1017)]
    assert all(not t.success and t.failure in FAILURE_CLASSES for t in results)
    assert builds == ["policy.diffusion"] * 2  # the spec node's fail-fast check + once for the map's worker
    m = r["metrics.metrics"]
    assert m["trials"] == 2 and m["success_rate"] == 0.0
    assert sum(m[f"failures/{k}"] for k in FAILURE_CLASSES) == 2
    assert r["policy.label"] == "diffusion (tiny.pt, overlay dim)"
    report = (tmp_path / "run" / "metrics" / "skill_report.md").read_text()
    assert "policy: diffusion (tiny.pt, overlay dim)" in report.splitlines()[0]
    assert all(t.failure in report for t in results)
    fresh = st.PolicySkillTrialStage().run(make_context("trial", run_dir=tmp_path), spec=r["cases.specs"][1],
                                           policy=r["policy.spec"])["result"]
    assert _key(fresh) == _key(results[1])


def test_bad_policy_keys_are_caught_at_validation():
    from brickcraft.engine.recipe import load_recipe

    def errors(policy):  # the policy node's errors ('cases' is bound at run time here, reported too)
        return [str(e) for e in _pipeline(policy).validate() if e.node == "policy"]

    errs = errors({"_stage_": "policy.diffusion", "chekpoint": "x.pt"})
    assert len(errs) == 1 and "policy.chekpoint" in errs[0] and "did you mean 'checkpoint'" in errs[0]
    errs = errors({"_stage_": "policy.difusion"})
    assert len(errs) == 1 and "unknown policy stage 'policy.difusion'" in errs[0] and "policy.diffusion" in errs[0]
    errs = errors({"_stage_": "policy.scripted", "press_hold": "three"})
    assert len(errs) == 1 and "policy.press_hold: expects int" in errs[0]
    errs = errors({"_stage_": "sim.skill_cases"})
    assert len(errs) == 1 and "has no 'policy' output" in errs[0]
    for recipe in ("eval_skills", "eval_long_horizon"):
        path = REPO / "recipes" / f"{recipe}.yaml"
        ckpt = "brickcraft/skills/weights/policy_small_dim.pt"  # validation checks that the checkpoint exists
        load_recipe(path, ["policy=diffusion", f"policy.checkpoint={ckpt}", "overlay=bbox"])  # valid
        with pytest.raises(Exception, match="chekpoint"):
            load_recipe(path, ["policy=diffusion", "+policy.chekpoint=x.pt"])


def test_visual_check_rates_count_each_kind_of_error():
    from types import SimpleNamespace

    from brickcraft.evaluation.completion import visual_check_metrics
    from brickcraft.evaluation.report import completion_by_design, completion_report_markdown

    checks = [(True, True), (True, False), (False, True), (False, False), (False, False)]
    m = visual_check_metrics(checks)
    assert (m["visual/checks"], m["visual/truth_ok"], m["visual/truth_failed"]) == (5, 2, 3)
    assert m["visual/false_accepts"] == 1 and m["visual/false_rejects"] == 1
    assert m["visual/false_accept_rate"] == pytest.approx(1 / 3) and m["visual/false_reject_rate"] == 0.5
    assert visual_check_metrics([]) == {} and "visual/false_accept_rate" not in visual_check_metrics([(True, True)])
    ep = SimpleNamespace(design="pyramid", completion_rate=0.5, failures={}, retries=1, privileged=0,
                         steps=[SimpleNamespace(checks=checks[:2]), SimpleNamespace(checks=checks[2:])])
    agg = completion_by_design([ep])
    assert agg["visual/false_accepts"] == 1 and agg["visual/checks"] == 5
    assert "false accepts 1 of 3 failed attempts (33.3 %)" in completion_report_markdown(agg, [ep])


def test_long_horizon_recipe_gives_every_episode_the_pixel_pipeline_that_decides_retries(tmp_path):
    """eval_long_horizon wires perception.pipeline into eval.episode; with it the visual post-condition runs on
    every attempt (each step records ground truth's and the pixels' verdicts)."""
    from brickcraft.engine.context import make_context
    from brickcraft.engine.recipe import load_recipe
    from brickcraft.evaluation.stages import PolicyEpisodeStage
    from brickcraft.execution.jobs import SimConfig, episode_specs
    from brickcraft.perception.stages import perception_config
    from brickcraft.reasoning.planner import plan_assembly
    from brickcraft.bricks.model import Brick, Structure
    from brickcraft.bricks.library import get_brick_type

    load_recipe(REPO / "recipes" / "eval_long_horizon.yaml", [])  # valid, with the perception node
    text = (REPO / "recipes" / "eval_long_horizon.yaml").read_text()
    assert "perception: perception.perception" in text and "perception.pipeline" in text
    t = get_brick_type("duplo_2x2")
    s = Structure((Brick("a", t, (10, 10, 0), 0, "red"), Brick("b", t, (10, 10, 1), 0, "blue")), name="two")
    spec = episode_specs([plan_assembly(s)], SimConfig(), 1, 0)[0]
    cfg = perception_config({"_stage_": "segmentation.color"}, None, {"_stage_": "tracking.reseg"}, None, None,
                            sheets=False)
    ep = PolicyEpisodeStage().run(make_context("ep", run_dir=tmp_path), spec=spec, perception=cfg)["episode"]
    checks = [c for r in ep.steps for c in r.checks]
    assert ep.completion_rate == 1.0 and checks == [(True, True)]
    bare = PolicyEpisodeStage().run(make_context("ep", run_dir=tmp_path), spec=spec)["episode"]
    assert [c for r in bare.steps for c in r.checks] == []  # ground truth alone decided
