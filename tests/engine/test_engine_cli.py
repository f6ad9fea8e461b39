"""The ``brickcraft`` CLI through a subprocess: run folders, cache reports, exit codes, errors, multirun."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import yaml

HERE = Path(__file__).resolve().parent
REPO = HERE.parents[1]
# The real CLI main with the toy stages registered; the other packages' stage modules are not imported here
# (that keeps these tests about the engine; test_hello_recipe_and_stages_listing runs the full console script).
LAUNCH = ("import sys; sys.path.insert(0, sys.argv.pop(1)); import engine_toy_stages; "
          "import brickcraft.engine.builtin_stages, brickcraft.engine.plugins as pl; pl._loaded = True; "
          "from brickcraft.cli import main; sys.exit(main(sys.argv[1:]))")

RECIPE = """
defaults: [{maker: small}, _self_]
name: toyrun
seed: 3
pipeline:
  make: {uses: maker}
  total: {stage: enginetest.total, in: {blob: make.blob}}
"""


def cli(*args: str, cwd: Path) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-c", LAUNCH, str(HERE), *args], cwd=cwd, capture_output=True,
                          text=True, timeout=120)


def _setup(project) -> Path:
    project("stages/maker/small.yaml", "_stage_: enginetest.make\nn: 3\n")
    project("stages/maker/large.yaml", "_stage_: enginetest.make\nn: 30\n")
    project("recipes/toy.yaml", RECIPE)
    return project.root


def test_run_writes_run_folder_and_second_run_hits_cache(project):
    root = _setup(project)
    p = cli("run", "recipes/toy.yaml", "hydra.run.dir=outputs/first", cwd=root)
    assert p.returncode == 0, p.stderr
    rd = root / "outputs" / "first"
    for f in (".hydra/config.yaml", ".hydra/overrides.yaml", ".hydra/hydra.yaml", "run.log", "timings.json",
              "metrics.json"):
        assert (rd / f).is_file(), f
    cfg = yaml.safe_load((rd / ".hydra/config.yaml").read_text())
    assert cfg["maker"] == {"_stage_": "enginetest.make", "n": 3} and cfg["seed"] == 3
    assert set(json.loads((rd / "timings.json").read_text())["nodes"]) == {"make", "total"}
    m1 = json.loads((rd / "metrics.json").read_text())
    assert m1["cache/misses"] == 2 and m1["cache/hits"] == 0
    assert "run folder: outputs/first" in p.stdout
    p2 = cli("run", "recipes/toy.yaml", cwd=root)
    assert p2.returncode == 0, p2.stderr
    runs = [d for d in (root / "outputs" / "toyrun").iterdir()]
    assert len(runs) == 1  # outputs/<recipe name>/<timestamp>/
    log = (runs[0] / "run.log").read_text()
    assert "cache hit: make" in log and "cache hit: total" in log
    m2 = json.loads((runs[0] / "metrics.json").read_text())
    assert m2["cache/hits"] == 2 and m2["total"] == m1["total"]
    assert (root / "outputs" / ".cache").is_dir()
    # swapping the option misses
    p3 = cli("run", "recipes/toy.yaml", "maker=large", "hydra.run.dir=outputs/third", cwd=root)
    m3 = json.loads((root / "outputs/third/metrics.json").read_text())
    assert p3.returncode == 0 and m3["cache/misses"] == 2
    assert yaml.safe_load((root / "outputs/third/.hydra/overrides.yaml").read_text()) == ["maker=large"]


def test_bad_input_exits_2_without_traceback(project):
    root = _setup(project)
    project("recipes/broken.yaml", "pipeline: {a: [1, 2}\n")
    cases = [
        (["run", "recipes/missing.yaml"], "recipe not found"),
        (["run", "recipes/broken.yaml"], "malformed YAML"),
        (["run", "recipes/toy.yaml", "nosuch.key=1"], "unknown config key 'nosuch' in the recipe"),
        (["validate", "recipes/toy.yaml", "maker=tiny"], "unknown option 'tiny' for 'maker'"),
    ]
    for args, needle in cases:
        p = cli(*args, cwd=root)
        assert p.returncode == 2, (args, p.stderr)
        assert needle in p.stderr and "Traceback" not in p.stderr, (args, p.stderr)
    p = cli("--debug", "run", "recipes/toy.yaml", "nosuch.key=1", cwd=root)
    assert p.returncode != 0 and "Traceback" in p.stderr


def test_validation_errors_and_stage_failure_exit_codes(project):
    root = _setup(project)
    project("recipes/invalid.yaml", """
        pipeline:
          total: {stage: enginetest.total}
          t: {_target_: os.system}
    """)
    p = cli("validate", "recipes/invalid.yaml", cwd=root)
    assert p.returncode == 2 and "2 validation errors" in p.stderr and "Traceback" not in p.stderr
    assert "total: in.blob: missing input binding" in p.stderr
    assert "only registered stages may be instantiated from a recipe" in p.stderr
    assert cli("validate", "recipes/toy.yaml", cwd=root).returncode == 0
    project("recipes/fails.yaml", "pipeline:\n  f: {stage: enginetest.fail}\n")
    p = cli("run", "recipes/fails.yaml", cwd=root)
    assert p.returncode == 1 and "node 'f' failed: RuntimeError: boom" in p.stderr and "Traceback" not in p.stderr
    p = cli("run", "recipes/fails.yaml", "--debug", cwd=root)
    assert p.returncode == 1 and "Traceback" in p.stderr


def test_multirun_sweep_makes_one_run_folder_per_job(project):
    root = _setup(project)
    p = cli("run", "recipes/toy.yaml", "-m", "maker=small,large", "hydra.sweep.dir=outputs/sweep", cwd=root)
    assert p.returncode == 0, p.stderr
    jobs = sorted(d.name for d in (root / "outputs/sweep").iterdir())
    assert jobs == ["0", "1"]
    cfgs = [yaml.safe_load((root / f"outputs/sweep/{j}/.hydra/config.yaml").read_text()) for j in jobs]
    assert [c["maker"]["n"] for c in cfgs] == [3, 30]


def test_hello_recipe_and_stages_listing(tmp_path):
    exe = Path(sys.executable).with_name("brickcraft")
    cmd = [str(exe)] if exe.exists() else [sys.executable, "-m", "brickcraft.cli"]
    p = subprocess.run(cmd + ["run", str(REPO / "recipes/hello.yaml"), "toy=cube", "hydra.run.dir=run",
                              f"cache_dir={tmp_path / 'cache'}"], cwd=tmp_path, capture_output=True, text=True,
                       timeout=120)
    assert p.returncode == 0, p.stderr
    metrics = json.loads((tmp_path / "run/metrics.json").read_text())
    assert abs(metrics["total"] - sum(i ** 3 for i in range(8))) < 1.0  # sum of cubes, plus small seeded noise
    p = subprocess.run(cmd + ["stages", "--stages-dir", str(REPO / "stages")], capture_output=True, text=True,
                       timeout=120)
    assert p.returncode == 0
    assert "util.power" in p.stdout and "options: toy=cube, toy=square" in p.stdout
    assert "config: exponent=2.0" in p.stdout
    p = subprocess.run(cmd + ["run", "--help"], capture_output=True, text=True, timeout=60)
    assert p.returncode == 0 and "overrides" in p.stdout
