"""A slow toy stage for the executor tests (registered as ``enginetest.sleep``): it notes its worker's pid."""

from __future__ import annotations

import os
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from brickcraft.engine import Stage, register


@register("enginetest.sleep")
class Sleep(Stage):
    """Touch ``<pid_dir>/<pid>`` (the pid of the process running the item), then sleep ``seconds``."""

    version = "1"
    inputs = {"item": int}
    outputs = {"pid": int}
    cacheable = False

    @dataclass
    class Config:
        pid_dir: str = "."
        seconds: float = 30.0

    def run(self, ctx: Any, item: int) -> dict[str, Any]:
        Path(self.config.pid_dir, str(os.getpid())).touch()
        time.sleep(self.config.seconds)
        return {"pid": os.getpid()}


class ToyBadInput(ValueError):
    """A domain error that blames the user's input (``bad_input``), like ``StoreError`` or ``CheckpointError``."""

    bad_input = True


@register("enginetest.reject")
class Reject(Stage):
    """Raises :class:`ToyBadInput` for item ``bad`` (a bad file named in the config, say) and a plain
    ``RuntimeError`` (a bug) for item ``bug``; passes the others."""

    version = "1"
    inputs = {"item": int}
    outputs = {"ok": int}
    cacheable = False

    @dataclass
    class Config:
        bad: int = -1
        bug: int = -1

    def run(self, ctx: Any, item: int) -> dict[str, Any]:
        if item == self.config.bad:
            raise ToyBadInput(f"item {item}: the file it names is not a checkpoint")
        if item == self.config.bug:
            raise RuntimeError(f"item {item}: a bug, not bad input")
        return {"ok": item}
