"""Every public function and method of the packages is annotated: its parameters and its return.

Public means that neither the function's name nor the name of a class it is defined in starts with
``_`` (a method of a private class is private).  Functions nested in functions are not checked; nor
are ``self`` and ``cls``.  The modules are read with :mod:`ast`, never imported.
"""
from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]

PACKAGES = ["cranefmi", "cranefmi3", "crane_plant_fmu", "controller_fmu", "planner_fmu", "shaper_planner_fmu",
            "lqr_controller_fmu", "orchestration"]

#: packages, modules and folders (paths relative to the checkout) being edited elsewhere: each is
#: checked on its own and expected to fail for now.  Shorten the list as they are finished.
BEING_EDITED: list[str] = []


def _modules(package: str) -> list[Path]:
    return sorted(p for p in (ROOT / package).rglob("*.py") if "__pycache__" not in p.parts)


def _within(path: Path, entry: str) -> bool:
    return path == ROOT / entry or (ROOT / entry) in path.parents


def _cases() -> list:
    """One case per package (its modules outside ``BEING_EDITED``) and one per entry of ``BEING_EDITED``."""
    cases = []
    for package in PACKAGES:
        modules = _modules(package)
        edited = [e for e in BEING_EDITED if e == package or e.startswith(package + "/")]
        rest = [m for m in modules if not any(_within(m, e) for e in edited)]
        if rest:
            cases.append(pytest.param(rest, id=package))
        for entry in edited:
            own = [m for m in modules if _within(m, entry)]
            if own:                     # an entry whose files are gone checks nothing
                cases.append(pytest.param(own, id=entry,
                                          marks=pytest.mark.xfail(strict=False, reason="being edited")))
    return cases


def _missing(function: ast.FunctionDef | ast.AsyncFunctionDef, in_class: bool) -> list[str]:
    """What ``function`` leaves unannotated: the names of its parameters and ``return``."""
    a = function.args
    params = [*a.posonlyargs, *a.args, *a.kwonlyargs, *filter(None, (a.vararg, a.kwarg))]
    missing = [p.arg for p in params if p.annotation is None and not (in_class and p.arg in ("self", "cls"))]
    if function.returns is None:
        missing.append("return")
    return missing


def unannotated(path: Path, root: Path = ROOT) -> list[str]:
    """``module:line qualified.name (missing ...)`` for each public function of ``path`` lacking annotations
    (``module`` relative to ``root``)."""
    found = []

    def visit(body: list[ast.stmt], prefix: str, in_class: bool) -> None:
        for node in body:
            if isinstance(node, ast.ClassDef):
                if not node.name.startswith("_"):
                    visit(node.body, f"{prefix}{node.name}.", True)
            elif isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                missing = [] if node.name.startswith("_") else _missing(node, in_class)
                if missing:
                    found.append(f"{path.relative_to(root)}:{node.lineno} {prefix}{node.name}"
                                 f" (missing {', '.join(missing)})")
            else:                   # definitions under if/try/with/for at module or class level
                for field in ("body", "orelse", "finalbody"):
                    visit(getattr(node, field, []), prefix, in_class)
                for handler in getattr(node, "handlers", []):
                    visit(handler.body, prefix, in_class)

    visit(ast.parse(path.read_text(), filename=str(path)).body, "", False)
    return found


@pytest.mark.parametrize("modules", _cases())
def test_public_functions_are_annotated(modules):
    assert modules
    found = [line for m in modules for line in unannotated(m)]
    assert not found, f"{len(found)} public functions lack annotations:\n" + "\n".join(found)


def test_the_check_finds_what_it_should(tmp_path):
    source = tmp_path / "m.py"
    source.write_text(
        "def ok(a: int, *args: int, b: str = '', **kw: float) -> None: ...\n"
        "def no_return(a: int): ...\n"
        "def no_param(a, b: int) -> int: ...\n"
        "def _private(a): ...\n"
        "class C:\n"
        "    def method(self, x) -> None: ...\n"
        "    @classmethod\n"
        "    def make(cls) -> 'C': ...\n"
        "    def __init__(self, x): ...\n"
        "    class Inner:\n"
        "        def deep(self, *args): ...\n"
        "class _Hidden:\n"
        "    def method(self, x): ...\n"
        "if True:\n"
        "    def conditional(x) -> None:\n"
        "        def nested(y): ...\n"
        "try:\n"
        "    pass\n"
        "except ImportError:\n"
        "    def fallback() -> None: ...\n"
        "    def broken(**kw) -> None: ...\n")
    assert unannotated(source, tmp_path) == [
        "m.py:2 no_return (missing return)",
        "m.py:3 no_param (missing a)",
        "m.py:6 C.method (missing x)",
        "m.py:11 C.Inner.deep (missing args, return)",
        "m.py:15 conditional (missing x)",
        "m.py:21 broken (missing kw)",
    ]
