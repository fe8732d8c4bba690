"""Image-level findings come first and are true; a mistake is named only when its
render explains the picture; alpha is judged once, on its own."""
from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from grader.compare.masks import CompareMasks
from grader.compare.metrics import band_error, compare_images
from grader.diagnose.interface import unwritten_inputs, unwritten_outputs
from grader.diagnose.match import RESEMBLES_FACTOR, rank_mutants
from grader.io.labs import find_lab, list_labs
from grader.model.findings import FINDING_KINDS, Finding
from grader.model.lab import Tolerance
from grader.model.result import SubmissionResult, finding_from_dict, finding_to_dict
from grader.report import wording
from grader.model.request import GradingRequest

CORPUS = Path(__file__).resolve().parents[1] / "submissions" / "corpus"
LIGHTING = [lab for lab in list_labs() if lab.kind == "lighting"]


def test_finding_kinds_are_a_closed_set_and_findings_are_values():
    with pytest.raises(ValueError):
        Finding("looks-odd", "?")
    f = Finding("black", "Your image is black.", {"compared_pixels": 3, "place": None})
    with pytest.raises(AttributeError):
        f.kind = "constant"
    with pytest.raises(TypeError):
        f.evidence["compared_pixels"] = 4
    assert finding_from_dict(finding_to_dict(f)) == f
    assert set(FINDING_KINDS) >= {"black", "constant", "alpha", "nan-output", "geometry", "unwritten-input"}


@pytest.mark.parametrize("lab", LIGHTING, ids=lambda lab: lab.id)
def test_untouched_starter_gets_findings_and_no_mistake_name(grading, lab):
    """The starters paint the diffuse colour unlit: black in the isolated ambient, specular
    and emission terms, one flat colour elsewhere; no catalogue mistake is that picture."""
    result = grading.grade(GradingRequest.of(lab, include_hidden=True, seed=3), lab.root / "starter")
    failed = [c for c in result.checks if not c.passed]
    assert failed
    assert not [d.id for c in failed for d in c.diagnoses]
    kinds = {f.kind for c in failed for f in c.findings}
    assert kinds & {"black", "constant"}, [(c.id, c.message) for c in failed]


def test_black_image_is_never_named_even_when_a_mutant_renders_black(grading, tmp_path):
    """A specular line commented out: the isolated specular term is black, and so is the
    specular-missing mutant's; the black finding is said and no name given there."""
    result = grading.grade(GradingRequest.of(find_lab("lighting-terms")), CORPUS / "specular-line-commented")
    spec = next(c for c in result.checks if c.id == "specular")
    assert [f.kind for f in spec.findings] == ["black"]
    assert not spec.diagnoses
    assert wording.diagnosis(spec) == spec.findings[0].message
    assert spec.message.startswith("Your image of the specular term is black")


def test_alpha_errors_are_one_finding_and_shown_in_the_html(grading, tmp_path):
    lab = find_lab("lighting-terms")
    result = grading.grade(GradingRequest.of(lab, artifacts=tmp_path, images=True), CORPUS / "alpha-zero")
    assert all(c.passed for c in result.checks)
    alpha = [f for f in result.findings if f.kind == "alpha"]
    assert len(alpha) == 1 and not any(f.kind == "alpha" for c in result.checks for f in c.findings)
    assert "0.00" in alpha[0].message and "material.diffuse.a" in alpha[0].message
    assert all("alpha:student" in c.images for c in result.checks)
    # Survives the JSON round trip of the worker.
    again = SubmissionResult.from_json(result.to_json(images=True))
    assert again == result


def test_alpha_with_points_is_a_check_of_its_own(grading):
    lab = replace(find_lab("lighting-terms"), alpha_points=1.0)
    wrong = grading.grade(GradingRequest.of(lab, include_hidden=True, seed=3), CORPUS / "alpha-vec4-sum")
    right = grading.grade(GradingRequest.of(lab, include_hidden=True, seed=3), CORPUS / "correct-webgl-style")
    a_wrong = next(c for c in wrong.checks if c.id == "alpha")
    a_right = next(c for c in right.checks if c.id == "alpha")
    assert not a_wrong.passed and a_wrong.score == 0 and a_wrong.max_score == 1.0
    assert a_right.passed and right.score == right.max_score == lab.max_score
    assert wrong.score == wrong.max_score - 1.0
    assert not wrong.findings  # the check carries it


def test_correct_reference_has_no_findings(grading, tmp_path):
    from grader.diagnose.submission import write_reference_submission

    lab = find_lab("light-sources")
    result = grading.grade(GradingRequest.of(lab, include_hidden=True, seed=3),
                           write_reference_submission(lab, tmp_path))
    assert not result.findings and not any(c.findings for c in result.checks)


def test_interface_reading_is_conservative():
    vs = "#version 330 core\nout vec3 vNorm; // vNormal\nout vec3 vPos;\nvoid main(){ vNorm = vec3(1.0); vPos = vec3(0.0); }"
    fs = "#version 330 core\nin vec3 vNormal;\nin vec3 vPos;\nout vec4 c;\nvoid main(){ c = vec4(vNormal + vPos, 1.0); }"
    assert [v["name"] for v in unwritten_inputs(vs, fs)] == ["vNormal"]  # a comment is not a write
    # declared but never assigned
    vs2 = "out vec3 vNormal;\nout vec3 vPos;\nvoid main(){ vPos = vec3(0.0); }"
    assert unwritten_inputs(vs2, fs) == [{"name": "vNormal", "type": "vec3", "declared_in_vertex": True}]
    # a macro or a helper that mentions the name counts as a write
    vs3 = "out vec3 vNormal, vPos;\n#define SET(x) vNormal = x\nvoid main(){ SET(vec3(1.0)); vPos = vec3(0.0); }"
    assert unwritten_inputs(vs3, fs) == []
    # an input declared but never used is not a finding
    fs2 = "in vec3 vNormal;\nin vec3 vPos;\nout vec4 c;\nvoid main(){ c = vec4(vPos, 1.0); }"
    assert unwritten_inputs(vs, fs2) == []
    assert unwritten_outputs("out vec4 c;\nvoid main(){\n// c = vec4(1.0);\n}") == [{"name": "c", "type": "vec4"}]
    assert unwritten_outputs(fs) == []


def _masks(h=9, w=9, band_cols=(4,)):
    cov = np.ones((h, w), bool)
    band = np.zeros((h, w), bool)
    band[:, list(band_cols)] = True
    return CompareMasks(cov, band, np.zeros((h, w), bool), {})


def test_edge_band_catches_a_missing_one_pixel_feature():
    """A one-pixel bright line of the reference inside the band, absent in the student's
    image: one-way matching lets it pass (the student's dark pixel matches the reference's
    dark neighbour), the two-way test does not."""
    tol = Tolerance(min_compared_pixels=0)  # synthetic images far smaller than a scene
    masks = _masks()
    ref = np.zeros((9, 9, 4), np.float32)
    ref[..., 3] = 1.0
    ref[:, 4, :3] = 0.9  # the one-pixel feature, in the band
    student = ref.copy()
    student[:, 4, :3] = 0.0
    forward = band_error(student[..., :3], ref[..., :3], masks.coverage, masks.band)
    assert forward.max() == 0.0  # what the one-way test saw
    cmp = compare_images(student, masks.coverage, ref, masks, tol)
    assert not cmp.passed and cmp.metrics["bad_pixels"] == 9
    assert cmp.metrics["max_error"] == pytest.approx(0.9)


def test_edge_band_still_forgives_an_edge_moved_by_one_pixel():
    tol = Tolerance(min_compared_pixels=0)  # synthetic images far smaller than a scene
    masks = _masks(band_cols=(3, 4, 5))
    ref = np.zeros((9, 9, 4), np.float32)
    ref[..., 3] = 1.0
    ref[:, 4:, :3] = 0.8  # a colour step at column 4
    student = ref.copy()
    student[:, 4, :3] = 0.0  # the step one pixel to the right
    assert compare_images(student, masks.coverage, ref, masks, tol).passed


def test_ranking_names_only_mutants_whose_render_explains_the_picture():
    tol = Tolerance(min_compared_pixels=0)  # synthetic images far smaller than a scene
    masks = _masks(band_cols=())
    ref = np.full((9, 9, 4), 0.5, np.float32)
    near = ref.copy()
    near[..., :3] = 0.45  # what the student drew, within tolerance of this mutant
    far = ref.copy()
    far[..., :3] = 0.3  # closer to the student than the reference, but explains nothing
    student = near.copy()
    student[0, 0, :3] += 1.0 / 255  # rounding-level difference
    sev_ref = compare_images(student, masks.coverage, ref, masks, tol).severity
    found = rank_mutants(student, masks.coverage, ref, {"near": near, "far": far},
                         {"near": "n", "far": "f"}, masks, tol, sev_ref)
    assert [(d.id, d.confidence) for d in found] == [("near", "exact")]
    # A picture between the two, within RESEMBLES_FACTOR of neither: no name at all.
    between = ref.copy()
    between[..., :3] = 0.4
    sev_ref = compare_images(between, masks.coverage, ref, masks, tol).severity
    assert rank_mutants(between, masks.coverage, ref, {"near": near, "far": far},
                        {"near": "n", "far": "f"}, masks, tol, sev_ref) == []
    # A nearly right picture is close to a mutant that changes little, and explained by it no
    # better than by the reference: no name.
    masks = _masks(64, 64, band_cols=())
    ref = np.full((64, 64, 4), 0.5, np.float32)
    slight = ref.copy()
    slight[0, 0, :3] += 0.3  # one pixel over the largest error: just failing
    small_change = ref.copy()
    small_change[9, 9, :3] += 0.3  # a mutant that changes another pixel only
    sev_ref = compare_images(slight, masks.coverage, ref, masks, tol).severity
    sev_mut = compare_images(slight, masks.coverage, small_change, masks, tol).severity
    assert 1.0 < sev_mut <= RESEMBLES_FACTOR and sev_mut > sev_ref / 5
    assert rank_mutants(slight, masks.coverage, ref, {"small": small_change}, {"small": "s"}, masks, tol, sev_ref) == []
    assert RESEMBLES_FACTOR > 1.0


def test_result_schema_lists_the_finding_kinds():
    import json
    import re

    doc = (Path(__file__).resolve().parents[2] / "docs" / "result-schema.md").read_text()
    schema = json.loads(re.search(r"<!-- schema:start -->\s*```json\n(.*?)```", doc, re.S).group(1))
    assert schema["$defs"]["finding"]["properties"]["kind"]["enum"] == list(FINDING_KINDS)


def test_a_few_bad_pixels_are_counted_placed_and_marked(grading, tmp_path):
    from grader.io.images import read_image
    from grader.report.html import render_html

    result = grading.grade(GradingRequest.of(find_lab("lighting-terms"), artifacts=tmp_path, include_hidden=True, seed=3, images=True),
                           CORPUS / "terminator-epsilon")
    check = next(c for c in result.checks if c.id == "specular-backlit")
    few = next(f for f in check.findings if f.kind == "few-pixels")
    places = few.evidence["pixels"]
    assert 0 < len(places) == check.metrics["bad_pixels"] <= 20
    assert all(p["place"] == "the shadow terminator" for p in places)
    assert f"{len(places)} pixels on the shadow terminator differ" in check.message
    assert "0.0%" not in check.message
    marked = read_image(check.images["marked"])
    x, y = places[0]["x"], places[0]["y"]
    assert tuple(marked[y - 3, x, :3].round(3)) == (0.0, 1.0, 1.0)  # the square's edge
    assert "failing pixels marked" in render_html(result)
