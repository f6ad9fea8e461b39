"""``brickcraft plan`` over several designs in one process (issue 17): folders, exit codes, one output per design."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

from brickcraft.reasoning.plan_cli import main

ROOT = Path(__file__).resolve().parents[2]


def _designs(tmp_path: Path) -> Path:
    d = tmp_path / "set"
    d.mkdir()
    for name in ("pyramid", "stairs"):
        shutil.copy(ROOT / "designs" / f"{name}.yaml", d / f"{name}.yaml")
    (d / "notes.md").write_text("not a design")  # skipped: not a design suffix
    return d


def test_a_folder_plans_every_design_and_writes_one_output_each(tmp_path, capsys):
    d = _designs(tmp_path)
    assert main([str(d), "--out", str(tmp_path / "out"), "--no-pictures", "--quiet"]) == 0
    out = capsys.readouterr().out
    assert "planned 2/2 designs; planning time median" in out
    for name in ("pyramid", "stairs"):
        rows = json.loads((tmp_path / "out" / name / "plan.json").read_text())
        assert rows[1]["grasp_axis"] in ("x", "y")


def test_one_unplannable_design_makes_the_batch_exit_1(tmp_path, capsys):
    d = _designs(tmp_path)
    (d / "gap.yaml").write_text("name: gap\nbricks:\n  - {id: b1, type: duplo_2x2, pos: [0, 0, 0]}\n"
                                "  - {id: b2, type: duplo_2x2, pos: [3, 0, 0]}\n")
    assert main([str(d), "--quiet"]) == 1
    out = capsys.readouterr().out
    assert "gap: no plan" in out and "planned 2/3 designs" in out


def test_a_bad_file_stops_the_batch_before_planning_and_names_it(tmp_path, capsys):
    d = _designs(tmp_path)
    (d / "bad.yaml").write_text("name: bad\nbricks:\n  - {id: b1, type: duplo_9x9, pos: [0, 0, 0]}\n")
    assert main([str(d)]) == 2
    err = capsys.readouterr().err
    assert "bad.yaml" in err and "duplo_9x9" in err
    assert main([str(tmp_path / "empty_dir_missing")]) == 2
    (tmp_path / "empty").mkdir()
    assert main([str(tmp_path / "empty")]) == 2
    assert "holds no design files" in capsys.readouterr().err


def test_the_fixed_grasp_reproduces_the_old_deadlock(tmp_path, capsys):
    pair = tmp_path / "pair.yaml"
    pair.write_text("name: pair\nbricks:\n  - {id: a, type: duplo_2x2, pos: [0, 0, 0]}\n"
                    "  - {id: b, type: duplo_2x2, pos: [0, 2, 0]}\n")
    assert main([str(pair), "--skills", "general", "--grasp", "fixed"]) == 1
    assert main([str(pair), "--skills", "general"]) == 0
    assert " x " in capsys.readouterr().out  # the table's grasp column


def test_a_skill_file_gives_the_planner_its_taus(tmp_path, capsys):
    gap = tmp_path / "gap.yaml"  # b2 two studs beside b1: a tau no named set but reach has
    gap.write_text("name: gap\nbricks:\n  - {id: b1, type: duplo_2x2, pos: [0, 0, 0]}\n"
                   "  - {id: b2, type: duplo_2x2, pos: [4, 0, 0]}\n")
    assert main([str(gap), "--skills", "general", "--quiet"]) == 1
    skills = tmp_path / "t.yaml"
    skills.write_text("_stage_: reasoning.dfs\nskills: t_test\nreach: 6\ntaus:\n  - [4, 0, 0, 0, 0, 0]\n"
                      "pictures: false\n")
    capsys.readouterr()
    assert main([str(gap), "--skills", str(skills), "--quiet", "--no-pictures"]) == 0
    assert "planned" in capsys.readouterr().out
    skills.write_text("skills: t_test\ntaus: [[4, 0, 0, 0, 0, 0]]\nspeed: 3\n")
    assert main([str(gap), "--skills", str(skills)]) == 2
    assert "unknown keys ['speed']" in capsys.readouterr().err
    assert main([str(gap), "--skills", "castle"]) == 2
    assert "unknown skill set 'castle'" in capsys.readouterr().err
