"""Engine errors: validation errors (collected and raised all at once) and run failures."""

from __future__ import annotations

import difflib
from dataclasses import dataclass
from typing import Iterable


@dataclass(frozen=True)
class ValidationError:
    """One problem found in a recipe before anything runs.

    Attributes:
        node: the node's path (``plan``, ``steps/ground``), or ``recipe`` for top-level problems.
        where: the port or key (``in.structure``, ``config.blur``, ``stage``).
        message: what is wrong, with the nearest valid names.
    """

    node: str
    where: str
    message: str

    def __str__(self) -> str:
        loc = f"{self.node}: {self.where}" if self.where else self.node
        return f"{loc}: {self.message}"


class EngineError(Exception):
    """Base class of the engine's errors."""


class RecipeInvalid(EngineError):
    """The recipe (or a programmatic pipeline) has validation errors; ``errors`` holds all of them."""

    def __init__(self, errors: Iterable[ValidationError], source: str = "") -> None:
        self.errors = list(errors)
        self.source = source
        head = f"{source}: " if source else ""
        n = len(self.errors)
        lines = [f"{head}{n} validation error{'s' if n != 1 else ''}:"] + [f"  - {e}" for e in self.errors]
        super().__init__("\n".join(lines))


class RecipeLoadError(EngineError):
    """The recipe file cannot be read or composed (missing file, malformed YAML, bad override)."""


class ConfigKeyError(ValueError):
    """Raised by a Config's ``__post_init__`` to blame one of its keys; validation reports it as ``config.<key>``
    (a plain ``ValueError`` is reported against the whole ``config``)."""

    def __init__(self, key: str, message: str) -> None:
        self.key = key
        super().__init__(message)


class StageFailed(EngineError):
    """A stage raised while running; ``node`` names it and ``details`` holds the original traceback text.

    ``bad_input``: the stage's error blames the user's input (see :func:`is_bad_input`); the CLI exits 2.
    """

    def __init__(self, node: str, message: str, details: str = "", bad_input: bool = False) -> None:
        self.node = node
        self.reason = message
        self.details = details
        self.bad_input = bool(bad_input)
        super().__init__(f"node {node!r} failed: {message}")


def is_bad_input(exc: BaseException) -> bool:
    """Whether ``exc`` blames the user's input (a file, a setting) rather than the code.

    Domain errors say so with a class attribute ``bad_input = True`` (e.g. ``StoreError``, ``CheckpointError``),
    so that the domain packages need not import the engine.
    """
    return bool(getattr(exc, "bad_input", False))


def did_you_mean(name: str, candidates: Iterable[str], n: int = 3) -> str:
    """`` (did you mean 'x'?)`` with the closest candidates, or ``""``."""
    close = difflib.get_close_matches(str(name), list(candidates), n=n, cutoff=0.5)
    if not close:
        return ""
    return " (did you mean " + " or ".join(repr(c) for c in close) + "?)"


def listing(names: Iterable[str], limit: int = 30) -> str:
    """``a, b, c`` (sorted; elided past ``limit``), or ``(none)``."""
    names = sorted(set(names))
    if not names:
        return "(none)"
    more = f", ... ({len(names) - limit} more)" if len(names) > limit else ""
    return ", ".join(names[:limit]) + more
