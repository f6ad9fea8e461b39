"""The stage contract: typed ports, a version, a config dataclass, and ``run``.

A stage is a class::

    @register("reasoning.dfs")
    class PlanStage(Stage):
        version = "1"
        inputs = {"structure": Structure}
        outputs = {"plan": AssemblyPlan}

        @dataclass
        class Config:
            skills: str = "paper"

        def run(self, ctx, structure):
            return {"plan": plan_assembly(structure, self.config.skills)}

``run`` receives one keyword per input port and returns a dict with one entry per output port.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from pathlib import Path
from typing import Any, ClassVar, Mapping

INPUT_KINDS = ("file", "dir")


@dataclass
class NoConfig:
    """Config of a stage that takes none."""


class Stage:
    """Base class of every stage.

    Class attributes:
        name: registry name (set by :func:`register`).
        version: bump when outputs change for the same inputs and config (part of the cache key).
        inputs: port name -> Python type. ``typing.Any`` accepts anything.
        outputs: port name -> Python type.
        optional_inputs: input ports that may stay unbound (``run`` then gets None).
        Config: a dataclass of config fields; recipe keys are checked against it.
        cacheable: False for stages whose outputs are live handles (a simulator) or side effects.
        seeded: False when outputs do not depend on ``ctx.seed``; the seed then stays out of the cache key, so
            a re-run with another seed still reuses the result (default True: the seed is part of the key).
        input_files: config keys that name files or folders the stage reads, key -> ``"file"`` | ``"dir"``
            (a dotted key reaches into a dict field: ``"policy.checkpoint"``). Validation checks that each one
            exists, as :meth:`resolve_input` finds it, before anything runs; ``""`` and None mean "not given"
            and a list or dict value is checked item by item. Never list outputs (files the stage creates).
    """

    name: ClassVar[str] = ""
    version: ClassVar[str] = "1"
    inputs: ClassVar[dict[str, Any]] = {}
    outputs: ClassVar[dict[str, Any]] = {}
    optional_inputs: ClassVar[frozenset[str]] = frozenset()
    Config: ClassVar[type] = NoConfig
    cacheable: ClassVar[bool] = True
    seeded: ClassVar[bool] = True
    input_files: ClassVar[Mapping[str, str]] = {}

    def __init__(self, config: Any = None) -> None:
        self.config = config if config is not None else self.Config()

    def run(self, ctx: Any, **inputs: Any) -> dict[str, Any]:  # pragma: no cover - abstract
        raise NotImplementedError(f"stage {self.name!r} does not implement run()")

    def cache_salt(self) -> Any:
        """Extra content for the cache key beyond config and inputs (default None).

        A stage that reads a file named in its config should return the file's bytes or digest here, so an
        edited file is not served from the cache.
        """
        return None

    @classmethod
    def resolve_input(cls, key: str, value: str) -> Path:
        """Where the stage will look for the input ``value`` of config ``key`` (see ``input_files``).

        The default is the path as given (relative to the working directory); a stage that also looks
        elsewhere (the repository root, a package's weights folder) overrides this with the same rule.
        """
        return Path(value)

    @classmethod
    def config_fields(cls) -> dict[str, dataclasses.Field]:
        return {f.name: f for f in dataclasses.fields(cls.Config)}


_REGISTRY: dict[str, type[Stage]] = {}


def register(name: str):
    """Class decorator: register a Stage subclass under ``name`` (e.g. ``segmentation.color``)."""

    def deco(cls: type[Stage]) -> type[Stage]:
        if not (isinstance(cls, type) and issubclass(cls, Stage)):
            raise TypeError(f"@register({name!r}) must decorate a Stage subclass, got {cls!r}")
        if not dataclasses.is_dataclass(cls.Config):
            raise TypeError(f"stage {name!r}: Config must be a dataclass")
        fields = {f.name for f in dataclasses.fields(cls.Config)}
        for key, kind in dict(cls.input_files).items():  # a typo here would silently skip the check
            if kind not in INPUT_KINDS or key.split(".", 1)[0] not in fields:
                raise TypeError(f"stage {name!r}: input_files entry {key!r}: {kind!r} must name a Config field "
                                f"and one of {INPUT_KINDS}")
        prev = _REGISTRY.get(name)
        if prev is not None and prev is not cls and (prev.__module__, prev.__qualname__) != (cls.__module__, cls.__qualname__):
            raise ValueError(f"stage name {name!r} registered twice: {prev.__module__}.{prev.__qualname__} "
                             f"and {cls.__module__}.{cls.__qualname__}")
        cls.name = name
        _REGISTRY[name] = cls
        return cls

    return deco


def registered_stages() -> dict[str, type[Stage]]:
    """The stages registered so far, without importing plugins (:func:`brickcraft.engine.plugins.registry` loads
    the built-ins and entry points first)."""
    return dict(_REGISTRY)


def unregister(name: str) -> None:
    """Forget the stage registered under ``name`` (tests that register throw-away stages)."""
    _REGISTRY.pop(name, None)
