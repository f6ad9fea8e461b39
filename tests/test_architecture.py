"""The architecture contract of pyproject.toml ([tool.importlinter]) holds: ``lint-imports`` passes.

The contracts: the domain layers (bricks -> reasoning -> sim -> perception -> skills -> execution ->
data/evaluation, each importing only those below), the engine reached only from ``*.stages`` adapters,
``stages_builtin``, the CLI and itself, no module of skills / perception / execution importing the simulator's
world outside the named oracle modules, and no import circles inside the packages. Beside them: no module uses
a private name (``_x``) of another brickcraft package.
"""

from __future__ import annotations

import ast
import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def _lint_imports() -> Path:
    exe = Path(sys.executable).with_name("lint-imports")
    if not exe.is_file():
        pytest.fail(f"lint-imports is not installed beside {sys.executable}: pip install -e '.[dev]'")
    return exe


def test_import_contracts_hold():
    # --no-cache: nothing is written into the checkout
    r = subprocess.run([str(_lint_imports()), "--no-cache", "--no-logo", str(ROOT / "pyproject.toml")], cwd=ROOT,
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stdout[-6000:] + r.stderr[-2000:]


def test_contract_catches_a_forbidden_import(tmp_path):
    # The same tool on a two-layer toy package whose lower layer imports the upper one must fail, so a passing
    # run above means the contracts were checked, not skipped.
    pkg = tmp_path / "toypkg"
    (pkg / "low").mkdir(parents=True)
    (pkg / "high").mkdir()
    (pkg / "__init__.py").write_text("")
    (pkg / "high" / "__init__.py").write_text("")
    (pkg / "low" / "__init__.py").write_text("import toypkg.high\n")
    cfg = tmp_path / "contracts.toml"
    cfg.write_text('[tool.importlinter]\nroot_package = "toypkg"\n\n[[tool.importlinter.contracts]]\n'
                   'name = "layers"\ntype = "layers"\nlayers = ["toypkg.high", "toypkg.low"]\n')
    r = subprocess.run([str(_lint_imports()), "--no-cache", "--no-logo", str(cfg)], cwd=tmp_path,
                       capture_output=True, text=True, timeout=120, env={**os.environ, "PYTHONPATH": str(tmp_path)})
    assert r.returncode == 1, r.stdout + r.stderr
    assert "toypkg.low is not allowed to import toypkg.high" in r.stdout


def _package(module: str) -> str:
    """``brickcraft.perception.stages`` -> ``brickcraft.perception`` (a top-level module is its own package)."""
    return ".".join(module.split(".")[:2])


def private_uses(root: Path) -> list[str]:
    """``file:line: name`` for each private name one brickcraft package takes from another.

    Counted: ``from brickcraft.x import _name`` and ``alias._name`` where ``alias`` is an imported brickcraft
    module; dunders are not private.
    """
    found = []
    for f in sorted((root / "brickcraft").rglob("*.py")):
        me = ".".join(f.relative_to(root).with_suffix("").parts)
        tree = ast.parse(f.read_text(encoding="utf-8"))
        modules: dict[str, str] = {}
        for node in ast.walk(tree):
            if isinstance(node, ast.ImportFrom) and (node.module or "").startswith("brickcraft"):
                for a in node.names:
                    if a.name.startswith("_") and not a.name.startswith("__"):
                        if _package(node.module) != _package(me):
                            found.append(f"{f.relative_to(root)}:{node.lineno}: {node.module}.{a.name}")
                    else:
                        modules[a.asname or a.name] = f"{node.module}.{a.name}"
            elif isinstance(node, ast.Import):
                modules.update({a.asname or a.name: a.name for a in node.names if a.name.startswith("brickcraft")})
        for node in ast.walk(tree):
            if (isinstance(node, ast.Attribute) and node.attr.startswith("_") and not node.attr.startswith("__")
                    and isinstance(node.value, ast.Name) and node.value.id in modules
                    and _package(modules[node.value.id]) != _package(me)):
                found.append(f"{f.relative_to(root)}:{node.lineno}: {modules[node.value.id]}.{node.attr}")
    return found


def test_no_package_uses_another_packages_private_names(tmp_path):
    assert private_uses(ROOT) == []
    # and the check sees one: a module of package a taking b's private helper, directly and through the module
    (tmp_path / "brickcraft" / "a").mkdir(parents=True)
    (tmp_path / "brickcraft" / "a" / "m.py").write_text(
        "from brickcraft.b.util import _helper, public\nfrom brickcraft.b import util\nutil._other()\n")
    assert private_uses(tmp_path) == ["brickcraft/a/m.py:1: brickcraft.b.util._helper",
                                      "brickcraft/a/m.py:3: brickcraft.b.util._other"]
