"""Comparing a colour function's outputs with the expected values (pure NumPy).

Per-point error: the largest absolute channel difference over the graded
channels (expected.graded); a hue counts circularly in *turns* (difference
mod 360 degrees, divided by 360), plus how far the student's hue lies outside
[0, 360] (so a hue of -30 instead of 330 is an error of 30 degrees).  The
thresholds and their calibration are in docs/colour-lab.md.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import lru_cache
from typing import Optional

import numpy as np

from ..model.lab import ColourCheck, Tolerance
from . import expected as exp_mod
from . import grid as grid_mod
from .evaluate import SIGNATURES

# Thresholds per function when a lab writes no tolerance for a check (its tolerance is
# None); labs/colour-models/lab.toml states the same values.
# Calibration: docs/colour-lab.md.
_STRICT = Tolerance(pixel=1e-4, bad_fraction=1e-3, mean=1e-5, max=1e-3)
_XYZ = Tolerance(pixel=5e-4, bad_fraction=1e-3, mean=3e-4, max=1e-3)
DEFAULT_TOLERANCES = {name: (_XYZ if name == "linear_rgb_to_xyz" else _STRICT) for name in SIGNATURES}


def tolerance_for(check: ColourCheck) -> Tolerance:
    if check.tolerance is None:
        return DEFAULT_TOLERANCES.get(check.function or "", _STRICT)
    return check.tolerance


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


@lru_cache(maxsize=None)
def expected_on_grid(function: str) -> tuple[np.ndarray, np.ndarray]:
    """The expected values and graded channels of ``function`` on its grid (computed once per process)."""
    inputs = grid_mod.grid_for(function)
    e, g = exp_mod.expected(function, inputs), exp_mod.graded(function, inputs)
    e.setflags(write=False)
    g.setflags(write=False)
    return e, g
