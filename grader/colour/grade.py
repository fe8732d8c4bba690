"""Grading the colour-models lab: one check per GLSL function.

Each check evaluates the student's function on its grid (grid.py) in float32
on the GL device, compares with the library values (expected.py) and, when it
fails, tries the catalogue's mutants of that function (mutants.toml) to say
which usual mistake it looks like.  The thresholds and their calibration are
in docs/colour-lab.md.

Per-point error: the largest absolute channel difference over the graded
channels (expected.graded); a hue counts circularly in *turns* (difference
mod 360 degrees, divided by 360), plus how far the student's hue lies outside
[0, 360] (so a hue of -30 instead of 330 is an error of 30 degrees).
"""
from __future__ import annotations

import hashlib
import math
import time
import tomllib
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path
from typing import Optional, Sequence

import numpy as np

from ..gl.program import ProgramBuildError
from ..io.locations import reference_dir
from ..io.shaders import MAX_SHADER_BYTES, apply_patches, decode_shader
from ..model.shader import Patch
from ..model.errors import LabError, SubmissionFileError
from ..model.lab import CheckSpec, LabSpec, Tolerance
from ..model.result import CheckResult, Diagnosis, Verdict
from ..model.verdicts import VerdictKind
from . import expected as exp_mod
from . import grid as grid_mod
from .evaluate import (
    STUDENT_FILE,
    SIGNATURES,
    FunctionEvaluator,
    classify_file_error,
    classify_function_error,
)

# A mutant is reported when the student's output is this much closer to it than
# to the reference (mean error ratio), or when it passes the check against the
# student's output.
DIAGNOSIS_RATIO = 0.2
# Of the diagnosed mutants only those within this factor of the closest one are kept.
NEAR_BEST = 3.0
# The error heat map saturates at this many times the per-point tolerance.
HEATMAP_SCALE = 10.0

# Thresholds per function when a lab leaves a check's tolerance at the lighting
# defaults (Tolerance()); labs/colour-models/lab.toml states the same values.
# Calibration: docs/colour-lab.md.
_STRICT = Tolerance(pixel=1e-4, bad_fraction=1e-3, mean=1e-5, max=1e-3)
_XYZ = Tolerance(pixel=5e-4, bad_fraction=1e-3, mean=3e-4, max=1e-3)
DEFAULT_TOLERANCES = {name: (_XYZ if name == "linear_rgb_to_xyz" else _STRICT) for name in SIGNATURES}


def tolerance_for(check: CheckSpec) -> Tolerance:
    if check.tolerance == Tolerance():
        return DEFAULT_TOLERANCES.get(check.function or "", _STRICT)
    return check.tolerance


# -- the catalogue --------------------------------------------------------------


@dataclass(frozen=True)
class ColourMutant:
    id: str
    message: str
    functions: tuple[str, ...]
    patches: tuple[Patch, ...]


def colour_reference_dir() -> Path:
    return reference_dir() / "colour"


def reference_text() -> str:
    return (colour_reference_dir() / STUDENT_FILE).read_text(encoding="utf-8")


@lru_cache(maxsize=4)
def _load_catalogue(path: str, mtime: float) -> dict[str, ColourMutant]:
    src = path
    try:
        data = tomllib.loads(Path(path).read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise LabError(src, "-", "file not found") from None
    except tomllib.TOMLDecodeError as exc:
        raise LabError(src, "-", f"not valid TOML: {exc}") from None
    out: dict[str, ColourMutant] = {}
    for i, m in enumerate(data.get("mutants", [])):
        where = f"mutants[{i}]."
        unknown = set(m) - {"id", "message", "functions", "patches"}
        if unknown:
            raise LabError(src, where + sorted(unknown)[0], "unknown key")
        for key in ("id", "message", "functions", "patches"):
            if key not in m:
                raise LabError(src, where + key, "is required")
        if m["id"] in out:
            raise LabError(src, where + "id", f"duplicate mutant id {m['id']!r}")
        for f in m["functions"]:
            if f not in SIGNATURES:
                raise LabError(src, where + "functions", f"{f!r} is not a lab function ({', '.join(SIGNATURES)})")
        patches = []
        for j, p in enumerate(m["patches"]):
            if set(p) - {"file", "find", "replace", "count"} or not {"file", "find", "replace"} <= set(p):
                raise LabError(src, f"{where}patches[{j}]", "needs file, find, replace (and optionally count)")
            patches.append(Patch(p["file"], p["find"], p["replace"], int(p.get("count", 1))))
        out[m["id"]] = ColourMutant(m["id"], m["message"], tuple(m["functions"]), tuple(patches))
    return out


def load_catalogue(path: Optional[Path] = None) -> dict[str, ColourMutant]:
    """reference_shaders/colour/mutants.toml as {id: ColourMutant}."""
    p = Path(path) if path else colour_reference_dir() / "mutants.toml"
    try:
        mtime = p.stat().st_mtime
    except FileNotFoundError:
        mtime = 0.0
    return _load_catalogue(str(p), mtime)


def mutant_text(mutant: ColourMutant, reference: Optional[str] = None) -> str:
    """The reference colour.glsl with the mutant's patches applied."""
    texts = {STUDENT_FILE: reference if reference is not None else reference_text()}
    return apply_patches(texts, mutant.patches)[STUDENT_FILE]


def candidate_mutants(lab: LabSpec, check: CheckSpec, catalogue: dict[str, ColourMutant]) -> list[ColourMutant]:
    """The mutants to try when ``check`` fails: the check's own list ("*" = the lab's),
    else those of the catalogue concerning its function (restricted to the lab's list if it has one)."""
    if check.mutants:
        ids: Sequence[str] = lab.mutants if "*" in check.mutants else check.mutants
    else:
        ids = [m.id for m in catalogue.values() if check.function in m.functions and (not lab.mutants or m.id in lab.mutants)]
    out = []
    for i in ids:
        if i not in catalogue:
            raise LabError(str(lab.root / "lab.toml"), f"checks.{check.id}.mutants", f"{i!r} is not in the colour catalogue")
        if check.function in catalogue[i].functions:
            out.append(catalogue[i])
    return out


# -- comparing outputs ------------------------------------------------------------


def _hue_violation(h: np.ndarray) -> np.ndarray:
    return np.maximum(0.0, np.maximum(-h, h - 360.0))


def pair_errors(function: str, a: np.ndarray, b: np.ndarray, graded: np.ndarray) -> np.ndarray:
    """(N,) per-point error of outputs ``a`` against ``b`` (the expected or another run).

    Channels not graded count 0; a point where one side is non-finite and the
    other is not (in any channel, graded or not) is ``inf``; where both are
    non-finite in the same channels the channel counts 0.
    """
    a = np.asarray(a, dtype=np.float64).reshape(graded.shape)
    b = np.asarray(b, dtype=np.float64).reshape(graded.shape)
    fa, fb = np.isfinite(a), np.isfinite(b)
    with np.errstate(invalid="ignore", over="ignore"):
        d = np.abs(a - b)
        hue = exp_mod.HUE_CHANNEL.get(function)
        if hue is not None:
            ha, hb = a[:, hue], b[:, hue]
            circ = np.abs(np.mod(ha - hb + 180.0, 360.0) - 180.0)
            d[:, hue] = (circ + np.abs(_hue_violation(ha) - _hue_violation(hb))) / 360.0
    d = np.where(graded & fa & fb, d, 0.0)
    err = d.max(axis=1) if d.shape[1] else np.zeros(len(d))
    mismatch = np.any(fa != fb, axis=1)
    return np.where(mismatch, np.inf, err)


def _ratio(value: float, threshold: float) -> float:
    if threshold > 0:
        return value / threshold
    return 0.0 if value == 0 else math.inf


@dataclass
class FunctionComparison:
    passed: bool
    verdict: str  # "pass", "values", "nan-output"
    metrics: dict = field(default_factory=dict)
    error: Optional[np.ndarray] = None  # (N,) per-point error, inf where non-finite
    worst: int = 0  # index of the worst (or first non-finite) point

    @property
    def severity(self) -> float:
        return float(self.metrics.get("severity", 0.0))


def _vec(v) -> list:
    return [float(x) for x in np.asarray(v, dtype=np.float64).ravel()]


def compare_values(function: str, inputs: np.ndarray, outputs: np.ndarray, reference: np.ndarray,
                   graded: np.ndarray, tol: Tolerance) -> FunctionComparison:
    """Decide whether ``outputs`` match ``reference`` (expected values, or a mutant's outputs) within ``tol``."""
    err = pair_errors(function, outputs, reference, graded)
    n = len(err)
    nonfinite = ~np.all(np.isfinite(outputs), axis=1)
    metrics: dict = {"points": n}
    finite_err = err[np.isfinite(err)]
    metrics["max_error"] = float(finite_err.max()) if finite_err.size else 0.0
    metrics["mean_error"] = float(finite_err.mean()) if finite_err.size else 0.0
    bad = err > tol.pixel
    metrics["bad_fraction"] = float(bad.sum()) / max(n, 1)
    hue = exp_mod.HUE_CHANNEL.get(function)
    if hue is not None:
        only_hue = np.zeros_like(graded)
        only_hue[:, hue] = graded[:, hue]
        he = pair_errors(function, outputs, reference, only_hue)
        he = he[np.isfinite(he)]
        metrics["max_hue_error_deg"] = float(he.max() * 360.0) if he.size else 0.0
    if np.isinf(err).any():
        # non-finite output where the reference is finite (NaN/Inf)
        idx = int(np.flatnonzero(np.isinf(err))[0])
        metrics.update(
            nonfinite_points=int(np.isinf(err).sum()),
            nonfinite_fraction=float(np.isinf(err).sum()) / max(n, 1),
            worst_input=_vec(inputs[idx]),
            severity=math.inf,
        )
        return FunctionComparison(False, "nan-output", metrics, err, idx)
    idx = int(np.argmax(err)) if n else 0
    metrics["nonfinite_points"] = int(nonfinite.sum())  # matched by non-finite reference values
    if n:
        metrics.update(worst_input=_vec(inputs[idx]), worst_output=_vec(outputs[idx]), worst_expected=_vec(reference[idx]))
    severity = max(
        _ratio(metrics["bad_fraction"], tol.bad_fraction),
        _ratio(metrics["mean_error"], tol.mean),
        _ratio(metrics["max_error"], tol.max),
    )
    metrics["severity"] = float(severity)
    passed = severity <= 1.0
    return FunctionComparison(passed, "pass" if passed else "values", metrics, err, idx)


def output_distance(function: str, a: np.ndarray, b: np.ndarray, graded: np.ndarray) -> float:
    """Mean per-point error of two outputs, a non-finite mismatch counting 1 (ranks diagnoses)."""
    e = pair_errors(function, a, b, graded)
    return float(np.where(np.isfinite(e), e, 1.0).mean()) if e.size else 0.0


# -- expected values and mutant outputs, cached per process ------------------------


@lru_cache(maxsize=None)
def _expected_on_grid(function: str) -> tuple[np.ndarray, np.ndarray]:
    inputs = grid_mod.grid_for(function)
    e, g = exp_mod.expected(function, inputs), exp_mod.graded(function, inputs)
    e.setflags(write=False)
    g.setflags(write=False)
    return e, g


_MUTANT_OUTPUTS: dict[tuple, np.ndarray] = {}


def _renderer(ctx) -> str:
    try:
        return str(ctx.info.get("GL_RENDERER", "?"))
    except Exception:  # pragma: no cover - a context without info
        return "?"


def mutant_outputs(evaluator: FunctionEvaluator, mutant: ColourMutant, function: str) -> np.ndarray:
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
                      mutants: Sequence[ColourMutant], tol: Tolerance) -> list[Diagnosis]:
    """The mutants the student's outputs look like, closest first."""
    inputs = grid_mod.grid_for(function)
    expected, graded = _expected_on_grid(function)
    ref_dist = output_distance(function, student, expected, graded)
    found = []
    for m in mutants:
        try:
            mout = mutant_outputs(evaluator, m, function)
        except ProgramBuildError:  # a broken catalogue entry must not sink the student's grade
            continue
        dist = output_distance(function, student, mout, graded)
        passes = compare_values(function, inputs, student, mout, graded, tol).passed
        if passes or dist < DIAGNOSIS_RATIO * ref_dist:
            found.append(Diagnosis(id=m.id, message=m.message, distance=dist, reference_distance=ref_dist))
    found.sort(key=lambda d: d.distance)
    if found:
        # Several mistakes of one kind (a hue in turns or in radians) are all "much
        # closer" than the reference; report only those about as close as the best.
        keep = max(NEAR_BEST * found[0].distance, tol.mean)
        found = [d for d in found if d.distance <= keep]
    return found


# -- messages ----------------------------------------------------------------------


def _fmt(v) -> str:
    vals = np.asarray(v, dtype=np.float64).ravel()
    parts = [f"{x:.6g}" if np.isfinite(x) else str(x) for x in vals]
    return parts[0] if len(parts) == 1 else "(" + ", ".join(parts) + ")"


def _message(function: str, cmp: FunctionComparison, inputs, outputs, reference, tol: Tolerance) -> str:
    m = cmp.metrics
    n = m["points"]
    if cmp.verdict == "nan-output":
        return f"{function} produces NaN/Inf at {_fmt(inputs[cmp.worst])} ({m['nonfinite_points']} of the {n} grid points)."
    if cmp.passed:
        return f"{function} matches the reference on all {n} grid points (largest error {m['max_error']:.2g})."
    i = cmp.worst
    return (
        f"{function}{_fmt(inputs[i])} gives {_fmt(outputs[i])} instead of {_fmt(reference[i])}, "
        f"and {100.0 * m['bad_fraction']:.3g}% of the {n} grid points are off by more than {tol.pixel:g}."
    )


def _failed(check: CheckSpec, message: str, metrics: Optional[dict] = None, time_s: float = 0.0) -> CheckResult:
    return CheckResult(
        id=check.id, title=check.title, passed=False, score=0.0, max_score=check.points, message=message,
        metrics=metrics or {}, time_s=time_s, hidden=check.hidden,
    )


# -- the pipeline's entry point ------------------------------------------------------


def grade_colour_checks(ctx, lab: LabSpec, folder: Path, checks: Sequence[CheckSpec], *,
                        artifacts: Path | None = None, diagnose: bool = True
                        ) -> tuple[list[CheckResult], list[Verdict]]:
    """Grade ``checks`` of a colour lab on the submission in ``folder``.

    Returns the check results (in the order of ``checks``) and the
    submission-level verdicts (missing-file, file-too-large, compile-error,
    link-error).
    """
    folder = Path(folder)
    checks = list(checks)
    for c in checks:
        if c.function not in SIGNATURES:
            raise LabError(str(lab.root / "lab.toml"), f"checks.{c.id}.function",
                           f"{c.function!r} is not a colour-lab function ({', '.join(SIGNATURES)})")
    path = folder / STUDENT_FILE
    if not path.is_file():
        v = Verdict(id=VerdictKind.MISSING_FILE, message=f"the submission has no {STUDENT_FILE}", file=STUDENT_FILE)
        return [_failed(c, f"{STUDENT_FILE} is missing, so {c.function} was not tested.") for c in checks], [v]
    size = path.stat().st_size
    if size > MAX_SHADER_BYTES:
        v = Verdict(id=VerdictKind.FILE_TOO_LARGE, file=STUDENT_FILE,
                    message=f"{STUDENT_FILE} has {size} bytes, more than the {MAX_SHADER_BYTES} a shader may have")
        return [_failed(c, f"{STUDENT_FILE} is too large, so {c.function} was not tested.") for c in checks], [v]
    try:
        text = decode_shader(path.read_bytes(), STUDENT_FILE)  # a UTF-8 BOM dropped, other encodings refused
    except SubmissionFileError as exc:
        v = Verdict(id=exc.kind, message=str(exc), file=STUDENT_FILE, line=exc.line)
        return [_failed(c, f"{STUDENT_FILE} is not UTF-8 text, so {c.function} was not tested.") for c in checks], [v]
    catalogue = load_catalogue() if diagnose else {}
    if artifacts is not None:
        artifacts = Path(artifacts)
        artifacts.mkdir(parents=True, exist_ok=True)

    evaluator = FunctionEvaluator(ctx)
    try:
        try:
            evaluator.build(text, None)
        except ProgramBuildError as exc:
            failure = classify_file_error(exc, text)
            return [_failed(c, f"{STUDENT_FILE} did not compile, so {c.function} was not tested.") for c in checks], failure.verdicts
        results = [_grade_one(evaluator, lab, c, text, artifacts, diagnose, catalogue) for c in checks]
        return results, []
    finally:
        evaluator.release()


def _grade_one(evaluator: FunctionEvaluator, lab: LabSpec, check: CheckSpec, text: str,
               artifacts: Optional[Path], diagnose: bool, catalogue: dict) -> CheckResult:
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
    expected, graded = _expected_on_grid(function)
    cmp = compare_values(function, inputs, outputs, expected, graded, tol)
    diagnoses: list[Diagnosis] = []
    if not cmp.passed and diagnose:
        diagnoses = diagnose_function(evaluator, function, outputs, candidate_mutants(lab, check, catalogue), tol)
    images: dict[str, str] = {}
    if artifacts is not None:
        images = write_check_images(evaluator, program, check, function, tol, artifacts)
        cmp.metrics["heatmap_max"] = HEATMAP_SCALE * tol.pixel  # where the error picture saturates
    return CheckResult(
        id=check.id,
        title=check.title,
        passed=cmp.passed,
        score=check.points if cmp.passed else 0.0,
        max_score=check.points,
        message=_message(function, cmp, inputs, outputs, expected, tol),
        metrics=cmp.metrics,
        time_s=time.perf_counter() - t0,
        diagnoses=diagnoses,
        images=images,
        hidden=check.hidden,
    )


# -- pictures for the report -----------------------------------------------------------

_NONFINITE_COLOUR = np.array([1.0, 0.0, 1.0], dtype=np.float32)  # magenta marks NaN/Inf


def picture_inputs(function: str) -> np.ndarray:
    """(H, W, 3) float32 inputs of the report's pictures of ``function``."""
    domain = grid_mod.FUNCTION_DOMAIN[function]
    if domain == "hls":
        return grid_mod.picture_hls()
    if domain == "channel":
        return grid_mod.picture_channel()
    pic = grid_mod.picture_rgb()
    if domain == "xyz":
        pic = exp_mod.linear_rgb_to_xyz(pic).reshape(pic.shape).astype(np.float32)
    return pic


def display(function: str, values: np.ndarray) -> np.ndarray:
    """(H, W, C) outputs -> a displayable (H', W, 3) picture.

    Scalars are grey; HLS and xyY are their channels as grey bands, top to
    bottom (the hue divided by 360); CMYK is CMY as a colour above K as grey;
    the other functions' outputs are shown as colours.  NaN/Inf are magenta.
    """
    v = np.asarray(values, dtype=np.float32)
    h, w, c = v.shape
    bad = ~np.all(np.isfinite(v), axis=-1)
    v = np.nan_to_num(v, nan=0.0, posinf=0.0, neginf=0.0)
    if function == "rgb_to_hls":
        v = v * np.array([1 / 360.0, 1.0, 1.0], dtype=np.float32)
    if c == 1:
        bands = [np.repeat(v, 3, axis=-1)]
    elif function in ("rgb_to_hls", "xyz_to_xyY"):
        bands = [np.repeat(v[..., i : i + 1], 3, axis=-1) for i in range(c)]
    elif c == 4:
        bands = [v[..., :3], np.repeat(v[..., 3:4], 3, axis=-1)]
    else:
        bands = [v]
    bands = [np.where(bad[..., None], _NONFINITE_COLOUR, np.clip(b, 0.0, 1.0)) for b in bands]
    sep = np.full((2, w, 3), 0.5, dtype=np.float32)
    out = [bands[0]]
    for b in bands[1:]:
        out += [sep, b]
    return np.concatenate(out, axis=0)


def _upscale(img: np.ndarray, k: int = 2) -> np.ndarray:
    return np.repeat(np.repeat(img, k, axis=0), k, axis=1)


def chromaticity_image(path: Path, student_xy: np.ndarray, reference_xy: np.ndarray, title: str) -> Path:
    """The CIE 1931 xy diagram: spectral locus, sRGB gamut, D65, and the two point sets."""
    import matplotlib

    matplotlib.use("Agg", force=False)
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    colour = exp_mod._colour()
    cmfs = colour.MSDS_CMFS["CIE 1931 2 Degree Standard Observer"]
    locus = colour.XYZ_to_xy(cmfs.values)
    locus = np.vstack([locus, locus[:1]])
    space = exp_mod.srgb_colourspace()
    gamut = np.vstack([space.primaries, space.primaries[:1]])
    white = exp_mod.d65_xy()

    fig = Figure(figsize=(5, 5), dpi=100)
    FigureCanvasAgg(fig)
    ax = fig.add_subplot(1, 1, 1)
    ax.plot(locus[:, 0], locus[:, 1], color="0.3", lw=1.2, label="spectral locus")
    ax.plot(gamut[:, 0], gamut[:, 1], color="tab:blue", lw=1.0, label="sRGB gamut")
    ref = reference_xy[np.all(np.isfinite(reference_xy), axis=1)]
    ax.scatter(ref[:, 0], ref[:, 1], s=22, facecolors="none", edgecolors="k", linewidths=0.6, label="reference")
    ok = np.all(np.isfinite(student_xy), axis=1)
    stu = student_xy[ok]
    label = "yours" if ok.all() else f"yours ({int((~ok).sum())} NaN/Inf left out)"
    ax.scatter(stu[:, 0], stu[:, 1], s=9, marker="x", color="tab:red", linewidths=0.7, label=label)
    ax.plot([white[0]], [white[1]], marker="+", color="tab:green", ms=12, mew=1.5, ls="none", label="D65")
    lo = np.minimum(-0.02, np.nanmin(stu, axis=0, initial=0.0) - 0.02) if stu.size else np.array([-0.02, -0.02])
    hi = np.maximum(0.9, np.nanmax(stu, axis=0, initial=0.0) + 0.02) if stu.size else np.array([0.9, 0.9])
    lo, hi = np.maximum(lo, -1.0), np.minimum(hi, 2.0)
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[1], hi[1])
    ax.set_xlabel("x")
    ax.set_ylabel("y")
    ax.set_title(title, fontsize=10)
    ax.set_aspect("equal", adjustable="box")
    ax.grid(True, lw=0.3, alpha=0.5)
    ax.legend(loc="upper right", fontsize=7)
    fig.tight_layout()
    fig.savefig(str(path), dpi=100)
    return path


def _safe(name: str) -> str:
    return "".join(ch if ch.isalnum() or ch in "-_" else "_" for ch in name)


def write_check_images(evaluator: FunctionEvaluator, program, check: CheckSpec, function: str,
                       tol: Tolerance, folder: Path) -> dict[str, str]:
    """PNGs of one check: ramp:student, ramp:reference, error, and chromaticity for the XYZ checks."""
    from ..io.images import heatmap, write_image

    pic = picture_inputs(function)
    h, w, _ = pic.shape
    flat = pic.reshape(-1, 3)
    student = evaluator.run(program, function, flat)
    reference = exp_mod.expected(function, flat)
    graded = exp_mod.graded(function, flat)
    err = pair_errors(function, student, reference, graded).reshape(h, w)
    mask = graded.any(axis=1).reshape(h, w)
    base = folder / _safe(check.id)
    c = student.shape[1]
    images = {
        "ramp:reference": write_image(f"{base}.ramp-reference.png", _upscale(display(function, reference.reshape(h, w, c)))),
        "ramp:student": write_image(f"{base}.ramp-student.png", _upscale(display(function, student.reshape(h, w, c)))),
        "error": write_image(f"{base}.error.png", _upscale(heatmap(err, HEATMAP_SCALE * tol.pixel, mask))),
    }
    if function in ("linear_rgb_to_xyz", "xyz_to_xyY"):
        cube = grid_mod.cube_points()
        if function == "linear_rgb_to_xyz":
            s_xyz = evaluator.run(program, function, cube).astype(np.float64)
            with np.errstate(invalid="ignore", divide="ignore"):
                s_xy = s_xyz[:, :2] / s_xyz.sum(axis=1, keepdims=True)
            r_xy = exp_mod.xyz_to_xyY(exp_mod.linear_rgb_to_xyz(cube))[:, :2]
            title = "linear_rgb_to_xyz: xy of the RGB cube"
        else:
            xyz = exp_mod.linear_rgb_to_xyz(cube).astype(np.float32)
            s_xy = evaluator.run(program, function, xyz)[:, :2].astype(np.float64)
            r_xy = exp_mod.xyz_to_xyY(xyz)[:, :2]
            title = "xyz_to_xyY: xy of the RGB cube"
        images["chromaticity"] = chromaticity_image(Path(f"{base}.chromaticity.png"), s_xy, r_xy, title)
    return {k: str(v) for k, v in images.items()}
