"""Which usual mistake a colour function's outputs look like.

The catalogue (reference_shaders/colour/mutants.toml) has the lighting
catalogue's schema and loader (grader/diagnose/catalogue.py): each mistake is
patches of the reference colour.glsl, and its ``programs`` are the functions
it concerns.

A mistake is named by the rule every lab uses (grader/diagnose/match.py's
``named``), on this lab's evidence, the sample values: the student's outputs
are compared with the mistake's on the function's grid as if the mistake
were the reference, with the check's own tolerance and graded channels.  It
is named when they would pass ("looks exactly like") or come within
RESEMBLES_FACTOR of passing ("resembles"), and only when that explains the
outputs EXPLAINS_BETTER times better than the reference does.  A function
that returns one value for every input is explained by that (the starter's
placeholder, a forgotten return) and gets no name.
"""
from __future__ import annotations

import hashlib
from pathlib import Path
from typing import Optional, Sequence

import numpy as np

from ..diagnose.catalogue import Mutant
from ..diagnose.catalogue import load_catalogue as load_mistakes
from ..diagnose.match import explanation, named
from ..gl.program import ProgramBuildError
from ..io.locations import reference_dirs
from ..model.errors import LabError
from ..model.lab import ColourCheck, LabSpec, Tolerance
from ..model.result import Diagnosis
from . import grid as grid_mod
from .compare import compare_values, expected_on_grid
from .evaluate import SIGNATURES, STUDENT_FILE, FunctionEvaluator

def colour_reference_dir() -> Path:
    """reference_shaders/colour of the course when it has its own colour reference, else the built-in one."""
    dirs = reference_dirs()
    return next((d / "colour" for d in dirs if (d / "colour" / STUDENT_FILE).is_file()), dirs[-1] / "colour")


def reference_text() -> str:
    return (colour_reference_dir() / STUDENT_FILE).read_text(encoding="utf-8")


def write_reference_submission(lab: LabSpec, folder: Path, mutant: Optional[str] = None) -> Path:
    """The colour kind's reference submission (io/lab_kinds.py): colour.glsl, with ``mutant`` applied."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    text = mutant_text(load_catalogue()[mutant]) if mutant else reference_text()
    (folder / lab.files[0]).write_text(text, encoding="utf-8")
    return folder


def lab_problems(lab: LabSpec) -> tuple[list[tuple[str, str]], list[str]]:
    """The colour kind's static problems for validate: mistakes the colour catalogue does not have."""
    known = load_catalogue()
    return [(f"mutants[{i}]", f"{m!r} is not in the colour catalogue") for i, m in enumerate(lab.mutants)
            if m not in known], []


def load_catalogue(path: Optional[Path] = None) -> dict[str, Mutant]:
    """reference_shaders/colour/mutants.toml as {id: Mutant}, each naming only functions of the lab."""
    path = Path(path) if path else colour_reference_dir() / "mutants.toml"
    catalogue = load_mistakes(path)
    for i, m in enumerate(catalogue.values()):
        for f in m.programs:
            if f not in SIGNATURES:
                raise LabError(str(path), f"mutant[{i}].programs",
                               f"{f!r} is not a lab function ({', '.join(SIGNATURES)})")
        if m.use:
            raise LabError(str(path), f"mutant[{i}].use", "a colour mistake is patches of colour.glsl")
    return catalogue


def mutant_text(mutant: Mutant, reference: Optional[str] = None) -> str:
    """The reference colour.glsl with the mutant's patches applied."""
    return mutant.patched({STUDENT_FILE: reference if reference is not None else reference_text()})[STUDENT_FILE]


def candidate_mutants(lab: LabSpec, check: ColourCheck, catalogue: dict[str, Mutant]) -> list[Mutant]:
    """The mutants to try when ``check`` fails: the check's own list ("*" = the lab's),
    else those of the catalogue concerning its function (restricted to the lab's list if it has one)."""
    if check.mutants:
        ids: Sequence[str] = lab.mutants if "*" in check.mutants else check.mutants
    else:
        ids = [m.id for m in catalogue.values() if m.applies_to(check.function)
               and (not lab.mutants or m.id in lab.mutants)]
    out = []
    for i in ids:
        if i not in catalogue:
            raise LabError(str(lab.root / "lab.toml"), f"checks.{check.id}.mutants", f"{i!r} is not in the colour catalogue")
        if catalogue[i].applies_to(check.function):
            out.append(catalogue[i])
    return out


_MUTANT_OUTPUTS: dict[tuple, np.ndarray] = {}


def _renderer(ctx) -> str:
    try:
        return str(ctx.info.get("GL_RENDERER", "?"))
    except Exception:  # pragma: no cover - a context without info
        return "?"


def mutant_outputs(evaluator: FunctionEvaluator, mutant: Mutant, function: str) -> np.ndarray:
    """The mutant's outputs of ``function`` on its grid (cached by renderer and source text)."""
    text = mutant_text(mutant)
    key = (_renderer(evaluator.ctx), hashlib.sha1(text.encode()).hexdigest(), function)
    out = _MUTANT_OUTPUTS.get(key)
    if out is None:
        out = evaluator.evaluate(text, function, grid_mod.grid_for(function))
        out.setflags(write=False)
        _MUTANT_OUTPUTS[key] = out
    return out


def is_constant(outputs: np.ndarray) -> bool:
    """Every sample gives the same (finite) value: no mistake's formula explains that."""
    out = np.asarray(outputs)
    return bool(len(out)) and bool(np.all(np.isfinite(out))) and bool(np.all(out == out[0]))


def diagnose_function(evaluator: FunctionEvaluator, function: str, student: np.ndarray, mutants: Sequence[Mutant],
                      tol: Tolerance, reference_severity: float,
                      reference_distance: Optional[float] = None) -> list[Diagnosis]:
    """The mutants whose outputs explain the student's, best first (none for a constant output).

    ``reference_severity`` (and mean error, ``reference_distance``) are the check's own
    comparison, the student's outputs against the expected values.
    """
    if is_constant(student):
        return []
    inputs = grid_mod.grid_for(function)
    _, graded = expected_on_grid(function)
    candidates = []
    for m in mutants:
        try:
            cmp = compare_values(function, inputs, student, mutant_outputs(evaluator, m, function), graded, tol)
        except ProgramBuildError:  # a broken catalogue entry must not sink the student's grade
            continue
        candidates.append(explanation(m.id, m.message, cmp.severity, cmp.metrics["mean_error"], reference_distance))
    return named(candidates, reference_severity)
