"""`brickcraft plan` exit codes and outputs, the stage adapters, and the evaluation set."""

import json
from pathlib import Path

import yaml

from brickcraft.bricks.io import load_design
from brickcraft.engine.context import make_context
from brickcraft.reasoning.evalset import load_eval_case, make_eval_set
from brickcraft.reasoning.generate import placement_ok
from brickcraft.reasoning.config import PlannerConfig, camera_world
from brickcraft.reasoning.plan_cli import main
from brickcraft.reasoning.planner import plan_assembly
from brickcraft.bricks.tau import get_skill_set, skill_name

ROOT = Path(__file__).resolve().parents[2]


def test_plan_cli_writes_plan_manual_and_pictures(tmp_path, capsys):
    out = tmp_path / "out"
    assert main([str(ROOT / "designs" / "castle.yaml"), "--out", str(out)]) == 0
    text = capsys.readouterr().out
    assert "b11" in text and "[2, 0, 0, 0, 0, 0]" in text
    rows = json.loads((out / "plan.json").read_text())
    assert len(rows) == 11 and rows[0]["b_ref"] is None
    ldr = (out / "manual.ldr").read_text().splitlines()
    assert sum(1 for line in ldr if line == "0 STEP") == 11
    assert sum(1 for line in ldr if line.startswith("1 ")) == 11
    assert load_design(out / "manual.ldr").ids == load_design(ROOT / "designs" / "castle.yaml").ids
    assert len(list((out / "steps").glob("step_*.png"))) == 11 and (out / "stability.png").stat().st_size > 0


def test_plan_cli_exit_codes(tmp_path, capsys):
    gap = tmp_path / "gap.yaml"
    gap.write_text("name: gap\nbricks:\n  - {id: b1, type: duplo_2x2, pos: [0, 0, 0]}\n"
                   "  - {id: b2, type: duplo_2x2, pos: [3, 0, 0]}\n")
    assert main([str(gap)]) == 1
    assert "b2: connectivity" in capsys.readouterr().out
    bad = tmp_path / "bad.yaml"
    bad.write_text("name: bad\nbricks:\n  - {id: b1, type: duplo_9x9, pos: [0, 0, 0]}\n")
    assert main([str(bad)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "b1" in err and "Traceback" not in err
    assert main([str(gap), "--skills", "nope"]) == 2
    assert main([]) == 2


def test_stages_load_and_plan(tmp_path):
    from brickcraft.bricks.stages import DesignLoad
    from brickcraft.reasoning.stages import DfsConfig, DfsPlanner

    ctx = make_context("plan", run_dir=tmp_path)
    s = DesignLoad(DesignLoad.Config(path="designs/pyramid.yaml")).run(ctx)["structure"]
    assert len(s) == 6
    plan = DfsPlanner(DfsConfig(skills="general")).run(ctx, structure=s)["plan"]
    assert plan.skill_set == "general" and len(plan) == 6
    assert (tmp_path / "plan" / "plan.json").exists() and (tmp_path / "plan" / "manual.ldr").exists()
    for option in ("paper", "general"):
        doc = yaml.safe_load((ROOT / "stages" / "reasoning" / f"{option}.yaml").read_text())
        assert doc.pop("_stage_") == "reasoning.dfs"
        assert DfsConfig(**doc).planner().skills == option


def test_eval_set_files_are_complete_valid_and_reproducible():
    files = sorted((ROOT / "designs" / "eval").glob("*_*_*.yaml"))
    assert len(files) == 48
    cases = [load_eval_case(f) for f in files]
    counts = {}
    cfg = PlannerConfig()
    paper = get_skill_set("paper")
    for c in cases:
        counts[(c.skill, c.split)] = counts.get((c.skill, c.split), 0) + 1
        assert skill_name(c.tau) == c.skill and all(b.pos[1] == 0 for b in c.structure)
        ref = c.structure[c.reference_id]
        eye, _ = camera_world(c.structure.with_brick(c.target), cfg)
        assert placement_ok(c.structure, ref, c.target, cfg, paper, eye), c.name
        assert len(plan_assembly(c.structure.with_brick(c.target), cfg)) == len(c.structure) + 1
    assert set(counts.values()) == {8} and len(counts) == 6
    assert any(b.type.shape == "2x4" for c in cases for b in c.structure)
    regenerated = {c.name: c for c in make_eval_set(0)}
    for c in cases:
        r = regenerated[c.name]
        assert r.structure.bricks == c.structure.bricks and r.target == c.target and r.reference_id == c.reference_id


def test_plan_recipe_composes_with_design_override_and_runs(tmp_path, monkeypatch):
    from brickcraft.engine.recipe import load_recipe

    monkeypatch.chdir(ROOT)
    r = load_recipe(ROOT / "recipes" / "plan.yaml", ["design=designs/house.yaml", "reasoning=general"])
    out = r.pipeline.run(seed=0, run_dir=tmp_path)
    plan = out["plan.plan"]
    assert plan.structure.name == "house" and plan.skill_set == "general" and len(plan) == 10
    assert (tmp_path / "plan" / "manual.ldr").exists() and (tmp_path / "plan" / "stability.png").exists()
    bench = load_recipe(ROOT / "recipes" / "bench_planner.yaml")
    assert "bench" in bench.pipeline.nodes


def test_committed_training_structures_stay_apart_from_the_evaluation_set():
    """designs/train_extra (scripts/make_train_structures.py): split train, no base structure of designs/eval."""
    import yaml

    from brickcraft.reasoning.evalset import make_training_set, structure_key

    extra = ROOT / "designs" / "train_extra"
    index = yaml.safe_load((extra / "index.yaml").read_text())
    cases = [load_eval_case(extra / row["file"]) for row in index["cases"]]
    evaluation = [load_eval_case(f) for f in sorted((ROOT / "designs" / "eval").glob("*_seen_*.yaml"))
                  + sorted((ROOT / "designs" / "eval").glob("*_unseen_*.yaml"))]
    assert len(evaluation) == 48 and len(cases) >= 100
    keys = [structure_key(c.structure) for c in cases]
    assert len(set(keys)) == len(keys)  # no structure twice
    assert not set(keys) & {structure_key(c.structure) for c in evaluation}
    assert {c.split for c in cases} == {"train"} and {c.skill for c in cases} == {"stack", "stack_offset", "beside"}
    regenerated = make_training_set(index["seeds"], [c.structure for c in evaluation])
    assert [c.name for c in regenerated] == [c.name for c in cases]
    assert all(r.structure.bricks == c.structure.bricks and r.target == c.target for r, c in zip(regenerated, cases))
    # excluding a structure removes it
    fewer = make_training_set(index["seeds"], [c.structure for c in evaluation] + [cases[0].structure])
    assert len(fewer) == len(cases) - 1 and structure_key(cases[0].structure) not in {structure_key(c.structure)
                                                                                       for c in fewer}
