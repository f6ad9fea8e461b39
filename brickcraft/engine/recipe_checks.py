"""Recipe safety and sanity checks: what a recipe may not set, and keys or names that cannot be right.

Hydra's launcher, sweeper, callbacks and logging configs can each instantiate code and the engine uses none of
them, so setting them (in a file or an override) is refused like ``_target_``. Every YAML file Hydra reads while
composing is first checked by :mod:`brickcraft.safeload` (:func:`safe_config_files`). A top-level key must be an
engine key, a config group or a variable some interpolation reads (:func:`interpolated_roots`), and ``name`` must
be a plain folder name. :mod:`brickcraft.engine.recipe` composes, validates and runs recipes with these checks.
"""

from __future__ import annotations

import contextlib
import os
import re
from pathlib import Path
from typing import Any, Collection, Iterator

from brickcraft.engine.errors import ValidationError, did_you_mean, listing
from brickcraft.engine.graph import REFUSED, find_targets
from brickcraft.safeload import SafeLoadError, load_yaml_file

ENGINE_KEYS = ("seed", "cache", "cache_dir", "executor", "workers")
_RESERVED = {"name", "pipeline", "defaults", "hydra", *ENGINE_KEYS}
# Hydra subtrees that name code to instantiate; the engine uses none of them (its own run folders and sweeps)
HYDRA_CODE = ("callbacks", "launcher", "sweeper", "job_logging", "hydra_logging")
_HYDRA_BASIC = {"launcher": "hydra._internal.core_plugins.basic_launcher.BasicLauncher",
                "sweeper": "hydra._internal.core_plugins.basic_sweeper.BasicSweeper"}
_HYDRA_WHY = "brickcraft never runs Hydra's launcher, sweeper, callbacks or logging configs, and " + REFUSED


def _shown(full: str) -> str:
    """``full`` relative to the working directory when it lies below it (shorter messages)."""
    try:
        return str(Path(full).relative_to(Path.cwd()))
    except ValueError:
        return full


@contextlib.contextmanager
def safe_config_files() -> Iterator[None]:
    """While composing, check every file Hydra reads from disk with the safe loader before OmegaConf sees it.

    OmegaConf expands YAML aliases into full copies (a 1 kB alias bomb in an option file takes minutes and GBs)
    and reports duplicate keys as a raw ConstructorError; the safe loader refuses both with file and line.
    Hydra keeps one class per config-source scheme; its ``file://`` source is wrapped for the duration only.
    """
    from hydra._internal.sources_registry import SourcesRegistry
    from hydra.core.plugins import Plugins

    Plugins.instance()  # plugin discovery may re-import the source modules: patch the class it registered
    source = SourcesRegistry.instance().resolve("file")
    original = source.load_config

    def load_config(self: Any, config_path: str) -> Any:
        full = os.path.realpath(os.path.join(self.path, self._normalize_file_name(config_path)))
        if os.path.isfile(full):
            try:
                load_yaml_file(full)
            except SafeLoadError as exc:
                raise SafeLoadError(_shown(full), exc.detail) from None
        return original(self, config_path)

    source.load_config = load_config  # type: ignore[method-assign]
    try:
        yield
    finally:
        source.load_config = original  # type: ignore[method-assign]


def hydra_code_override(o: str) -> ValidationError | None:
    """An error for an override that sets a Hydra subtree able to instantiate code (``+hydra.callbacks.x=...``,
    ``hydra/launcher=...``, a ``_target_`` or ``()`` key under ``hydra``), else None."""
    key = o.split("=", 1)[0].strip().lstrip("+~").replace("/", ".")
    parts = key.split(".")
    if parts[0] != "hydra":
        return None
    if len(parts) > 1 and parts[1] in HYDRA_CODE:
        return ValidationError("recipe", key, f"override '{o}' is refused: {_HYDRA_WHY}")
    if "_target_" in parts or "()" in parts:
        return ValidationError("recipe", key, f"override '{o}': '_target_' is refused: {REFUSED}")
    return None


_INTERP = re.compile(r"\$\{")
_PATH_HEAD = re.compile(r"\s*['\"]?([A-Za-z_][\w-]*)")


def interpolated_roots(text: str) -> set[str]:
    """Top-level key names that the interpolations in ``text`` read.

    ``${design}`` -> design, ``${overlay._stage_}`` -> overlay, ``${oc.select:overlay.floor,0.25}`` -> overlay
    (each resolver argument that looks like a key path counts); relative ``${.x}`` reads no top-level key.
    """
    roots: set[str] = set()
    for m in _INTERP.finditer(text):
        depth, i = 1, m.end()
        while i < len(text) and depth:  # the matching brace (nested ${...} are visited by finditer too)
            depth += {"{": 1, "}": -1}.get(text[i], 0)
            i += 1
        body = text[m.end():i - 1]
        name, colon, args = body.partition(":")
        pieces = args.split(",") if colon and not name.strip().startswith(("'", '"')) else [body]
        for piece in pieces:
            head = _PATH_HEAD.match(piece)
            if head:
                roots.add(head.group(1))
    return roots


def _strings(obj: Any) -> Iterator[str]:
    if isinstance(obj, str):
        yield obj
    elif isinstance(obj, dict):
        for k, v in obj.items():
            yield from _strings(k)
            yield from _strings(v)
    elif isinstance(obj, (list, tuple)):
        for v in obj:
            yield from _strings(v)


def unknown_top_level(raw: dict[str, Any], groups: set[str], also_read: Any = None,
                      added: Collection[str] = ()) -> list[ValidationError]:
    """Top-level keys of ``raw`` that are no engine key, no config group, not ``added`` by a ``+key=`` override
    and no variable that an interpolation in ``raw`` or ``also_read`` (the hydra node: ``hydra.run.dir:
    runs/${variant}``) reads."""
    used: set[str] = set()
    for text in _strings([raw, also_read]):
        if "${" in text:
            used |= interpolated_roots(text)
    valid = _RESERVED | groups | used
    engine = listing(_RESERVED - {"hydra", "defaults"})
    kinds = f"an engine key ({engine}), a config group ({listing(groups)})" if groups else f"an engine key ({engine})"
    errors = []
    for k in (str(k) for k in raw):
        if k not in valid and k not in added:
            errors.append(ValidationError("recipe", k, f"unknown top-level key '{k}'"
                                          f"{did_you_mean(k, sorted(valid - {'hydra', 'defaults'}))}; a top-level key "
                                          f"is {kinds} or a variable the recipe reads as ${{{k}}}"))
    return errors


def hydra_errors(cfg: Any) -> list[ValidationError]:
    """Code-capable settings in the composed ``hydra`` node (from the recipe file, an option file, defaults)."""
    from omegaconf import DictConfig, OmegaConf
    from omegaconf.errors import OmegaConfBaseException

    if not isinstance(cfg, DictConfig) or "hydra" not in cfg:
        return []
    h = OmegaConf.to_container(cfg.hydra, resolve=False)
    errors = []
    if h.get("callbacks"):
        errors.append(ValidationError("recipe", "hydra.callbacks", f"Hydra callbacks are refused: {_HYDRA_WHY}"))
    for k, target in _HYDRA_BASIC.items():
        node = h.get(k) or {}
        got = node.get("_target_") if isinstance(node, dict) else node
        if got != target:
            errors.append(ValidationError("recipe", f"hydra.{k}", f"Hydra {k} {got!r} is refused: {_HYDRA_WHY}"))
        elif isinstance(node, dict):
            node.pop("_target_")  # the basic one, as Hydra composes it for every recipe
    for t in find_targets({k: v for k, v in h.items() if k != "callbacks"}, keys=("_target_", "()"), prefix="hydra"):
        errors.append(ValidationError("recipe", t, f"'{t.rsplit('.', 1)[-1]}' is refused: {_HYDRA_WHY}"))
    for k in ("job_logging", "hydra_logging"):  # logging's dictConfig imports each 'class' it is given
        for kind in ("handlers", "formatters", "filters"):
            for name, spec in ((h.get(k) or {}).get(kind) or {}).items():
                cls = spec.get("class") if isinstance(spec, dict) else None
                if cls is not None and not str(cls).startswith("logging."):
                    errors.append(ValidationError("recipe", f"hydra.{k}.{kind}.{name}.class",
                                                  f"logging class {cls!r} is refused: {_HYDRA_WHY}"))
    for k in ("run", "sweep"):  # a run folder that does not resolve would silently fall back to outputs/<name>/
        try:
            str(cfg.hydra[k].dir)
        except OmegaConfBaseException as exc:
            errors.append(ValidationError("recipe", f"hydra.{k}.dir", f"cannot resolve "
                                          f"{h.get(k, {}).get('dir')!r}: {str(exc).splitlines()[0]}"))
    return errors


def name_error(name: Any) -> ValidationError | None:
    """``name`` becomes the folder ``outputs/<name>/``: no separators, no leading dot, nothing that climbs out."""
    n = str(name)
    if not n or (not n.startswith(".") and not any(c in n for c in "/\\\0:") and n.strip() == n):
        return None  # "" falls back to the recipe file's stem
    return ValidationError("recipe", "name", f"{n!r} is not a plain folder name (it names the run folder "
                           "outputs/<name>/): no '/', '\\', ':' or leading '.'; use hydra.run.dir=DIR to choose "
                           "another place")
