"""The house rules that no linter checks: small modules, public APIs, and visible imports.

* No hand-written module of the product is over 500 lines (a generated one says so in its
  first line and is left out).
* Every subpackage of ``orchestration`` states its public API in ``__all__``, and each name
  listed there exists.
* An import inside a function hides the structure: one stays only where an optional
  dependency needs it, with a comment saying why on its line or the line above.
"""
from __future__ import annotations

import ast
import importlib
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
PRODUCT = ["cranefmi", "cranefmi3", "crane_plant_fmu", "controller_fmu", "planner_fmu", "shaper_planner_fmu",
           "lqr_controller_fmu", "orchestration"]
MAX_LINES = 500


def _modules(*packages: str) -> list[Path]:
    return sorted(p for pkg in packages for p in (ROOT / pkg).rglob("*.py") if "__pycache__" not in p.parts)


def _generated(path: Path) -> bool:
    first = path.read_text().split("\n", 1)[0]
    return "GENERATED" in first


def test_no_hand_written_module_is_over_500_lines():
    long = {str(p.relative_to(ROOT)): n for p in _modules(*PRODUCT)
            if not _generated(p) and (n := len(p.read_text().splitlines())) > MAX_LINES}
    assert long == {}


SUBPACKAGES = sorted(p.parent.name for p in (ROOT / "orchestration").glob("*/__init__.py"))


def test_the_layers_are_there():
    assert {"cosim", "crane", "analysis", "store", "viz", "interop", "studies", "cli", "build"} <= set(SUBPACKAGES)


@pytest.mark.parametrize("name", SUBPACKAGES)
def test_each_subpackage_states_its_public_api(name):
    package = importlib.import_module(f"orchestration.{name}")
    public = getattr(package, "__all__", None)
    assert public, f"orchestration.{name} has no __all__"
    missing = [n for n in public if not hasattr(package, n)]
    assert missing == []


def _hidden_imports(path: Path, root: Path = ROOT) -> list[str]:
    """``file:line`` of each import inside a function with no comment on its line or the line above."""
    lines = path.read_text().splitlines()
    tree = ast.parse("\n".join(lines), str(path))
    out = []
    for fn in ast.walk(tree):
        if not isinstance(fn, (ast.FunctionDef, ast.AsyncFunctionDef)):
            continue
        for node in ast.walk(fn):
            if isinstance(node, (ast.Import, ast.ImportFrom)):
                here, above = lines[node.lineno - 1], lines[node.lineno - 2] if node.lineno > 1 else ""
                if "#" not in here and not above.strip().startswith("#"):
                    out.append(f"{path.relative_to(root)}:{node.lineno}")
    return sorted(set(out))


def test_function_level_imports_say_why():
    hidden = [h for p in _modules("orchestration") for h in _hidden_imports(p)]
    assert hidden == []


def test_the_hidden_import_check_finds_one(tmp_path):
    # the check above must be able to fail: a bare import in a function is found, a commented one is not
    module = tmp_path / "probe.py"
    module.write_text("def f():\n    import json\n    import csv  # optional: why\n    return json, csv\n")
    assert _hidden_imports(module, tmp_path) == ["probe.py:2"]
