"""What a student reads about a generic failure: how the picture differs (brighter or darker,
which channels, where on the reference's geometry), which limit failed, fitted fall-offs as
maths, and each sentence once in the platforms' outputs."""
from __future__ import annotations

import re
from pathlib import Path

import pytest

from grader.diagnose.fitting import attenuation_text, polynomial
from grader.diagnose.submission import write_reference_submission
from grader.io.labs import find_lab
from grader.model.result import CheckResult, Diagnosis
from grader.report import wording
from grader.report.gradescope import gradescope_results
from grader.report.prairielearn import prairielearn_results
from grader.model.request import GradingRequest


def _graded(grading, tmp_path: Path, lab_id: str, mutant=None, find=None, replace=None):
    lab = find_lab(lab_id)
    folder = write_reference_submission(lab, tmp_path / (mutant or "edited"), mutant)
    if find is not None:
        for frag in folder.glob("*.frag"):
            text = frag.read_text()
            assert find in text
            frag.write_text(text.replace(find, replace))
    return grading.grade(GradingRequest.of(lab, include_hidden=True, seed=0), folder)


def test_emission_inside_the_light_loop_is_said_brighter_in_the_emissions_channels(grading, tmp_path):
    """The issue's case: emission added once per light (no catalogue mistake names it in this
    lab) said only "differs ... by up to 89/255"; now how and where, true of the pictures."""
    result = _graded(grading, tmp_path, "light-sources", find="colour += att * spot * term;",
                     replace="colour += att * spot * term + material.emission.rgb;")
    failed = [c for c in result.checks if not c.passed]
    assert failed and not any(c.diagnoses for c in failed)
    for c in failed:
        assert re.search(r"; yours is brighter (mostly )?in [a-z ,]+, (nearly everywhere|mostly on|spread over)",
                         c.message), c.message
        assert "darker" not in c.message
    # The scene's emission is warm: red and green are named, blue, which it lacks, is not.
    emission = next(c for c in failed if c.id == "emission-with-attenuation")
    assert "in red and green" in emission.message and "blue" not in emission.message
    assert wording.diagnosis(emission) == emission.message  # no name: the sentence itself is the diagnosis


def test_a_diffuse_term_that_goes_negative_is_darker_on_the_unlit_side(grading, tmp_path):
    result = _graded(grading, tmp_path, "lighting-terms", "diffuse-not-clamped")
    c = next(c for c in result.checks if c.id == "sum-emission")
    assert not c.passed and c.diagnoses[0].id == "diffuse-not-clamped"
    assert re.search(r"yours is darker [^;.]*, mostly on the unlit side \(\d+% of them\)", c.message), c.message


def test_a_mistakes_sentence_is_read_once_in_gradescope_and_prairielearn(grading, tmp_path):
    result = _graded(grading, tmp_path, "lighting-terms", "specular-phong-reflect")
    check = next(c for c in result.checks if c.id == "specular")
    sentence = check.diagnoses[0].message
    assert sentence in check.message
    test = next(t for t in gradescope_results(result)["tests"] if t["name"].endswith("(specular)"))
    assert test["output"].count(sentence) == 1, test["output"]
    assert "Mistake named above: specular-phong-reflect (looks exactly like)" in test["output"]
    pl = next(t for t in prairielearn_results(result)["tests"] if t["name"] == "specular")
    assert pl["output"].count(sentence) == 1, pl["output"]
    # the figures the sentences rest on stay
    assert "Figures: max " in test["output"]


def _mean_only(diagnoses=()) -> CheckResult:
    """A check as grading records one that failed on its mean error with no pixel over the threshold."""
    metrics = {"max_error": 3.0 / 255, "mean_error": 1.9 / 255, "bad_fraction": 0.0, "bad_pixels": 0,
               "compared_pixels": 6000, "max_error_limit": 0.25, "mean_error_limit": 0.5 / 255,
               "bad_fraction_limit": 0.002}
    return CheckResult("diffuse", "Diffuse", False, 2.0, "The diffuse term differs from the reference by 1.9/255 "
                       "on average (the mean error is 1.9/255, the limit 0.5/255).", metrics,
                       diagnoses=tuple(diagnoses))


def test_a_fail_whose_bad_share_reads_zero_says_which_limit_failed():
    plain = _mean_only()
    assert wording.limits_failed(plain) == ["mean_error"]
    assert wording.metric(plain.metrics, "bad_fraction") == "0%"
    # its own message already says the limit: not twice
    assert wording.diagnosis(plain) == plain.message
    named = _mean_only([Diagnosis("ambient-missing", "The ambient term is missing.", confidence="resembles")])
    text = wording.diagnosis(named)
    assert text.startswith("The ambient term is missing. (resembles: ambient-missing)")
    assert ("It fails on the mean error (1.9/255, over its limit of 0.5/255); the share of pixels over the "
            "per-pixel threshold (0%) is within its limit.") in text
    # a check that records no limits (older results, the colour lab) gets no note
    bare = CheckResult("x", "X", False, 1.0, "m", {"mean_error": 0.1, "bad_fraction": 0.0})
    assert wording.limit_note(bare) == ""


def test_a_share_that_is_not_zero_never_reads_zero():
    assert wording.metric({"bad_fraction": 1 / 20000}, "bad_fraction") == "0.005%"
    assert wording.metric({"bad_fraction": 0.0}, "bad_fraction") == "0%"
    assert wording.metric({"bad_fraction": 0.183}, "bad_fraction") == "18.30%"


@pytest.mark.parametrize("coefficients, text", [
    ((1.0, 0.21, -1.44e-6), "1 + 0.21 d - 1.44e-06 d²"),
    ((0.0, 0.0, 1.0), "d²"),
    ((1.0, 1.0, 0.0), "1 + d"),
    ((-0.5, 0.0, 2.0), "-0.5 + 2 d²"),
    ((0.0, 0.0, 0.0), "0"),
])
def test_fitted_polynomials_read_as_maths(coefficients, text):
    assert polynomial(coefficients) == text
    assert "+ -" not in text and "^" not in text


def test_an_attenuation_reads_as_a_fraction():
    assert attenuation_text(1.0, 0.05, 0.01) == "1 / (1 + 0.05 d + 0.01 d²)"
    assert attenuation_text(0.0, 0.0, 1.0) == "1 / d²"
    assert attenuation_text(1.0, 0.0, 0.0) == "1"
