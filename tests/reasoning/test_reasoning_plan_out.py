"""`brickcraft plan --out DIR` is whole or untouched, keeps the user's files, and loads no heavy module it
does not need; the OpenCV pictures show what the matplotlib ones showed."""

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from brickcraft import atomic
from brickcraft.bricks.colors import rgb
from brickcraft.bricks.io import load_design
from brickcraft.reasoning import draw
from brickcraft.reasoning.config import PlannerConfig
from brickcraft.reasoning.plan_cli import main
from brickcraft.reasoning.planner import plan_assembly

ROOT = Path(__file__).resolve().parents[2]
STAIRS = str(ROOT / "designs" / "stairs.yaml")  # 10 bricks
PYRAMID = str(ROOT / "designs" / "pyramid.yaml")  # 6 bricks


def _tree(folder: Path) -> dict[str, bytes]:
    return {str(p.relative_to(folder)): p.read_bytes() for p in sorted(folder.rglob("*")) if p.is_file()}


def _leftovers(parent: Path, keep: set[str]) -> list[str]:
    return sorted(p.name for p in parent.iterdir() if p.name not in keep)


def _fail_at_step(monkeypatch, k: int) -> None:
    real = draw.save_step_picture

    def save(plan, i, path):
        if i == k:
            raise OSError(28, "No space left on device")
        return real(plan, i, path)

    monkeypatch.setattr(draw, "save_step_picture", save)


def test_a_shorter_plan_replaces_a_longer_one_whole(tmp_path, capsys):
    out = tmp_path / "out"
    assert main([STAIRS, "--out", str(out)]) == 0
    assert len(list((out / "steps").glob("step_*.png"))) == 10
    assert main([PYRAMID, "--out", str(out)]) == 0
    # before: step_06..step_09 of the stairs stayed beside the pyramid's six pictures
    assert sorted(p.name for p in (out / "steps").iterdir()) == [f"step_{i:02d}.png" for i in range(6)]
    assert len(json.loads((out / "plan.json").read_text())) == 6
    assert _leftovers(tmp_path, {"out"}) == []  # no staging or old folder beside it


def test_a_failed_write_leaves_no_folder(tmp_path, monkeypatch, capsys):
    _fail_at_step(monkeypatch, 3)
    out = tmp_path / "out"
    assert main([PYRAMID, "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "No space left" in err and str(out) in err
    # before: plan.json, manual.ldr and three step pictures were left in out
    assert not out.exists() and _leftovers(tmp_path, set()) == []


def test_a_failed_write_keeps_the_previous_plan(tmp_path, monkeypatch, capsys):
    out = tmp_path / "out"
    assert main([PYRAMID, "--out", str(out)]) == 0
    before = _tree(out)
    _fail_at_step(monkeypatch, 8)
    assert main([STAIRS, "--out", str(out)]) == 2
    # before: plan.json and manual.ldr were the stairs', the pictures a mix of both plans
    assert _tree(out) == before and _leftovers(tmp_path, {"out"}) == []


def test_a_folder_with_other_files_is_refused_and_left_alone(tmp_path, capsys):
    out = tmp_path / "mine"
    out.mkdir()
    (out / "notes.txt").write_text("my notes\n")
    (out / "steps").mkdir()
    (out / "steps" / "sketch.jpg").write_bytes(b"\xff\xd8")
    assert main([PYRAMID, "--out", str(out)]) == 2
    err = capsys.readouterr()
    assert "notes.txt" in err.err and "steps/sketch.jpg" in err.err and str(out) in err.err
    assert err.out == ""  # refused before planning: no table
    # before: exit 0, plan.json, manual.ldr and pictures written among the user's files
    assert sorted(_tree(out)) == ["notes.txt", "steps/sketch.jpg"]


def test_a_file_named_steps_in_the_way_writes_nothing(tmp_path, capsys):
    out = tmp_path / "out"
    out.mkdir()
    (out / "steps").write_text("not a folder\n")
    assert main([PYRAMID, "--out", str(out)]) == 2
    assert "steps" in capsys.readouterr().err
    # before: exit 2 as well, but plan.json and manual.ldr were left behind
    assert sorted(_tree(out)) == ["steps"]
    blocked = tmp_path / "file_out"
    blocked.write_text("x")
    assert main([PYRAMID, "--out", str(blocked)]) == 2
    assert "is not a folder" in capsys.readouterr().err and blocked.read_text() == "x"


def test_outputs_get_the_usual_permissions(tmp_path, capsys):
    umask = os.umask(0o022)
    os.umask(umask)
    if atomic.FILE_MODE != 0o666 & ~umask or umask & 0o044:
        pytest.skip("needs a umask that lets others read (e.g. 022)")
    out = tmp_path / "out"
    assert main([PYRAMID, "--out", str(out)]) == 0
    for p in [out / "plan.json", out / "manual.ldr", out / "stability.png", *(out / "steps").iterdir()]:
        assert p.stat().st_mode & 0o777 == 0o666 & ~umask, p  # before: plan.json and manual.ldr were 0600
    for d in (out, out / "steps"):
        assert d.stat().st_mode & 0o777 == 0o777 & ~umask, d


def test_an_earlier_output_through_a_symlink_stays_a_symlink(tmp_path, capsys):
    real, link = tmp_path / "real", tmp_path / "link"
    assert main([STAIRS, "--out", str(real)]) == 0
    link.symlink_to(real)
    assert main([PYRAMID, "--out", str(link)]) == 0
    assert link.is_symlink() and len(list((real / "steps").iterdir())) == 6


def test_staging_folders_of_killed_runs_are_swept(tmp_path, capsys):
    dead = subprocess.Popen([sys.executable, "-c", "pass"])
    dead.wait()
    stale = tmp_path / f".out.plan-tmp-{dead.pid}-0123abcd"
    (stale / "steps").mkdir(parents=True)
    (stale / "plan.json").write_text("[]")
    live = tmp_path / f".out.plan-tmp-{os.getppid()}-0123abcd"  # a run still going: not ours to remove
    live.mkdir()
    other = tmp_path / f".other.plan-tmp-{dead.pid}-0123abcd"  # another folder's: not this run's business
    other.mkdir()
    assert main([PYRAMID, "--out", str(tmp_path / "out")]) == 0
    assert not stale.exists() and live.exists() and other.exists()


def test_plan_loads_no_heavy_module_it_does_not_need(tmp_path):
    code = ("import sys\n"
            "import brickcraft.reasoning.plan_cli as cli\n"
            "print(sorted(m for m in ('scipy', 'matplotlib', 'cv2', 'torch') if m in sys.modules))\n"
            f"assert cli.main([{PYRAMID!r}, '--out', {str(tmp_path / 'out')!r}]) == 0\n"
            "print(sorted(m for m in ('scipy', 'matplotlib', 'torch') if m in sys.modules))\n")
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(ROOT)] + [os.environ.get("PYTHONPATH", "")]))
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=tmp_path, env=env)
    assert res.returncode == 0, res.stderr
    lines = res.stdout.strip().splitlines()
    # before: importing the command loaded scipy; planning with pictures loaded matplotlib
    assert lines[0] == "[]" and lines[-1] == "['scipy']"


def _castle_plan():
    s = load_design(ROOT / "designs" / "castle.yaml")
    return s, plan_assembly(s, PlannerConfig())


def _face_point(view, b) -> tuple[int, int]:
    """A pixel of b's front face that no neighbour's top or right face covers and the label misses."""
    (x0, y0, z0), (x1, _, z1) = b.box
    hz = b.type.height_m / b.type.pitch_m
    x, y = view.px([draw._proj(x0 + 0.65 * (x1 - x0), y0, (z0 + 0.85 * (z1 - z0)) * hz)])[0]
    return int(round(y)), int(round(x))


def test_step_picture_shows_placed_target_reference_and_faint_rest():
    s, plan = _castle_plan()
    k = 5  # step 5: b6 offset on b2
    step = plan.steps[k]
    img = draw.render_step_picture(plan, k).astype(float) / 255
    view = draw._View(plan.structure, draw._PAD, draw._TITLE_H)
    placed = {b.id for b in step.after.bricks}
    for b in s.bricks:
        got = img[_face_point(view, b)]
        want = np.array(rgb(b.color)) if b.id in placed else 0.12 * np.array(rgb(b.color)) + 0.88
        assert np.abs(got - want).max() < 0.03, (b.id, got, want)
    # the target's thick outline: a run of dark pixels across its front face's left edge
    (x0, y0, z0), (_, _, z1) = step.tgt.box
    hz = step.tgt.type.height_m / step.tgt.type.pitch_m
    ex, ey = view.px([draw._proj(x0, y0, (z0 + z1) / 2 * hz)])[0]
    row = img[int(round(ey)), int(ex) - 4:int(ex) + 5].max(axis=1)
    assert (row < 0.15).sum() >= 3
    # the caption names the step, target, reference, tau and the grasp axis
    assert draw.step_caption(plan, k) == "step 5: b6 offset on b2 (tau [1, 0, 1, 0, 0, 0], fingers close along y)"
    assert img[: draw._TITLE_H].min() < 0.3  # the caption is drawn in the band above the frame


def test_stability_picture_colours_by_stress():
    s, _ = _castle_plan()
    stress = {b.id: 0.0 for b in s.bricks}
    stress.update({"b1": 0.5, "b11": float("inf"), "b4": 1.0})
    img = draw.render_stability_picture(s, stress, "castle").astype(float) / 255
    view = draw._View(s, draw._PAD, draw._TITLE_H, 1.2 * draw._SCALE)
    assert np.abs(img[_face_point(view, s["b1"])] - draw.stress_color(0.5)).max() < 0.02
    assert np.abs(img[_face_point(view, s["b2"])] - draw.stress_color(0.0)).max() < 0.02
    assert np.abs(img[_face_point(view, s["b11"])] - (0.45, 0.0, 0.0)).max() < 0.02
    assert img.shape[1] > view.w + 2 * draw._PAD + 40  # the colour bar to the right


def test_stress_colours_match_matplotlibs_rdylgn_r():
    plt = pytest.importorskip("matplotlib.pyplot")
    cmap = plt.get_cmap("RdYlGn_r")
    for t in np.linspace(0, 1, 41):
        assert np.abs(np.array(draw.stress_color(t)) - cmap(t)[:3]).max() < 0.01, t


def test_plan_command_benchmark_runs_both_commands_side_by_side(tmp_path):
    from brickcraft.engine.recipe import load_recipe
    from brickcraft.reasoning.bench import ONE_BRICK_YAML, PLAN_CLI_TARGET_S, plan_cli_benchmark

    design = tmp_path / "tiny.yaml"
    design.write_text(ONE_BRICK_YAML.replace("one_brick", "tiny"))
    md, metrics = plan_cli_benchmark(1, design=design)  # a smoke run (one brick both sides), no timing asserted
    assert {"plan_cli_s_tiny", "plan_cli_s_one_brick", "plan_cli_diff_s", "plan_cli_within_target"} <= set(metrics)
    assert "| current |" in md and f"{PLAN_CLI_TARGET_S:.1f} s" in md
    from brickcraft.reasoning.stages import PlannerBench

    node = load_recipe(ROOT / "recipes" / "bench_planner.yaml").pipeline.nodes["bench"]
    assert node.stage == "bench.planner"
    assert PlannerBench.Config(**node.config).plan_cli_repeats >= 5  # `make bench` times the command too
