"""The output alpha, judged once per submission.

The contract (docs/shader-interface.md) asks for one ``out vec4`` whose alpha
is the material's diffuse alpha.  Real shaders often write something else: a
vec4 sum of the lighting terms (their alphas add up), 0.0, or a vec3 output
whose alpha the driver leaves at 0.  Term checks compare R, G, B only, so
such a shader is graded on its colours, and this module says once, with what
was written and what was asked, that the alpha is wrong.  Whether that costs
points is the lab's choice (``alpha_points`` in lab.toml).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Optional

import numpy as np

from ..compare.metrics import Comparison
from ..model.findings import Finding
from ..model.message import say


@dataclass(frozen=True)
class AlphaSample:
    """What one check's renders showed of the alpha channel (compared pixels only)."""

    check: str
    program: str
    scene: str
    hidden: bool
    passed: bool
    student_min: float
    student_max: float
    reference_min: float
    reference_max: float
    max_error: float
    bad_fraction: float

    @classmethod
    def measure(cls, check: str, program: str, scene: str, hidden: bool, cmp: Comparison, student_alpha: np.ndarray,
                reference_alpha: np.ndarray, compare: np.ndarray) -> Optional["AlphaSample"]:
        if not compare.any():
            return None
        s, r = student_alpha[compare], reference_alpha[compare]
        finite = np.isfinite(s)
        s = s[finite] if finite.any() else np.zeros(1)
        m = cmp.metrics
        return cls(check, program, scene, hidden, cmp.passed, float(s.min()), float(s.max()), float(r.min()), float(r.max()),
                   float(m.get("max_error", np.inf)), float(m.get("bad_fraction", 1.0)))


def _value(x: float):
    return say("{x:.2f}", x=x)


def _range(lo: float, hi: float):
    return _value(lo) if abs(hi - lo) < 0.5 / 255 else say("{lo:.2f} to {hi:.2f}", lo=lo, hi=hi)


def alpha_finding(samples: list[AlphaSample], outputs: dict[str, Optional[tuple[str, str]]]) -> Optional[Finding]:
    """One finding for the whole submission when its alpha differs anywhere, else None.

    ``outputs`` maps a program to its fragment shader's declared output (name, type), when known.
    Hidden checks are used only where no visible check measured the alpha, and are never
    named: the finding is shown to students.
    """
    visible = [s for s in samples if not s.hidden]
    samples = visible or samples
    wrong = [s for s in samples if not s.passed]
    if not wrong:
        return None
    first = wrong[0]
    output = outputs.get(first.program)
    lo = min(s.student_min for s in wrong)
    hi = max(s.student_max for s in wrong)
    asked = _range(min(s.reference_min for s in wrong), max(s.reference_max for s in wrong))
    if output is not None and output[1] in ("vec3", "vec2", "float"):
        written = say("Your fragment output `{name}` is a {type}, so the alpha channel is never written (the driver "
                      "leaves {range})", name=output[0], type=output[1], range=_range(lo, hi))
        advice = say("declare `out vec4 {name};` and write vec4(colour, material.diffuse.a)", name=output[0])
    elif abs(hi - lo) < 0.5 / 255:
        written = say("Your shader writes alpha {alpha} on every pixel", alpha=_value(lo))
        advice = say("write vec4(colour, material.diffuse.a)")
    else:
        written = say("Your shader writes an alpha that changes across the surface, from {lo:.2f} to {hi:.2f}",
                      lo=lo, hi=hi)
        advice = say("set it on its own, vec4(colour, material.diffuse.a): a vec4 sum of the lighting terms adds up "
                     "their alphas too")
    where = say("every check") if len(wrong) == len(samples) else say("{n} of {total} checks", n=len(wrong),
                                                                      total=len(samples))
    message = say("{written}; the contract asks for the material's diffuse alpha, material.diffuse.a ({asked} in "
                  "these scenes): {advice}. The colours are graded on R, G, B alone; the alpha differs on {where}.",
                  written=written, asked=asked, advice=advice, where=where)
    evidence = {
        "checks": [s.check for s in wrong if not s.hidden], "student_min": lo, "student_max": hi,
        "largest_error": max(s.max_error for s in wrong),
        "output": list(output) if output else None,
    }
    return Finding("alpha", message, evidence)
