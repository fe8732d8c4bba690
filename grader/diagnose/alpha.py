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


def _value(x: float) -> str:
    return f"{x:.2f}"


def _range(lo: float, hi: float) -> str:
    return _value(lo) if abs(hi - lo) < 0.5 / 255 else f"{_value(lo)} to {_value(hi)}"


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
        written = (f"Your fragment output `{output[0]}` is a {output[1]}, so the alpha channel is never written "
                   f"(the driver leaves {_range(lo, hi)})")
        advice = f"declare `out vec4 {output[0]};` and write vec4(colour, material.diffuse.a)"
    elif abs(hi - lo) < 0.5 / 255:
        written = f"Your shader writes alpha {_value(lo)} on every pixel"
        advice = "write vec4(colour, material.diffuse.a)"
    else:
        written = (f"Your shader writes an alpha that changes across the surface, from {_value(lo)} to "
                   f"{_value(hi)}")
        advice = ("set it on its own, vec4(colour, material.diffuse.a): a vec4 sum of the lighting terms "
                  "adds up their alphas too")
    where = "every check" if len(wrong) == len(samples) else f"{len(wrong)} of {len(samples)} checks"
    message = (f"{written}; the contract asks for the material's diffuse alpha, material.diffuse.a "
               f"({asked} in these scenes): {advice}. The colours are graded on R, G, B alone; "
               f"the alpha differs on {where}.")
    evidence = {
        "checks": [s.check for s in wrong if not s.hidden], "student_min": lo, "student_max": hi,
        "largest_error": max(s.max_error for s in wrong),
        "output": list(output) if output else None,
    }
    return Finding("alpha", message, evidence)
