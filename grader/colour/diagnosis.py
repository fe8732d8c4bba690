"""Which usual mistake a colour function's outputs look like.

The catalogue (reference_shaders/colour/mutants.toml) has the lighting
catalogue's schema and loader (grader/diagnose/catalogue.py): each mistake is
patches of the reference colour.glsl, and its ``programs`` are the functions
it concerns.  The outputs of each mistake are compared with the student's on
the function's grid, and the ranking rule is the one every lab uses
(grader/diagnose/match.py).
"""
from __future__ import annotations

import hashlib
from pathlib import Path
from typing import Optional, Sequence

import numpy as np

from ..diagnose.catalogue import Mutant
from ..diagnose.catalogue import load_catalogue as load_mistakes
from ..diagnose.match import rank_distances
from ..gl.program import ProgramBuildError
from ..io.locations import reference_dirs
from ..model.errors import LabError
from ..model.lab import ColourCheck, LabSpec
from ..model.result import Diagnosis
from . import grid as grid_mod
from .compare import expected_on_grid, output_distance
from .evaluate import SIGNATURES, STUDENT_FILE, FunctionEvaluator

# Of the named mistakes only those within this factor of the closest one are kept:
# several mistakes of one kind (a hue in turns or in radians) all beat the reference.
NEAR_BEST = 3.0


def colour_reference_dir() -> Path:
    """reference_shaders/colour of the course when it has its own colour reference, else the built-in one."""
    dirs = reference_dirs()
    return next((d / "colour" for d in dirs if (d / "colour" / STUDENT_FILE).is_file()), dirs[-1] / "colour")


def reference_text() -> str:
    return (colour_reference_dir() / STUDENT_FILE).read_text(encoding="utf-8")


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


def diagnose_function(evaluator: FunctionEvaluator, function: str, student: np.ndarray,
                      mutants: Sequence[Mutant]) -> list[Diagnosis]:
    """The mutants the student's outputs look like, closest first."""
    expected, graded = expected_on_grid(function)
    distances = {}
    for m in mutants:
        try:
            distances[m.id] = output_distance(function, student, mutant_outputs(evaluator, m, function), graded)
        except ProgramBuildError:  # a broken catalogue entry must not sink the student's grade
            continue
    return rank_distances(distances, output_distance(function, student, expected, graded),
                          {m.id: m.message for m in mutants}, near_best=NEAR_BEST)
