"""The import graph runs one way: no module imports from a higher floor (docs/architecture.md).

Read from the source with ``ast`` (nothing is imported), so a lazy import inside a
function counts as much as one at the top of a file.
"""
from __future__ import annotations

import ast
import re
import sys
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


# -- the doc's claims, read from docs/architecture.md and checked against the code -----------

DOC = (PACKAGE.parent / "docs" / "architecture.md").read_text(encoding="utf-8")
PICTURE = DOC.split("```", 2)[1]
STDLIB = sys.stdlib_module_names


def _tree(path: Path) -> ast.AST:
    return ast.parse(path.read_text(encoding="utf-8"))


def _outside_imports(tree: ast.AST) -> set[str]:
    """The top-level names of every import of something outside the package (lazy ones included)."""
    names = {a.name for n in ast.walk(tree) if isinstance(n, ast.Import) for a in n.names}
    names |= {n.module for n in ast.walk(tree) if isinstance(n, ast.ImportFrom) and n.module and not n.level}
    return {n.split(".")[0] for n in names} - {"grader"}


def _package_sources(package: str) -> list[Path]:
    return [p for p in SOURCES if _subpackage(_module_name(p)) == package]


def _picture_floors() -> dict[int, tuple[str, ...]]:
    rows = re.findall(r"^ floor (\d+) +([a-z]+(?: \| [a-z]+)*) ", PICTURE, re.M)
    return {int(level): tuple(names.split(" | ")) for level, names in rows}


def test_the_picture_has_the_tests_floors():
    assert _picture_floors() == dict(enumerate(FLOORS))


def _allowed(package: str) -> set[str]:
    """What the rule lets ``package`` import besides itself: the lower floors, narrowed by ONLY."""
    lower = {p for p, level in FLOOR.items() if level < FLOOR[package]}
    return lower & ONLY.get(package, lower)


def test_the_tables_may_import_column_is_the_rule():
    rows = re.findall(r"^\| (\d+) \| `(\w+)` \| ([^|]+) \|", DOC, re.M)
    assert {p for _, p, _ in rows} == set(FLOOR), "one table row per subpackage"
    for level, package, allowed in rows:
        assert int(level) == FLOOR[package], package
        if package == "launcher":  # its own row: the module it imports first, then cli (see below)
            continue
        said = set(re.findall(r"`(\w+)`", allowed))
        for lo, hi in re.findall(r"floors (\d+)-(\d+)", allowed):
            said |= {p for p, f in FLOOR.items() if int(lo) <= f <= int(hi)}
        assert said == _allowed(package), f"{package}: the table says {sorted(said)}"


def test_where_the_picture_lists_a_floors_modules_it_lists_them_all():
    listed_any = False
    for line in PICTURE.splitlines():
        m = re.match(r" floor \d+ +(\w+) ", line)
        named = set(re.findall(r"(\w+)\.py\b", line))
        if not m or not named:
            continue
        listed_any = True
        package = m.group(1)
        modules = {p.stem for p in _package_sources(package) if p.name != "__init__.py"}
        assert named == modules, f"{package}: the picture lists {sorted(named)}, the package has {sorted(modules)}"
    assert listed_any


def test_moderngl_only_in_gl():
    users = [str(p.relative_to(PACKAGE)) for p in SOURCES
             if "moderngl" in _outside_imports(_tree(p)) and _subpackage(_module_name(p)) != "gl"]
    assert not users, f"moderngl outside gl/: {users}"


def test_the_model_imports_the_standard_library_and_numpy_and_opens_no_file():
    for path in _package_sources("model"):
        tree = _tree(path)
        assert _outside_imports(tree) <= set(STDLIB) | {"numpy"}, path.name
        calls = {n.func.attr if isinstance(n.func, ast.Attribute) else getattr(n.func, "id", "")
                 for n in ast.walk(tree) if isinstance(n, ast.Call)}
        opened = calls & {"open", "read_text", "write_text", "read_bytes", "write_bytes", "mkdir", "unlink"}
        assert not opened, f"{path.name} touches files: {sorted(opened)}"


def test_compare_is_pure_numpy():
    for path in _package_sources("compare"):
        assert _outside_imports(_tree(path)) <= set(STDLIB) | {"numpy"}, path.name


def _terminal_output(tree: ast.AST) -> list[str]:
    """Calls that write to the terminal: print, sys.stdout/sys.stderr's write, traceback.print_*,
    and any call handed sys.stdout or sys.stderr (``file=sys.stderr``)."""

    def is_std(node) -> bool:
        return (isinstance(node, ast.Attribute) and node.attr in ("stdout", "stderr", "__stdout__", "__stderr__")
                and isinstance(node.value, ast.Name) and node.value.id == "sys")

    found = []
    for n in ast.walk(tree):
        if not isinstance(n, ast.Call):
            continue
        f = n.func
        if isinstance(f, ast.Name) and f.id == "print":
            found.append(f"line {n.lineno}: print")
        elif isinstance(f, ast.Attribute) and f.attr in ("write", "writelines") and is_std(f.value):
            found.append(f"line {n.lineno}: sys.{f.value.attr}.{f.attr}")
        elif (isinstance(f, ast.Attribute) and f.attr.startswith("print_") and isinstance(f.value, ast.Name)
              and f.value.id == "traceback"):
            found.append(f"line {n.lineno}: traceback.{f.attr}")
        elif any(is_std(a) for a in [*n.args, *(k.value for k in n.keywords)]):
            found.append(f"line {n.lineno}: a call given sys.stdout/sys.stderr")
    return found


def test_the_output_rule_sees_prints_and_writes():
    text = ("import sys, traceback\nprint('x')\nsys.stderr.write('x')\ntraceback.print_exc()\n"
            "log('x', file=sys.stdout)\nsys.stdout.flush()\nout.write('{}')\n")
    assert [f.split(":")[0] for f in _terminal_output(ast.parse(text))] == ["line 2", "line 3", "line 4", "line 5"]


@pytest.mark.parametrize("path", [p for p in SOURCES if _subpackage(_module_name(p)) in QUIET],
                         ids=lambda p: str(p.relative_to(PACKAGE)))
def test_grading_isolation_and_the_classroom_print_nothing(path):
    assert not _terminal_output(_tree(path)), f"{path.name}: {_terminal_output(_tree(path))}; report through a callback"


def _grader_closure(module: str) -> set[str]:
    """``module`` and every module of the package it imports, directly or not (lazy imports included)."""
    seen, todo = set(), [module]
    by_name = {_module_name(p): p for p in SOURCES}
    while todo:
        name = todo.pop()
        if name in seen or name not in by_name:
            continue
        seen.add(name)
        path = by_name[name]
        todo += [t for _, t in imports_of(path.read_text(encoding="utf-8"), name, path.name == "__init__.py")]
        parts = name.split(".")
        todo += [".".join(parts[:i]) for i in range(1, len(parts))]  # the packages' __init__ files run too
    return seen


def test_the_launcher_imports_the_standard_library_before_the_worker_starts():
    tree = _tree(PACKAGE / "launcher.py")
    first_to_last = [t for _, t in sorted(imports_of(ast.unparse(tree), "grader.launcher"))]
    assert first_to_last == ["grader.isolation.spawn", "grader.cli"]
    assert _outside_imports(tree) <= set(STDLIB)
    by_name = {_module_name(p): p for p in SOURCES}
    for name in _grader_closure("grader.isolation.spawn"):
        assert _outside_imports(_tree(by_name[name])) <= set(STDLIB), f"{name} imports more than the standard library"


def test_every_lab_kinds_import_paths_resolve():
    """A lab kind names its grader, reference writer, static problems and example lab by import
    path (io/lab_kinds.py: the loader's floor imports nothing above it); each must resolve."""
    from grader.io.lab_kinds import KINDS

    for kind in KINDS.values():
        for attribute in ("grader", "reference_submission", "static_problems", "example"):
            path = getattr(kind, attribute)
            if path is not None:
                assert path.startswith("grader.") and callable(kind.load(attribute)), (kind.name, attribute, path)
