"""Stage discovery through the ``brickcraft.stages`` entry-point group, and ``brickcraft plan`` forwarding."""

from __future__ import annotations

import logging
import sys
import types
from dataclasses import dataclass

import pytest

from brickcraft import cli
from brickcraft.engine import Stage, plugins, registry
from brickcraft.engine.stage import unregister


class _EP:
    def __init__(self, name: str, value: str, obj=None, error: Exception | None = None) -> None:
        self.name, self.value, self._obj, self._error = name, value, obj, error

    def load(self):
        if self._error:
            raise self._error
        if self._obj is not None:
            return self._obj
        import importlib

        return importlib.import_module(self.value)


class PluginStage(Stage):
    """A third-party stage shipped as a class entry point."""

    outputs = {"x": int}

    @dataclass
    class Config:
        x: int = 1

    def run(self, ctx):
        return {"x": self.config.x}


def test_entry_point_plugins_are_discovered(tmp_path, monkeypatch, caplog):
    mod = tmp_path / "fake_brickcraft_plugin.py"
    mod.write_text("from brickcraft.engine import Stage, register\n\n"
                   "@register('fakeplugin.hello')\n"
                   "class Hello(Stage):\n    outputs = {'msg': str}\n\n"
                   "    def run(self, ctx):\n        return {'msg': 'hi'}\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    eps = [_EP("builtin", "brickcraft.stages_builtin"), _EP("fake", "fake_brickcraft_plugin"),
           _EP("fakeplugin.cls", "x:PluginStage", obj=PluginStage),
           _EP("broken", "nowhere.mod", error=ImportError("no module named nowhere"))]
    monkeypatch.setattr(plugins, "entry_points", lambda group: eps if group == plugins.ENTRY_POINT_GROUP else [])
    plugins.reset_plugins()
    try:
        with caplog.at_level(logging.WARNING, logger="brickcraft"):
            reg = registry()
        assert "fakeplugin.hello" in reg and reg["fakeplugin.cls"] is PluginStage
        assert "util.range" in reg
        assert any("'broken'" in r.getMessage() and "failed to load" in r.getMessage() for r in caplog.records)
    finally:
        unregister("fakeplugin.hello")
        unregister("fakeplugin.cls")
        plugins.reset_plugins()


def test_plan_is_forwarded(monkeypatch):
    seen = {}
    fake = types.ModuleType("brickcraft.reasoning.plan_cli")
    fake.main = lambda argv: seen.setdefault("argv", argv) and 7
    monkeypatch.setitem(sys.modules, "brickcraft.reasoning.plan_cli", fake)
    assert cli.main(["plan", "designs/castle.yaml", "--out", "x"]) == 7
    assert seen["argv"] == ["designs/castle.yaml", "--out", "x"]


def test_plan_missing_module_exits_2(monkeypatch, capsys):
    monkeypatch.setitem(sys.modules, "brickcraft.reasoning.plan_cli", None)
    assert cli.main(["plan", "x"]) == 2
    assert "brickcraft.reasoning.plan_cli" in capsys.readouterr().err


def test_no_command_prints_help(capsys):
    assert cli.main([]) == 2
    assert "usage: brickcraft" in capsys.readouterr().out
    with pytest.raises(SystemExit):
        cli.main(["run", "--help"])
