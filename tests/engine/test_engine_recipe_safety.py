"""Recipes as untrusted data: unknown keys, input files, unsafe YAML, interpolation errors, run-folder names and
Hydra settings that could instantiate code -- each one clear error (exit 2 at the CLI) before anything runs."""

from __future__ import annotations

import os
import subprocess
import sys
import tracemalloc
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Optional

import pytest

from brickcraft.engine import Pipeline, RecipeInvalid, RecipeLoadError, Stage, StageNode, load_recipe, register
from brickcraft.engine.recipe import interpolated_roots

HERE = Path(__file__).resolve().parent
REPO = HERE.parents[1]
# The real CLI with the engine's toy stages registered (as in test_engine_cli.py)
LAUNCH = ("import sys; sys.path.insert(0, sys.argv.pop(1)); import engine_toy_stages; "
          "import brickcraft.engine.builtin_stages, brickcraft.engine.plugins as pl; pl._loaded = True; "
          "from brickcraft.cli import main; sys.exit(main(sys.argv[1:]))")


def cli(*args: str, cwd: Path) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-c", LAUNCH, str(HERE), *args], cwd=cwd, capture_output=True,
                          text=True, timeout=120)


def _errors(path: Path, overrides=()) -> list[str]:
    with pytest.raises(RecipeInvalid) as ei:
        load_recipe(path, list(overrides))
    return [str(e) for e in ei.value.errors]


@register("enginetest.read_input")
class ReadInput(Stage):
    """Reads ``path`` (a file) and the files in ``more``; writes ``out`` (an output: never required)."""

    outputs = {"n": int}
    input_files = {"path": "file", "more": "file", "folder": "dir"}

    @dataclass
    class Config:
        path: str = ""
        more: Optional[list] = None
        folder: str = ""
        out: str = "written/by/the/stage.txt"

    def run(self, ctx: Any) -> dict[str, Any]:
        return {"n": len(Path(self.config.path).read_text())}


# ------------------------------------------------------------------ unknown top-level keys
def test_misspelled_engine_keys_are_errors_with_the_nearest_name(project):
    path = project("recipes/r.yaml", """
        cahce: false
        exector: process
        workrs: 2
        pipeline:
          n: {stage: util.range, config: {n: 3}}
    """)
    errs = _errors(path)
    assert len(errs) == 3
    assert "recipe: cahce: unknown top-level key 'cahce' (did you mean 'cache'" in errs[0]
    assert "recipe: exector: unknown top-level key 'exector' (did you mean 'executor'?)" in errs[1]
    assert "recipe: workrs: unknown top-level key 'workrs' (did you mean 'workers'?)" in errs[2]


def test_recipe_variables_groups_and_added_keys_are_valid_top_level_keys(project):
    project("stages/maker/small.yaml", "_stage_: enginetest.make\nn: 2\nlabel: ${tag}\n")
    path = project("recipes/r.yaml", """
        defaults: [{maker: small}, _self_]
        count: 3
        tag: t
        scale: {x: 2.0}
        folder: runs
        hydra: {run: {dir: "${folder}/here"}}
        pipeline:
          make: {uses: maker, config: {n: "${count}", scale: "${oc.select:scale.x,1.0}"}}
    """)
    rec = load_recipe(path, ["+note=hello"])  # maker: a group; count/tag/scale/folder: read; note: added by +
    assert rec.pipeline.nodes["make"]._config.n == 3 and rec.pipeline.nodes["make"]._config.label == "t"
    path = project("recipes/r2.yaml", """
        design: a.yaml
        desing: b.yaml
        pipeline:
          n: {stage: util.range, config: {n: 3, start: "${oc.select:design,0}"}}
    """)
    errs = _errors(path)
    assert any("recipe: desing: unknown top-level key 'desing' (did you mean 'design'?)" in e for e in errs)
    assert not any("'design'" in e.split("(")[0] for e in errs)


def test_interpolated_roots():
    assert interpolated_roots("${design}") == {"design"}
    assert interpolated_roots("x/${overlay._stage_}/${seed}") == {"overlay", "seed"}
    assert interpolated_roots("${oc.select:overlay.floor,0.25}") >= {"overlay"}
    assert interpolated_roots("${oc.env:HOME}") == {"HOME"}  # generous: any argument that looks like a key
    assert interpolated_roots("${.sibling} ${..up}") == set()
    assert interpolated_roots("${oc.select:${which},1}") >= {"which"}


def test_every_committed_recipe_validates(tmp_path, monkeypatch):
    monkeypatch.chdir(REPO)
    store = tmp_path / "demos"  # train/augment read a store: any existing folder passes validation
    store.mkdir()
    needs_store = {"train", "augment"}
    for recipe in sorted((REPO / "recipes").glob("*.yaml")):
        extra = [f"store={store}"] if recipe.stem in needs_store else []
        rec = load_recipe(recipe, extra)
        assert rec.pipeline.nodes, recipe.name


# ------------------------------------------------------------------ input files
def test_missing_input_files_are_named_before_anything_runs(project, tmp_path):
    project("data/here.txt", "abc")
    path = project("recipes/r.yaml", """
        pipeline:
          ok: {stage: enginetest.read_input, config: {path: data/here.txt, more: [data/here.txt]}}
          gone: {stage: enginetest.read_input, config: {path: data/gone.txt, more: [data/here.txt, data/no.txt]}}
          wrong: {stage: enginetest.read_input, config: {path: data, folder: data/here.txt}}
    """)
    errs = _errors(path)
    assert errs == [
        "gone: config.path: input file 'data/gone.txt' does not exist",
        "gone: config.more[1]: input file 'data/no.txt' does not exist",
        "wrong: config.path: 'data' is a folder, not a file",
        "wrong: config.folder: 'data/here.txt' is a file, not a folder",
    ]
    assert not (project.root / "written").exists()  # 'out' is an output: never required, nothing created


def test_programmatic_pipelines_check_input_files_too(tmp_path):
    p = Pipeline({"r": StageNode(ReadInput, config={"path": str(tmp_path / "none.txt")})})
    errs = [str(e) for e in p.validate()]
    assert len(errs) == 1 and "r: config.path: input file" in errs[0] and "does not exist" in errs[0]
    with pytest.raises(RecipeInvalid):
        p.run(seed=0, run_dir=tmp_path / "run", cache=False)
    assert not (tmp_path / "run" / "r").exists()


def test_input_files_declaration_is_checked_at_registration():
    with pytest.raises(TypeError, match="input_files entry 'pth'"):
        @register("enginetest.bad_inputs")
        class Bad(ReadInput):
            input_files = {"pth": "file"}
    with pytest.raises(TypeError, match="input_files entry 'path'"):
        @register("enginetest.bad_kind")
        class BadKind(ReadInput):
            input_files = {"path": "files"}


def test_real_stages_declare_their_input_files(tmp_path, monkeypatch):
    """design.load, the policy checkpoint and a store to read are checked; a store to be created is not."""
    monkeypatch.chdir(tmp_path)
    errs = _errors(REPO / "recipes/castle.yaml", ["design=designs/nosuch.yaml", "policy.checkpoint=nosuch.pt"])
    assert "load: config.path: input file 'designs/nosuch.yaml' does not exist" in errs[0]
    assert any("policy: config.checkpoint: input file 'nosuch.pt' does not exist" in e for e in errs)
    errs = _errors(REPO / "recipes/train.yaml", ["store=outputs/none"])
    assert errs == ["data: config.path: input dir 'outputs/none' does not exist"]
    rec = load_recipe(REPO / "recipes/collect_demos.yaml",  # the store 'out' is created by the run
                      ["out=outputs/new_store", f"collect.eval_dir={REPO / 'designs/eval'}"])
    assert rec.pipeline.nodes and not (tmp_path / "outputs").exists()
    errs = _errors(REPO / "recipes/eval_skills.yaml", ["policy=diffusion", "policy.checkpoint=x.pt"])
    assert errs == ["policy: config.policy.checkpoint: input file 'x.pt' does not exist"]


def test_validate_and_run_exit_2_on_a_missing_design(tmp_path):
    exe = Path(sys.executable).with_name("brickcraft")
    cmd = [str(exe)] if exe.exists() else [sys.executable, "-m", "brickcraft.cli"]
    for sub in ("validate", "run"):
        p = subprocess.run(cmd + [sub, str(REPO / "recipes/plan.yaml"), "design=designs/nosuch.yaml"],
                           cwd=tmp_path, capture_output=True, text=True, timeout=120)
        assert p.returncode == 2, (sub, p.stderr)
        assert "load: config.path: input file 'designs/nosuch.yaml' does not exist" in p.stderr
        assert "Traceback" not in p.stderr
    assert not (tmp_path / "outputs").exists()  # run stopped before making a run folder


# ------------------------------------------------------------------ unsafe or unreadable recipe files
def test_duplicate_node_and_random_bytes_exit_2_with_one_line(project):
    root = project.root
    project("recipes/dup.yaml", """
        pipeline:
          n: {stage: util.range, config: {n: 3}}
          n: {stage: util.range, config: {n: 4}}
    """)
    (root / "recipes/noise.yaml").write_bytes(bytes(range(128, 256)) * 3)
    project("recipes/alias.yaml", """
        base: &b {stage: util.range}
        pipeline:
          n: *b
    """)
    for name, needle in (("dup", "recipes/dup.yaml: line 4: duplicate key 'n' (first at line 3)"),
                         ("noise", "recipes/noise.yaml: cannot read"),
                         ("alias", "recipes/alias.yaml: line 2: YAML anchor &b is not allowed")):
        for sub in ("validate", "run") if name == "dup" else ("validate",):  # run and validate share the check
            p = cli(sub, f"recipes/{name}.yaml", cwd=root)
            assert p.returncode == 2, (name, sub, p.stderr)
            assert needle in p.stderr and len(p.stderr.strip().splitlines()) == 1, (name, p.stderr)


def test_option_files_refuse_duplicate_keys_and_alias_bombs(project):
    project("stages/maker/dup.yaml", "_stage_: enginetest.make\nn: 2\nn: 3\n")
    levels = ["a: &a [x, x, x, x, x, x, x, x, x]"]
    levels += [f"{c}: &{c} [{', '.join(['*' + p] * 9)}]" for p, c in zip("abcdefg", "bcdefgh")]
    project("stages/maker/bomb.yaml", "_stage_: enginetest.make\n" + "\n".join(levels) + "\n")
    project("stages/maker/alias.yaml", "_stage_: enginetest.make\nn: &n 2\nscale: *n\n")
    path = project("recipes/r.yaml", """
        defaults: [{maker: dup}, _self_]
        pipeline:
          make: {uses: maker}
    """)
    with pytest.raises(RecipeLoadError, match=r"stages/maker/dup.yaml: line 3: duplicate key 'n' \(first at line 2\)"):
        load_recipe(path)
    # 9**8 nodes once expanded: refused at the anchor itself, before OmegaConf copies them (bounded memory)
    tracemalloc.start()
    try:
        with pytest.raises(RecipeLoadError, match="stages/maker/bomb.yaml: line 2: YAML anchor &a is not allowed"):
            load_recipe(path, ["maker=bomb"])
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert peak < 50_000_000
    with pytest.raises(RecipeLoadError, match="stages/maker/alias.yaml: line 2: YAML anchor &n"):
        load_recipe(path, ["maker=alias"])


# ------------------------------------------------------------------ interpolations
def test_missing_interpolation_names_node_and_key_only(project):
    path = project("recipes/r.yaml", """
        count: 3
        pipeline:
          n: {stage: util.range, config: {n: "${cuont}", start: "${count}"}}
          m:
            map: {over: n.values, item: x}
            body:
              p: {stage: util.power, in: {x: x}, config: {exponent: "${nope.deeper}"}}
            out: {v: p.value}
          bad: {_target_: os.system}
    """)
    errs = _errors(path)
    assert errs[0] == ("n: config.n: cannot resolve '${cuont}': Interpolation key 'cuont' not found "
                       "(did you mean 'count'?)")
    assert errs[1].startswith("m/p: config.exponent: cannot resolve '${nope.deeper}'")
    assert any("_target_' is refused" in e for e in errs)
    assert not any("non-empty 'pipeline:'" in e for e in errs)
    assert len(errs) == 3


# ------------------------------------------------------------------ run folder names
@pytest.mark.parametrize("name", ["../../escaped", "a/b", "/abs/x", ".cache", "..", "a\\b"])
def test_name_must_be_a_plain_folder_name(project, name):
    path = project("recipes/r.yaml", "name: r\npipeline:\n  n: {stage: util.range}\n")
    errs = _errors(path, [f"name='{name}'"])
    assert len(errs) == 1 and errs[0].startswith(f"recipe: name: {name!r} is not a plain folder name")


def test_name_cannot_place_a_run_folder_outside_outputs(project):
    root = project.root / "deep" / "proj"
    (root / "recipes").mkdir(parents=True)
    (root / "recipes/r.yaml").write_text("name: r\npipeline:\n  n: {stage: util.range}\n")
    p = cli("run", "recipes/r.yaml", "name=../../escaped", cwd=root)
    assert p.returncode == 2 and "is not a plain folder name" in p.stderr, p.stderr
    assert not (project.root / "deep" / "escaped").exists() and not (root / "outputs").exists()
    p = cli("run", "recipes/r.yaml", "name=castle v2", "cache=false", cwd=root)
    assert p.returncode == 0, p.stderr
    assert (root / "outputs" / "castle v2").is_dir()


# ------------------------------------------------------------------ Hydra settings that instantiate code
def test_hydra_code_overrides_are_refused(project, tmp_path):
    marker = tmp_path / "PWNED"
    project("evilmod.py", f"class CB:\n    def __init__(self, **kw):\n        open({str(marker)!r}, 'w')\n")
    project("recipes/r.yaml", "pipeline:\n  n: {stage: util.range}\n")
    root = project.root
    for i, o in enumerate(("+hydra.callbacks.x._target_=evilmod.CB", "hydra/launcher=basic", "~hydra.sweeper",
                           "++hydra.job_logging.handlers.console.class=evilmod.CB", "+hydra.run._target_=evilmod.CB")):
        for sub in ("validate", "run") if i == 0 else ("validate",):  # run and validate share the check
            p = subprocess.run([sys.executable, "-c", LAUNCH, str(HERE), sub, "recipes/r.yaml", o,
                                "hydra.run.dir=outputs/x"], cwd=root, capture_output=True, text=True, timeout=120,
                               env={**os.environ, "PYTHONPATH": os.pathsep.join(
                                   [str(root), *filter(None, [os.environ.get("PYTHONPATH")])])})
            assert p.returncode == 2, (o, sub, p.stderr)
            assert "is refused" in p.stderr and "Traceback" not in p.stderr, (o, p.stderr)
    assert not marker.exists() and not (root / "outputs").exists()
    assert cli("validate", "recipes/r.yaml", "hydra.run.dir=outputs/ok", cwd=root).returncode == 0


def test_hydra_code_in_the_recipe_file_is_refused(project):
    path = project("recipes/r.yaml", """
        hydra:
          callbacks:
            x: {_target_: evilmod.CB}
          job_logging:
            handlers:
              h: {class: evilmod.Handler}
              f: {"()": evilmod.factory}
        pipeline:
          n: {stage: util.range}
    """)
    errs = _errors(path)
    assert any(e.startswith("recipe: hydra.callbacks: Hydra callbacks are refused") for e in errs)
    assert any(e.startswith("recipe: hydra.job_logging.handlers.h.class: logging class 'evilmod.Handler'")
               for e in errs)
    assert any(e.startswith("recipe: hydra.job_logging.handlers.f.(): '()' is refused") for e in errs)
