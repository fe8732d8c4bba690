"""The import graph runs one way: no module imports from a higher floor (docs/architecture.md).

Read from the source with ``ast`` (nothing is imported), so a lazy import inside a
function counts as much as one at the top of a file.
"""
from __future__ import annotations

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "grader"

# The floors, lowest first: a module may import its own subpackage, the package root
# (grader/__init__.py: the version) and any subpackage on a lower floor; nothing else.
FLOORS = (
    ("model",),  # pure frozen dataclasses
    ("io", "compare"),  # files -> model; pure NumPy comparison
    ("gl", "report"),  # the only moderngl user (may read files); the sinks (may write images)
    ("diagnose",),  # the mistake catalogue and the ranking rule
    ("colour",),  # the colour lab's evaluation, over diagnose
    ("grading",),  # one submission in this process: the LabGraders
    ("isolation",),  # the child processes that run untrusted shaders
    ("classroom",),  # a class: unpacking, the store, batch, bundles
    ("commands",),  # click commands with more to them than wiring
    ("cli",),  # wiring only
    ("launcher",),  # the console script: starts a worker, then the CLI
)
FLOOR = {name: level for level, names in enumerate(FLOORS) for name in names}
# Narrower still: the GL layer needs the data and the files, never the comparison.
ONLY = {"gl": {"model", "io"}}


def _subpackage(module: str) -> str:
    """grader.io.labs -> io; grader.cli -> cli; grader -> "" (the package root)."""
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else ""


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(PACKAGE.parent).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def imports_of(source: str, module: str, is_package: bool = False) -> list[tuple[int, str]]:
    """(line, imported module) for every import of the package in ``source`` (the text of
    ``module``), relative ones resolved."""
    package = module.split(".") if is_package else module.split(".")[:-1]
    found = []
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Import):
            found += [(node.lineno, a.name) for a in node.names if a.name.split(".")[0] == "grader"]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package[: len(package) - node.level + 1]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            if target.split(".")[0] != "grader":
                continue
            if node.module is None or target == "grader":  # from . import x / from grader import x
                found += [(node.lineno, f"{target}.{a.name}") for a in node.names]
            else:
                found.append((node.lineno, target))
    return found


def upward_imports(module: str, imports: list[tuple[int, str]]) -> list[str]:
    """The imports of ``module`` that reach its own floor or a higher one (other subpackages)."""
    own = _subpackage(module)
    upward = []
    for line, target in imports:
        other = _subpackage(target)
        if other == own or (other in ("", "__version__") and own != "model"):
            continue
        if other not in FLOOR or FLOOR[other] >= FLOOR[own] or other not in ONLY.get(own, FLOOR):
            upward.append(f"line {line}: {target}")
    return upward


SOURCES = sorted(PACKAGE.rglob("*.py"))


def test_every_subpackage_has_a_floor():
    unplaced = {_subpackage(_module_name(p)) for p in SOURCES} - set(FLOOR) - {""}
    assert not unplaced, f"give {sorted(unplaced)} a floor in FLOORS and docs/architecture.md"


@pytest.mark.parametrize("path", SOURCES, ids=lambda p: str(p.relative_to(PACKAGE)))
def test_imports_only_go_down(path):
    module = _module_name(path)
    if module == "grader":
        return  # grader/__init__.py: the version only
    upward = upward_imports(module, imports_of(path.read_text(encoding="utf-8"), module, path.name == "__init__.py"))
    own = _subpackage(module)
    assert not upward, f"{own} (floor {FLOOR[own]}) imports from its own floor or above: {upward}"


def test_the_rule_sees_relative_and_lazy_imports():
    """The checker itself: lazy and relative imports are resolved, and an upward one is found."""
    text = "def f():\n    from ..grading.session import GradingSession\n    from . import labs\n"
    found = imports_of(text, "grader.io.example")
    assert found == [(2, "grader.grading.session"), (3, "grader.io.labs")]
    assert upward_imports("grader.io.example", found) == ["line 2: grader.grading.session"]
    assert upward_imports("grader.report.html", [(1, "grader.gl.render")]) == ["line 1: grader.gl.render"]
    assert upward_imports("grader.model.result", [(1, "grader.__version__")]) == ["line 1: grader.__version__"]
    assert upward_imports("grader.gl.render", [(1, "grader.compare.masks")]) == ["line 1: grader.compare.masks"]
    assert upward_imports("grader.cli", [(1, "grader.commands.batch"), (2, "grader")]) == []


QUIET = ("grading", "isolation", "classroom")  # they report through callbacks; reporters render


@pytest.mark.parametrize("path", [p for p in SOURCES if _subpackage(_module_name(p)) in QUIET],
                         ids=lambda p: str(p.relative_to(PACKAGE)))
def test_no_terminal_output_in_grading_isolation_classroom(path):
    tree = ast.parse(path.read_text(encoding="utf-8"))
    names = [a.name for n in ast.walk(tree) if isinstance(n, ast.Import) for a in n.names]
    names += [n.module for n in ast.walk(tree) if isinstance(n, ast.ImportFrom) and n.module and not n.level]
    assert not [n for n in names if n.split(".")[0] in ("rich", "click")], "progress goes through a callback"
