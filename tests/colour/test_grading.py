"""Grading the colour lab: the reference, correct alternatives, the mistake catalogue, pictures."""
from __future__ import annotations

import json
import math
import re
from pathlib import Path

import numpy as np
import pytest

from grader.colour.evaluate import SIGNATURES
from grader.colour.compare import DEFAULT_TOLERANCES, tolerance_for
from grader.colour.diagnosis import candidate_mutants, load_catalogue, mutant_text, reference_text
from grader.colour.grade import grade_colour_checks
from grader.io.images import read_image
from grader.model.result import SubmissionResult
from grader.model.request import GradingRequest

CATALOGUE = load_catalogue()
VARIANTS = sorted((Path(__file__).parent / "correct_variants").glob("*.glsl"))
REQUIRED_MUTANTS = {
    "hue-wrong-unit", "hue-not-wrapped", "hls-saturation-high-lightness", "cmyk-black-division",
    "srgb-gamma-2.2", "luminance-rec709", "xyz-matrix-transposed",
}
SEPARATION = 5.0  # a mutant fails its checks by at least this severity
INSIDE = 0.2  # a correct alternative stays within this severity


def _by_function(lab, results):
    return {c.function: r for c, r in zip(lab.checks, results)}


# -- the lab and the catalogue agree ------------------------------------------------


def test_lab_has_one_check_per_function_with_its_calibrated_thresholds(colour_lab):
    assert colour_lab.kind == "colour" and colour_lab.files == ("colour.glsl",)
    assert sorted(c.function for c in colour_lab.checks) == sorted(SIGNATURES)
    for c in colour_lab.checks:
        assert tolerance_for(c) == DEFAULT_TOLERANCES[c.function], c.id  # lab.toml states the same values


def test_a_tolerance_the_lab_writes_is_used_even_when_it_equals_the_lighting_defaults(colour_lab, tmp_path):
    """No [tolerance] written: the function's calibrated thresholds; the lighting defaults written: those."""
    from grader.io.labs import load_lab
    from grader.model.lab import Tolerance

    text = re.sub(r"(?m)^\[(?:checks\.)?tolerance\]\n(?:[a-z_]+ *=.*\n)+", "",
                  (colour_lab.root / "lab.toml").read_text(encoding="utf-8"))
    assert "tolerance" not in text.replace("tolerances", "")
    bare = tmp_path / "labs" / "colour-models"
    bare.mkdir(parents=True)
    (bare / "lab.toml").write_text(text, encoding="utf-8")
    for c in load_lab(bare).checks:
        assert c.tolerance is None and tolerance_for(c) == DEFAULT_TOLERANCES[c.function], c.id
    lighting = Tolerance()
    written = "\n".join(f"{f} = {getattr(lighting, f)!r}" for f in ("pixel", "bad_fraction", "mean", "max"))
    (bare / "lab.toml").write_text(text.replace("\n[[checks]]", f"\n[tolerance]\n{written}\n\n[[checks]]", 1),
                                   encoding="utf-8")
    assert all(tolerance_for(c) == lighting for c in load_lab(bare).checks)


def test_catalogue_covers_the_required_mistakes_and_the_lab_lists_them(colour_lab):
    assert REQUIRED_MUTANTS <= set(CATALOGUE)
    assert set(colour_lab.mutants) == set(CATALOGUE)
    for m in CATALOGUE.values():
        one = m.message.replace("Rec. ", "Rec ")
        assert one.endswith(".") and not re.search(r"[.!?;] +[A-Z]", one), m.id  # one sentence
        assert mutant_text(m) != reference_text()
    for c in colour_lab.checks:
        ids = {m.id for m in candidate_mutants(colour_lab, c, CATALOGUE)}
        assert ids == {m.id for m in CATALOGUE.values() if m.applies_to(c.function)}


# -- the reference and correct alternatives ------------------------------------------


def test_reference_scores_full_marks(ctx, colour_lab, submit):
    results, verdicts = grade_colour_checks(ctx, GradingRequest.of(colour_lab, repair_budget=0.0),
                                            submit(reference_text()), colour_lab.checks)
    assert verdicts == []
    assert sum(r.score for r in results) == colour_lab.max_score
    for r in results:
        assert r.passed and r.metrics["severity"] <= 0.02, (r.id, r.metrics)
        assert r.metrics["max_error"] < 2e-6 and r.diagnoses == ()
        assert set(r.metrics) >= {"max_error", "mean_error", "bad_fraction", "worst_input", "severity"}
        assert len(r.metrics["worst_input"]) == 3 and r.time_s > 0 and r.max_score == r.score
    # results travel as JSON
    sub = SubmissionResult(lab=colour_lab.id, max_score=colour_lab.max_score, checks=results)
    again = SubmissionResult.from_dict(json.loads(json.dumps(sub.to_dict())))
    assert again.checks[0].metrics == results[0].metrics


@pytest.mark.parametrize("variant", VARIANTS, ids=lambda p: p.stem)
def test_correct_alternatives_pass_well_inside(ctx, colour_lab, submit, variant):
    results, verdicts = grade_colour_checks(ctx, GradingRequest.of(colour_lab, repair_budget=0.0),
                                            submit(variant.read_text()), colour_lab.checks)
    assert verdicts == []
    for r in results:
        assert r.passed and r.metrics["severity"] <= INSIDE, (r.id, r.message, r.metrics)


# -- every mutant fails its checks and is recognised ------------------------------------


@pytest.mark.parametrize("mutant_id", sorted(CATALOGUE))
def test_mutant_fails_its_checks_and_is_diagnosed(ctx, colour_lab, submit, mutant_id):
    mutant = CATALOGUE[mutant_id]
    results, verdicts = grade_colour_checks(ctx, GradingRequest.of(colour_lab, repair_budget=0.0),
                                            submit(mutant_text(mutant)), colour_lab.checks)
    assert verdicts == []
    for fn, r in _by_function(colour_lab, results).items():
        if not mutant.applies_to(fn):
            assert r.passed, (mutant_id, r.id, r.message)  # the patches stay inside their functions
            continue
        assert not r.passed and r.score == 0
        assert r.metrics["severity"] >= SEPARATION, (mutant_id, r.id, r.metrics)
        assert r.diagnoses and r.diagnoses[0].id == mutant_id, (mutant_id, r.id, [d.id for d in r.diagnoses])
        d = r.diagnoses[0]
        # The naming rule: the student's values would pass were the mutant the reference.
        assert d.message == mutant.message and d.confidence == "exact" and d.severity <= 1.0
        assert d.distance < d.reference_distance


def test_nan_output_names_the_input(ctx, colour_lab, submit, checks_for):
    text = mutant_text(CATALOGUE["cmyk-black-division"])
    [r], _ = grade_colour_checks(ctx, GradingRequest.of(colour_lab, repair_budget=0.0), submit(text),
                                 checks_for(["rgb_to_cmyk"]))
    assert r.message.startswith("rgb_to_cmyk produces NaN/Inf at (0, 0, 0)")
    assert "all the wrong values are at black: every one of them" in r.message
    assert math.isinf(r.metrics["severity"]) and r.metrics["worst_input"] == [0.0, 0.0, 0.0]


# Mistakes written independently of the reference (on top of a correct variant):
# the diagnosis must not depend on matching the reference's code exactly.  Each
# reproduces its mutant's values within the check's tolerance ("looks exactly like"),
# but the precise Rec. 709 weights, which only resemble the catalogue's 4-digit ones.
# (The hue in turns in hls_to_rgb is not here: on the grid's hues of up to 1080
# degrees, read as turns, the student's own float32 rounding puts 0.8% of the points
# past the tolerance of the mutant's, and the rule names nothing: test_naming.py.)
PRECISE_REC709 = "dot(vec3(0.212656, 0.715158, 0.072186), rgb)"
STUDENT_MISTAKES = [
    ("colorsys_style", "return vec3(h * 360.0, l, s);", "return vec3(h, l, s);", "rgb_to_hls", "hue-wrong-unit"),
    ("colorsys_style", "float h = hls.x / 360.0;", "float h = hls.x / 255.0;", "hls_to_rgb", "hue-byte"),
    ("colorsys_style", "h = fract(h / 6.0);", "h = h / 6.0;", "rgb_to_hls", "hue-not-wrapped"),
    ("chroma_style", "C / (2.0 - 2.0 * L)", "C / (2.0 * L)", "rgb_to_hls", "hls-saturation-high-lightness"),
    ("chroma_style", "if (k == 1.0) {", "if (false) {", "rgb_to_cmyk", "cmyk-black-division"),
    ("chroma_style", "if (c[i] > 0.04045) o[i] = pow((c[i] + 0.055) / 1.055, 2.4);\n        else o[i] = c[i] / 12.92;",
     "o[i] = pow(c[i], 2.2);", "srgb_to_linear", "srgb-gamma-2.2"),
    ("colorsys_style", "if (v <= 0.0031308) return 12.92 * v;\n    return 1.055 * exp2(log2(v) / 2.4) - 0.055;",
     "return exp2(log2(v) / 2.2);", "linear_to_srgb", "srgb-gamma-2.2"),
    ("chroma_style", "dot(vec3(0.114, 0.587, 0.299), rgb.bgr)", "0.2126 * rgb.r + 0.7152 * rgb.g + 0.0722 * rgb.b",
     "luminance", "luminance-rec709"),
    ("colorsys_style", "return rgb * m;", "return m * rgb;", "linear_rgb_to_xyz", "xyz-matrix-transposed"),
    ("chroma_style", "if (s <= 0.0) {", "if (false) {", "xyz_to_xyY", "xyY-black-division"),
    ("colorsys_style", "return 0.299 * rgb.r + 0.587 * rgb.g + 0.114 * rgb.b;", "return (rgb.r + rgb.g + rgb.b) / 3.0;",
     "luminance", "luminance-average"),
    ("chroma_style", "dot(vec3(0.114, 0.587, 0.299), rgb.bgr)", PRECISE_REC709, "luminance", "luminance-rec709"),
]


@pytest.mark.parametrize("variant, find, replace, function, mutant_id", STUDENT_MISTAKES,
                         ids=[f"{m[3]}:{m[4]}" for m in STUDENT_MISTAKES])
def test_independently_written_mistakes_are_diagnosed(ctx, colour_lab, submit, checks_for,
                                                       variant, find, replace, function, mutant_id):
    text = (Path(__file__).parent / "correct_variants" / f"{variant}.glsl").read_text()
    assert text.count(find) == 1
    [r], verdicts = grade_colour_checks(ctx, GradingRequest.of(colour_lab, repair_budget=0.0),
                                        submit(text.replace(find, replace)), checks_for([function]))
    assert verdicts == [] and not r.passed
    assert [d.id for d in r.diagnoses] == [mutant_id], (r.message, r.diagnoses)
    assert r.diagnoses[0].confidence == ("resembles" if replace == PRECISE_REC709 else "exact"), r.diagnoses


def test_no_diagnosis_when_asked_not_to(ctx, colour_lab, submit, checks_for):
    text = mutant_text(CATALOGUE["luminance-rec709"])
    [r], _ = grade_colour_checks(ctx, GradingRequest.of(colour_lab, diagnose=False, repair_budget=0.0), submit(text),
                                 checks_for(["luminance"]))
    assert not r.passed and r.diagnoses == ()


def test_an_unrelated_error_is_not_blamed_on_a_catalogue_mistake(ctx, colour_lab, submit, checks_for):
    text = reference_text().replace("return vec3(h, l, s);", "return vec3(h, l * 0.9, s);")
    [r], _ = grade_colour_checks(ctx, GradingRequest.of(colour_lab, repair_budget=0.0), submit(text),
                                 checks_for(["rgb_to_hls"]))
    assert not r.passed and r.diagnoses == ()


# -- pictures for the report ------------------------------------------------------------------


def test_artifacts_show_student_and_reference(ctx, colour_lab, submit, checks_for, tmp_path):
    text = mutant_text(CATALOGUE["xyz-matrix-transposed"])
    checks = checks_for(["linear_rgb_to_xyz", "xyz_to_xyY", "rgb_to_hls", "rgb_to_cmyk", "luminance"])
    results, _ = grade_colour_checks(ctx,
                                     GradingRequest.of(colour_lab, artifacts=tmp_path / "art", repair_budget=0.0, images=True),
                                     submit(text), checks)
    by_fn = {c.function: r for c, r in zip(checks, results)}
    for fn, r in by_fn.items():
        want = {"ramp:student", "ramp:reference", "error"} | ({"chromaticity"} if "xyz" in fn.lower() else set())
        assert set(r.images) == want, fn
        for path in r.images.values():
            assert Path(path).is_file() and Path(path).suffix == ".png"
    xyz = by_fn["linear_rgb_to_xyz"]
    student, reference = read_image(xyz.images["ramp:student"]), read_image(xyz.images["ramp:reference"])
    assert student.shape == reference.shape and not np.allclose(student, reference)
    assert read_image(xyz.images["error"]).max() > 0.5  # the heat map lights up
    chroma = read_image(xyz.images["chromaticity"])
    assert 400 <= chroma.shape[0] <= 600 and 400 <= chroma.shape[1] <= 600
    ok = by_fn["xyz_to_xyY"]
    assert ok.passed and np.allclose(read_image(ok.images["ramp:student"]), read_image(ok.images["ramp:reference"]), atol=1 / 255)
