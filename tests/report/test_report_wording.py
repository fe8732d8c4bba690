"""The shared phrases."""
from __future__ import annotations

import math

import pytest

from grader.model.result import Verdict
from grader.report import wording


@pytest.mark.parametrize(
    "value, text",
    [(3.0, "3"), (2.5, "2.5"), (0.25, "0.25"), (3120, "3120"), (100.0, "100"), (-0.0, "0"),
     (math.nan, "n/a"), (math.inf, "inf"), (-math.inf, "-inf"), (1 / 3, "0.33")],
)
def test_number(value, text):
    assert wording.number(value) == text


@pytest.mark.parametrize(
    "verdict, line",
    [
        (Verdict("compile-error", "oops", stage="vertex", file="a.vert", line=3), "a.vert:3 (vertex): oops"),
        (Verdict("compile-error", "oops", file="a.vert"), "a.vert: oops"),
        (Verdict("link-error", "no main", stage="link"), "link-error (link): no main"),
        (Verdict("timeout", "took over 10 s"), "timeout: took over 10 s"),
    ],
)
def test_error_line(verdict, line):
    assert wording.error_line(verdict) == line


def test_figures_leave_out_zero_coverage_and_missing_metrics(some_fail):
    spec, geometry = some_fail.checks[1], some_fail.checks[2]
    assert wording.figures(spec) == "max 181.0/255, mean 10.7/255, bad 18.30%"
    assert wording.figures(geometry) == "coverage off 31%"


def test_diagnosis_sentence(some_fail):
    assert wording.diagnosis(some_fail.checks[1]).endswith("never added. (matches: no-specular)")
    assert wording.diagnosis(some_fail.checks[2]).startswith("The object is not where")


@pytest.mark.parametrize(
    "name, caption",
    [("student", "Your shader"), ("mutant:no-specular", "Closest known mistake: no-specular"),
     ("ramp:student", "Ramp — your shader"), ("chromaticity", "Chromaticity")],
)
def test_image_caption(name, caption):
    assert wording.image_caption(name) == caption


def test_image_order():
    names = ["ramp:student", "mutant:x", "error", "student", "dont_care", "reference"]
    assert wording.image_order(names) == ["reference", "ramp:student", "student", "error", "dont_care", "mutant:x"]
    colour = ["error", "ramp:student", "chromaticity", "ramp:reference"]
    assert wording.image_order(colour) == ["ramp:reference", "ramp:student", "error", "chromaticity"]
