"""Recipes: Hydra 1.3 composition, validation, run folders and multirun sweeps.

A recipe is a Hydra primary config (``recipes/NAME.yaml``). Config groups are looked up in the recipe's own
folder and in ``stages/`` beside the recipe's parent folder (``recipes/x.yaml`` -> ``../stages``). Top-level keys
the engine reads: ``name``, ``pipeline`` (the nodes), ``seed`` (0), ``cache`` (true), ``cache_dir``
(``outputs/.cache``), ``executor`` (serial), ``workers`` (cpu count).

Any other top-level key must be a config group selected in ``defaults:`` or a recipe variable that some
interpolation uses (``design: ...`` read as ``${design}``); anything else is an error with the nearest names,
so a typo such as ``cahce: false`` cannot pass unnoticed. Every YAML file Hydra reads for a recipe (the recipe,
the option files it selects) is first checked by :mod:`brickcraft.safeload`: anchors/aliases and duplicate
keys are refused. Hydra's launcher, sweeper, callbacks and logging configs are never used by the engine (it
makes its own run folders and sweeps) and, since each of them can instantiate code, setting them is refused
like ``_target_``. ``name`` becomes a folder under ``outputs/``, so it must be a plain folder name. These
checks live in :mod:`brickcraft.engine.recipe_checks`.
"""

from __future__ import annotations

import datetime as _dt
import json
import logging
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Sequence

import yaml

from brickcraft.atomic import atomic_write_text
from brickcraft.engine.errors import RecipeInvalid, RecipeLoadError, ValidationError, did_you_mean, listing
from brickcraft.engine.executors import EXECUTORS
from brickcraft.engine.graph import REFUSED, find_targets, list_options
from brickcraft.engine.pipeline import Pipeline
from brickcraft.engine.recipe_checks import (  # HYDRA_CODE, interpolated_roots: re-exported
    ENGINE_KEYS, HYDRA_CODE, hydra_code_override, hydra_errors, interpolated_roots, name_error, safe_config_files,
    unknown_top_level)
from brickcraft.engine.runner import RunResult, run_pipeline
from brickcraft.safeload import SafeLoadError, load_yaml_file

log = logging.getLogger("brickcraft.engine")


@dataclass
class Recipe:
    """A composed, validated recipe.

    Attributes:
        path: the recipe file. cfg: the composed config (``hydra`` node included). overrides: the task
        overrides as given. pipeline: the parsed nodes. option_dirs: folders searched for config groups.
    """

    path: Path
    cfg: Any
    overrides: list[str]
    pipeline: Pipeline
    option_dirs: tuple[Path, ...]
    hydra_overrides: list[str] = field(default_factory=list)

    @property
    def name(self) -> str:
        return str(self.cfg.get("name") or self.path.stem)


def option_dirs_for(recipe_path: Path) -> tuple[Path, ...]:
    """Folders searched for config groups: the recipe's folder, ``../stages``, and ``./stages`` beside it."""
    d = recipe_path.resolve().parent
    return tuple(p for p in (d, d.parent / "stages", d / "stages") if p.is_dir())


def _engine_override(o: str) -> str:
    key = o.split("=", 1)[0]
    return f"++{o}" if key in ENGINE_KEYS else o


def _group_option_named_null(o: str, dirs: Sequence[Path]) -> str:
    """``policy=null`` selects the option file ``null.yaml`` when a group has one (``stages/policy/null.yaml``,
    the null-policy control); Hydra would read the bare word as "no option" and drop the group."""
    key, sep, value = o.partition("=")
    if sep and value == "null" and key.isidentifier() and any((d / key / "null.yaml").is_file() for d in dirs):
        return f"{key}='null'"
    return o


def _check_file(path: Path) -> dict:
    """The recipe file's raw mapping; one clear error for a missing, non-UTF-8, malformed or unsafe file."""
    if not path.exists():
        raise RecipeLoadError(f"recipe not found: {path}")
    if path.suffix not in (".yaml", ".yml"):
        raise RecipeLoadError(f"recipe must be a .yaml file: {path}")
    try:
        data = load_yaml_file(path)  # refuses anchors/aliases and duplicate keys (a node given twice)
    except SafeLoadError as exc:  # not UTF-8, unreadable, or YAML that is malformed or unsafe
        what = "recipe" if exc.detail.startswith("cannot read") else "malformed YAML in"
        raise RecipeLoadError(f"{what} {exc}") from None
    if not isinstance(data, dict):
        raise RecipeLoadError(f"recipe {path} must be a YAML mapping (name:, pipeline:, ...), got "
                              f"{type(data).__name__}")
    return data


def compose(path: str | Path, overrides: Sequence[str] = ()) -> Any:
    """Compose the recipe with Hydra (``return_hydra_config=True``); clear errors for every failure.

    Raises:
        RecipeLoadError: missing file, malformed YAML, a bad override.
        RecipeInvalid: an unknown config group option (listing the options that exist).
    """
    from hydra import compose as hydra_compose
    from hydra import initialize_config_dir
    from hydra.core.global_hydra import GlobalHydra
    from hydra.errors import HydraException, MissingConfigException
    from omegaconf.errors import OmegaConfBaseException

    path = Path(path)
    _check_file(path)
    refused = [e for e in (hydra_code_override(o) for o in overrides) if e is not None]
    if refused:
        raise RecipeInvalid(refused, str(path))
    dirs = option_dirs_for(path)
    extra = list(dirs[1:])
    ovr = [_group_option_named_null(_engine_override(o), dirs) for o in overrides]
    if extra and not any(o.startswith("hydra.searchpath=") for o in ovr):
        ovr.append("hydra.searchpath=[" + ",".join(f"file://{d}" for d in extra) + "]")
    GlobalHydra.instance().clear()
    try:
        with initialize_config_dir(config_dir=str(path.resolve().parent), version_base="1.3",
                                   job_name=path.stem), safe_config_files():
            return hydra_compose(config_name=path.stem, overrides=ovr, return_hydra_config=True)
    except SafeLoadError as exc:
        raise RecipeLoadError(f"{path}: malformed YAML in {exc}") from None
    except yaml.YAMLError as exc:  # what the safe loader let through and OmegaConf still refused
        raise RecipeLoadError(f"{path}: malformed YAML: {' '.join(str(exc).split())}") from None
    except MissingConfigException as exc:
        raise _missing_option(exc, path, dirs) from None
    except (HydraException, OmegaConfBaseException, ValueError) as exc:
        unknown = _unknown_override_key(exc, path, overrides)
        if unknown is not None:
            raise unknown from None
        msg = " ".join(str(exc).split("\n")[:2]).strip()
        raise RecipeLoadError(f"{path}: {msg}") from None
    finally:
        GlobalHydra.instance().clear()


def _unknown_override_key(exc: Exception, path: Path, overrides: Sequence[str]) -> Exception | None:
    """Hydra's "Could not override 'a.b'" as an unknown-key error naming the nearest valid keys."""
    m = re.search(r"Could not override '([^']+)'", str(exc))
    if not m:
        return None
    key = m.group(1)
    rest = [o for o in overrides if o.split("=", 1)[0].lstrip("+~") != key]
    try:
        node = compose(path, rest)
    except Exception:  # the rest does not compose either: keep Hydra's own message
        return None
    parts = key.split(".")
    for i, part in enumerate(parts):  # stop at the first part that does not exist
        keys = list(node.keys()) if hasattr(node, "keys") else []
        if part not in keys or i == len(parts) - 1:
            break
        node = node[part]
    valid = sorted(str(k) for k in keys if str(k) != "hydra")
    parent, leaf = ".".join(parts[:i]), part
    where = parent or "the recipe"
    if leaf in keys:  # the key exists: its new value brings keys the recipe does not have (a mapping)
        inner = re.search(r"Key '([^']+)' is not in struct", str(exc))
        new = f" (new key '{inner.group(1)}')" if inner else ""
        msg = (f"cannot override '{key}' with a value that adds keys{new}; write ++{key}=... to replace it, or "
               f"+{key}.<new key>=... to add one")
        return RecipeInvalid([ValidationError("recipe", key, msg)], str(path))
    msg = (f"unknown config key '{leaf}' in {where}{did_you_mean(leaf, valid)}; valid keys: {listing(valid)} "
           f"(use +{key}=... to add a new key)")
    return RecipeInvalid([ValidationError("recipe", key, msg)], str(path))


def _missing_option(exc: Exception, path: Path, dirs: tuple[Path, ...]) -> Exception:
    m = re.search(r"Could not find '([^']+)'", str(exc))
    if not m or "/" not in m.group(1):
        return RecipeLoadError(f"{path}: {str(exc).splitlines()[0]}")
    group, _, opt = m.group(1).rpartition("/")
    options = list_options(group, dirs)
    if not options:
        msg = f"no config group '{group}' (no folder stages/{group}/ or {group}/ beside the recipe)"
    else:
        msg = f"unknown option '{opt}' for '{group}'{did_you_mean(opt, options)}; options in stages/{group}/: " \
              f"{listing(options)}"
    return RecipeInvalid([ValidationError("recipe", group, msg)], str(path))


def _plain(cfg: Any) -> tuple[dict[str, Any], list[ValidationError]]:
    """The resolved recipe (``hydra`` left out) and an error for every value that does not resolve."""
    from omegaconf import DictConfig, OmegaConf
    from omegaconf.errors import OmegaConfBaseException

    if not isinstance(cfg, DictConfig):
        return dict(cfg), []
    errors: list[ValidationError] = []
    out: dict[str, Any] = {}
    for k in cfg:
        if k == "hydra":
            continue
        try:
            node = cfg[k]
            out[k] = OmegaConf.to_container(node, resolve=True) if OmegaConf.is_config(node) else node
        except OmegaConfBaseException:
            errors.extend(_resolution_errors(cfg, k))
    return out, errors


def _key_label(parts: Sequence[Any]) -> str:
    return "".join(f"[{p}]" if isinstance(p, int) else (f".{p}" if i else str(p)) for i, p in enumerate(parts))


def _locate(parts: Sequence[Any]) -> tuple[str, str]:
    """(node path, key) of a config location: ``pipeline.m.body.d.config.x`` -> (``m/d``, ``config.x``)."""
    if len(parts) >= 2 and parts[0] == "pipeline":
        node, rest = str(parts[1]), list(parts[2:])
        while len(rest) >= 2 and rest[0] == "body":
            node, rest = f"{node}/{rest[1]}", rest[2:]
        return node, _key_label(rest)
    return "recipe", _key_label(parts)


def _resolution_errors(cfg: Any, top: str) -> list[ValidationError]:
    """One error per value under ``cfg[top]`` whose interpolation fails, naming its node and key."""
    from omegaconf import DictConfig, ListConfig, OmegaConf
    from omegaconf.errors import OmegaConfBaseException

    found: list[ValidationError] = []

    def walk(node: Any, parts: tuple[Any, ...], keys: Sequence[Any]) -> None:
        raw = OmegaConf.to_container(node, resolve=False)
        for k in keys:
            here = parts + (k,)
            try:
                v = node[k]
            except OmegaConfBaseException as exc:
                msg = str(exc).splitlines()[0]
                m = re.search(r"Interpolation key '([^']+)' not found", msg)
                if m:  # name the nearest keys next to the missing one
                    parent, _, leaf = m.group(1).rpartition(".")
                    near = OmegaConf.select(cfg, parent) if parent else cfg
                    if isinstance(near, DictConfig):
                        msg += did_you_mean(leaf, [str(x) for x in near.keys() if x != "hydra"])
                node_name, where = _locate(here)
                found.append(ValidationError(node_name, where, f"cannot resolve {raw[k]!r}: {msg}"))
                continue
            if isinstance(v, (DictConfig, ListConfig)) and not OmegaConf.is_interpolation(node, k):
                walk(v, here, list(v.keys()) if isinstance(v, DictConfig) else range(len(v)))

    walk(cfg, (), [top])
    return found


def _choices(cfg: Any) -> dict[str, str]:
    try:
        ch = cfg.hydra.runtime.choices
        return {str(k): str(v) for k, v in ch.items() if not str(k).startswith("hydra/")}
    except Exception:
        return {}


def added_keys(overrides: Sequence[str]) -> set[str]:
    """Top-level keys that ``+key=value`` overrides add on purpose (Hydra's "new key" syntax)."""
    return {o.split("=", 1)[0].lstrip("+").split(".", 1)[0] for o in overrides if o.startswith("+")}


def validate_recipe(cfg: Any, option_dirs: Sequence[Path] = (), added: Sequence[str] = ()) -> list[ValidationError]:
    """Every validation error of a composed recipe (a DictConfig from :func:`compose`, or a plain dict).

    ``added``: top-level keys a ``+key=...`` override added on purpose (not reported as unknown). Values that do
    not resolve are reported (node and key) without the wiring checks, which need them.
    """
    from omegaconf import DictConfig, OmegaConf

    raw = OmegaConf.to_container(cfg, resolve=False) if isinstance(cfg, DictConfig) else dict(cfg)
    raw_hydra = raw.pop("hydra", None)
    data, unresolved = _plain(cfg)
    errors = list(unresolved)
    errors.extend(unknown_top_level(raw, {k.split("/", 1)[0] for k in _choices(cfg)}, raw_hydra, set(added)))
    errors.extend(hydra_errors(cfg))
    for t in find_targets({k: v for k, v in raw.items() if k != "pipeline"}):
        errors.append(ValidationError("recipe", t, f"'_target_' is refused: {REFUSED}"))
    if unresolved:  # the wiring checks need the resolved values; still refuse any _target_ in the nodes
        for t in find_targets(raw.get("pipeline"), prefix="pipeline"):
            errors.append(ValidationError("recipe", t, f"'_target_' is refused: {REFUSED}"))
        return errors
    if "name" in data:
        bad = name_error(data["name"])
        if bad is not None:
            errors.append(bad)
    if "seed" in data and (not isinstance(data["seed"], int) or isinstance(data["seed"], bool)):
        errors.append(ValidationError("recipe", "seed", f"must be an integer, got {data['seed']!r}"))
    if "cache" in data and not isinstance(data["cache"], bool):
        errors.append(ValidationError("recipe", "cache", f"must be true or false, got {data['cache']!r}"))
    if data.get("executor") is not None and data["executor"] not in EXECUTORS:
        errors.append(ValidationError("recipe", "executor", f"unknown executor {data['executor']!r}"
                                      f"{did_you_mean(str(data['executor']), EXECUTORS)}; choose {listing(EXECUTORS)}"))
    w = data.get("workers")
    if w is not None and (not isinstance(w, int) or isinstance(w, bool) or w < 1):
        errors.append(ValidationError("recipe", "workers", f"must be a positive integer, got {w!r}"))
    nodes = data.get("pipeline")
    if not isinstance(nodes, dict) or not nodes:
        errors.append(ValidationError("recipe", "pipeline", "the recipe needs a non-empty 'pipeline:' mapping of "
                                      "nodes"))
        return errors
    groups = dict(data)
    groups["__choices__"] = _choices(cfg)
    p = Pipeline.from_dict(nodes, groups=groups, option_dirs=tuple(Path(d) for d in option_dirs))
    errors.extend(p.validate())
    return errors


def load_recipe(path: str | Path, overrides: Sequence[str] = ()) -> Recipe:
    """Compose and validate a recipe; raises :class:`RecipeInvalid` with every error, or RecipeLoadError."""
    path = Path(path)
    cfg = compose(path, overrides)
    dirs = option_dirs_for(path)
    errors = validate_recipe(cfg, dirs, sorted(added_keys(overrides)))
    if errors:
        raise RecipeInvalid(errors, str(path))
    data, _ = _plain(cfg)
    groups = dict(data)
    groups["__choices__"] = _choices(cfg)
    p = Pipeline.from_dict(data["pipeline"], groups=groups, option_dirs=dirs)
    p.validate()  # resolves stage classes and configs
    task = [o for o in overrides if not o.startswith("hydra.")]
    hyd = [o for o in overrides if o.startswith("hydra.")]
    return Recipe(path=path, cfg=cfg, overrides=task, pipeline=p, option_dirs=dirs, hydra_overrides=hyd)


def _timestamp() -> str:
    return _dt.datetime.now().strftime("%Y-%m-%d_%H-%M-%S")


def _unique(d: Path) -> Path:
    if not d.exists():
        return d
    i = 1
    while Path(f"{d}_{i}").exists():
        i += 1
    return Path(f"{d}_{i}")


def _recipe_run_dir(recipe: Recipe) -> str | None:
    """``hydra.run.dir`` when the recipe file itself sets it (resolved), else None."""
    try:
        raw = load_yaml_file(recipe.path) or {}
        if isinstance(raw.get("hydra"), dict) and isinstance(raw["hydra"].get("run"), dict) \
                and raw["hydra"]["run"].get("dir"):
            return str(recipe.cfg.hydra.run.dir)
    except Exception:  # an unresolvable interpolation: fall back to the default folder
        return None
    return None


def _override_value(overrides: Sequence[str], key: str) -> str | None:
    for o in overrides:
        k, _, v = o.partition("=")
        if k.lstrip("+") == key:
            return v
    return None


def write_snapshot(run_dir: Path, recipe: Recipe) -> None:
    """``.hydra/config.yaml`` (resolved), ``.hydra/overrides.yaml``, ``.hydra/hydra.yaml``."""
    from omegaconf import OmegaConf

    hd = run_dir / ".hydra"
    hd.mkdir(parents=True, exist_ok=True)
    data, _ = _plain(recipe.cfg)
    atomic_write_text(hd / "config.yaml", yaml.safe_dump(data, sort_keys=False))
    atomic_write_text(hd / "overrides.yaml", yaml.safe_dump(list(recipe.overrides)))
    hydra_node = OmegaConf.to_container(recipe.cfg.hydra, resolve=False) if "hydra" in recipe.cfg else {}
    atomic_write_text(hd / "hydra.yaml", yaml.safe_dump({"hydra": hydra_node, "brickcraft": {
        "recipe": str(recipe.path), "option_dirs": [str(d) for d in recipe.option_dirs],
        "hydra_overrides": recipe.hydra_overrides}}, sort_keys=False))


def _json_safe(v: Any) -> Any:
    if isinstance(v, (bool, int, float, str)) or v is None:
        return v
    try:
        import numpy as np

        if isinstance(v, np.generic):
            return v.item()
    except ImportError:  # pragma: no cover
        pass
    return repr(v)


def run_loaded(recipe: Recipe, run_dir: Path) -> RunResult:
    """Run a loaded recipe in ``run_dir``: snapshot, ``run.log``, ``timings.json``, ``metrics.json``."""
    run_dir.mkdir(parents=True, exist_ok=True)
    write_snapshot(run_dir, recipe)
    cfg = recipe.cfg
    logger = logging.getLogger("brickcraft")
    handler = logging.FileHandler(run_dir / "run.log", mode="a", encoding="utf-8")
    handler.setFormatter(logging.Formatter("%(asctime)s %(levelname)s %(name)s: %(message)s"))
    logger.addHandler(handler)
    prev_level = logger.level
    if logger.level == logging.NOTSET or logger.level > logging.INFO:
        logger.setLevel(logging.INFO)
    try:
        log.info("recipe %s -> %s (overrides: %s)", recipe.path, run_dir, " ".join(recipe.overrides) or "none")
        result = run_pipeline(recipe.pipeline, seed=int(cfg.get("seed", 0) or 0), run_dir=run_dir,
                              cache=bool(cfg.get("cache", True)),
                              cache_dir=Path(str(cfg.get("cache_dir") or "outputs/.cache")).resolve(),
                              executor=str(cfg.get("executor") or "serial"), workers=cfg.get("workers"),
                              log_file=(run_dir / "run.log").resolve(), source=str(recipe.path))
        atomic_write_text(run_dir / "timings.json", json.dumps({"total_s": round(result.wall_s, 6),
                                                                "nodes": result.timings}, indent=2))
        atomic_write_text(run_dir / "metrics.json", json.dumps({k: _json_safe(v) for k, v in
                                                                result.metrics.items()}, indent=2))
        log.info("done in %.2f s: %d cache hits, %d misses", result.wall_s, result.cache_hits, result.cache_misses)
        return result
    except Exception as exc:
        import traceback

        log.error("run failed: %s", exc)
        details = getattr(exc, "details", "") or traceback.format_exc()
        handler.acquire()
        try:  # the traceback goes to run.log only; the console shows one line (or --debug's traceback)
            handler.stream.write(details if details.endswith("\n") else details + "\n")
            handler.flush()
        finally:
            handler.release()
        raise
    finally:
        logger.removeHandler(handler)
        handler.close()
        logger.setLevel(prev_level)


def run_recipe(path: str | Path, overrides: Sequence[str] = (), multirun: bool = False) -> list[RunResult]:
    """Compose, validate and run a recipe (every job of a ``multirun`` sweep); returns one result per job.

    Run folders: ``hydra.run.dir`` when given, else ``outputs/<name>/<YYYY-MM-DD_HH-MM-SS>/``; a sweep goes to
    ``hydra.sweep.dir`` (default ``outputs/<name>/<timestamp>_multirun/``) with one ``<job number>/`` per job.
    Every job is validated before the first one runs.
    """
    path = Path(path)
    jobs = expand_sweep(overrides) if multirun else [list(overrides)]
    recipes = [load_recipe(path, job) for job in jobs]
    results = []
    if multirun:
        sweep = _override_value(overrides, "hydra.sweep.dir")
        base = Path(sweep) if sweep else _unique(Path("outputs") / recipes[0].name / f"{_timestamp()}_multirun")
        for i, r in enumerate(recipes):
            log.info("multirun job %d/%d: %s", i + 1, len(recipes), " ".join(r.overrides))
            results.append(run_loaded(r, base / str(i)))
        return results
    r = recipes[0]
    given = _override_value(overrides, "hydra.run.dir") or _recipe_run_dir(r)
    run_dir = Path(given) if given else _unique(Path("outputs") / r.name / _timestamp())
    return [run_loaded(r, run_dir)]


def expand_sweep(overrides: Sequence[str]) -> list[list[str]]:
    """Hydra basic-sweeper expansion: ``a=1,2 b=x,y`` -> the 4 jobs' override lists (hydra.* kept in each)."""
    from hydra._internal.core_plugins.basic_sweeper import BasicSweeper
    from hydra.core.override_parser.overrides_parser import OverridesParser
    from hydra.errors import HydraException

    hyd = [o for o in overrides if o.startswith("hydra.")]
    task = [o for o in overrides if not o.startswith("hydra.")]
    try:
        parsed = OverridesParser.create().parse_overrides([_engine_override(o) for o in task])
        batches = BasicSweeper.split_arguments(parsed, None)[0]
    except HydraException as exc:
        raise RecipeLoadError(f"bad sweep override: {str(exc).splitlines()[0]}") from None
    return [[o[2:] if o.startswith("++") and o[2:].split("=")[0] in ENGINE_KEYS else o for o in b] + hyd
            for b in batches]
