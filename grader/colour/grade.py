"""Grading the colour-models lab: one check per GLSL function.

Each check evaluates the student's function on its grid (grid.py) in float32
on the GL device, compares with the library values (compare.py, expected.py)
and, when it fails, tries the catalogue's mutants of that function
(diagnosis.py) to say which usual mistake it looks like; pictures.py draws
what the report shows.  The thresholds and their calibration are in
docs/colour-lab.md.
"""
from __future__ import annotations

import math
import time
from pathlib import Path
from typing import Optional, Sequence

import numpy as np

from ..gl.program import ProgramBuildError
from ..io.shaders import MAX_SHADER_BYTES, decode_shader
from ..model.errors import LabError, SubmissionFileError
from ..model.lab import ColourCheck, LabSpec, Tolerance
from ..model.request import GradingRequest
from ..model.findings import Finding
from ..model.message import NOTHING, Message, joined, say
from ..model.result import CheckResult, Diagnosis, Verdict
from ..model.verdicts import VerdictKind
from . import grid as grid_mod
from . import regions
from .compare import FunctionComparison, compare_values, expected_on_grid, tolerance_for
from .diagnosis import candidate_mutants, diagnose_function, is_constant, load_catalogue
from .evaluate import STUDENT_FILE, SIGNATURES, FunctionEvaluator, classify_file_error, classify_function_error
from .pictures import HEATMAP_SCALE, write_check_images

# -- messages ----------------------------------------------------------------------


def _vec(v) -> list:
    return [float(x) for x in np.asarray(v, dtype=np.float64).ravel()]


def _fmt(v) -> str:
    vals = np.asarray(v, dtype=np.float64).ravel()
    parts = [f"{x:.6g}" if np.isfinite(x) else str(x) for x in vals]
    return parts[0] if len(parts) == 1 else "(" + ", ".join(parts) + ")"


def _message(function: str, cmp: FunctionComparison, inputs, outputs, reference, graded,
             tol: Tolerance) -> Message:
    m = cmp.metrics
    n = m["points"]
    if cmp.verdict == "nan-output":
        where = regions.where_wrong(function, inputs, np.isinf(cmp.error))
        where = say("; {where}", where=where) if where else NOTHING
        return say("{function} produces NaN/Inf at {at} ({k} of the {n} grid points{where}).", function=function,
                   at=_fmt(inputs[cmp.worst]), k=m["nonfinite_points"], n=n, where=where)
    if cmp.passed:
        return say("{function} matches the reference on all {n} grid points (largest error {err:.2g}).",
                   function=function, n=n, err=m["max_error"])
    i = cmp.worst
    head = say("{function}{args} gives {got} instead of {want}", function=function, args=_fmt(inputs[i]),
               got=_fmt(outputs[i]), want=_fmt(reference[i]))
    bad = cmp.error > tol.pixel
    k = int(bad.sum())
    if not k:
        return say("{head}: no grid point is off by more than {pixel:g}, but the mean error, {mean:.2g}, is above the "
                   "limit {limit:g}.", head=head, pixel=tol.pixel, mean=m["mean_error"], limit=tol.mean)
    # Which samples, by how much: the output channels that are off, and where the wrong samples lie.
    clauses = [say("{k} of the {n} grid points ({share:.3g}%) are off by more than {pixel:g}", k=k, n=n,
                   share=100.0 * k / n, pixel=tol.pixel)]
    if np.shape(outputs) == np.shape(inputs) and np.array_equal(outputs, inputs):
        clauses.insert(0, say("{function} returns its input unchanged", function=function))  # the starter's placeholder, say
    clauses += [c for c in (regions.channels_clause(function, regions.channel_errors(function, outputs, reference,
                                                                                     graded), tol.pixel),
                            regions.where_wrong(function, inputs, bad)) if c]
    return say("{head}; {clauses}.", head=head, clauses=joined(clauses, "; "))


def _constant_finding(function: str, outputs: np.ndarray) -> Optional[Finding]:
    """A function that returns one value for every input: said first, and no mistake is named."""
    if not is_constant(outputs):
        return None
    return Finding("constant", say("{function} returns {value} for every one of the {n} grid points, while the "
                                   "expected values vary.", function=function, value=_fmt(outputs[0]), n=len(outputs)),
                   {"value": _vec(outputs[0])})


def _failed(check: ColourCheck, message: str, metrics: Optional[dict] = None, time_s: float = 0.0) -> CheckResult:
    return CheckResult.of(check, passed=False, message=message, metrics=metrics or {}, time_s=time_s)


# -- the pipeline's entry point ------------------------------------------------------


def grade_colour_checks(ctx, request: GradingRequest, folder: Path, checks: Sequence[ColourCheck], *,
                        notes: Optional[list] = None) -> tuple[list[CheckResult], list[Verdict]]:
    """Grade ``checks`` of a colour lab (``request.lab``) on the submission in ``folder``.

    The request's ``repair_budget`` is the search's seconds as given (None or 0: no search: the
    colour grader, grading/colour_lab.py, puts the check command's default in its place).
    Returns the check results (in the order of ``checks``) and the
    submission-level verdicts (missing-file, file-too-large, compile-error,
    link-error).
    """
    lab, diagnose, artifacts = request.lab, request.diagnose, request.artifacts
    repair_budget = float(request.repair_budget or 0.0)
    folder = Path(folder)
    checks = list(checks)
    for c in checks:
        if c.function not in SIGNATURES:
            raise LabError(str(lab.root / "lab.toml"), f"checks.{c.id}.function",
                           f"{c.function!r} is not a colour-lab function ({', '.join(SIGNATURES)})")
    path = folder / STUDENT_FILE
    if not path.is_file():
        v = Verdict(id=VerdictKind.MISSING_FILE, message=say("the submission has no {file}", file=STUDENT_FILE),
                    file=STUDENT_FILE)
        return [_failed(c, say("{file} is missing, so {function} was not tested.", file=STUDENT_FILE,
                               function=c.function)) for c in checks], [v]
    size = path.stat().st_size
    if size > MAX_SHADER_BYTES:
        v = Verdict(id=VerdictKind.FILE_TOO_LARGE, file=STUDENT_FILE,
                    message=say("{file} has {size} bytes, more than the {limit} a shader may have", file=STUDENT_FILE,
                                size=size, limit=MAX_SHADER_BYTES))
        return [_failed(c, say("{file} is too large, so {function} was not tested.", file=STUDENT_FILE,
                               function=c.function)) for c in checks], [v]
    try:
        text = decode_shader(path.read_bytes(), STUDENT_FILE)  # a UTF-8 BOM dropped, other encodings refused
    except SubmissionFileError as exc:
        v = Verdict(id=exc.kind, message=exc.text or str(exc), file=STUDENT_FILE, line=exc.line)
        return [_failed(c, say("{file} is not UTF-8 text, so {function} was not tested.", file=STUDENT_FILE,
                               function=c.function)) for c in checks], [v]
    catalogue = load_catalogue() if diagnose else None
    if artifacts is not None:
        artifacts = Path(artifacts)
        artifacts.mkdir(parents=True, exist_ok=True)

    evaluator = FunctionEvaluator(ctx)
    try:
        try:
            evaluator.build(text, None)
        except ProgramBuildError as exc:
            failure = classify_file_error(exc, text)
            return [_failed(c, say("{file} did not compile, so {function} was not tested.", file=STUDENT_FILE,
                                   function=c.function)) for c in checks], failure.verdicts
        results = [_grade_one(evaluator, lab, c, text, artifacts, catalogue) for c in checks]
        if diagnose and repair_budget > 0 and lab.repairs != "off" and not all(r.passed for r in results):
            from .repair import verify_colour_causes  # a passing submission never loads the search

            results = verify_colour_causes(evaluator, checks, results, text, repair_budget,
                                           request.show_edits or lab.repairs == "edit", notes if notes is not None else [])
        return results, []
    finally:
        evaluator.release()


def _grade_one(evaluator: FunctionEvaluator, lab: LabSpec, check: ColourCheck, text: str,
               artifacts: Optional[Path], catalogue: Optional[dict]) -> CheckResult:
    """One check; ``catalogue`` None: not diagnosed."""
    t0 = time.perf_counter()
    function = check.function
    tol = tolerance_for(check)
    try:
        program = evaluator.build(text, function)
    except ProgramBuildError as exc:
        failure = classify_function_error(exc, function)
        return _failed(check, failure.message, {"severity": math.inf, "missing_function": function},
                       time.perf_counter() - t0)
    inputs = grid_mod.grid_for(function)
    outputs = evaluator.run(program, function, inputs)
    expected, graded = expected_on_grid(function)
    cmp = compare_values(function, inputs, outputs, expected, graded, tol)
    diagnoses: list[Diagnosis] = []
    finding = None if cmp.passed else _constant_finding(function, outputs)
    if not cmp.passed and catalogue is not None and finding is None:
        diagnoses = diagnose_function(evaluator, function, outputs, candidate_mutants(lab, check, catalogue), tol,
                                      cmp.severity, cmp.metrics["mean_error"])
    images: dict[str, str] = {}
    metrics = dict(cmp.metrics)
    if artifacts is not None:
        images = write_check_images(evaluator, program, check, tol, artifacts)
        metrics["heatmap_max"] = HEATMAP_SCALE * tol.pixel  # where the error picture saturates
    return CheckResult.of(
        check, passed=cmp.passed, message=_message(function, cmp, inputs, outputs, expected, graded, tol),
        metrics=metrics, time_s=time.perf_counter() - t0, diagnoses=diagnoses, images=images,
        findings=(finding,) if finding else (),
    )
