"""Real submissions through the real grader: references score full marks, every
catalogue mistake fails and is named, correct rewrites pass well inside the
thresholds."""
from __future__ import annotations

from pathlib import Path

import pytest

from grader.diagnose.submission import write_reference_submission
from grader.io.labs import find_lab, list_labs
from grader.model.request import GradingRequest

ROOT = Path(__file__).resolve().parents[2]
CORRECT = ROOT / "tests" / "submissions" / "correct"
LIGHTING = [lab for lab in list_labs() if lab.kind == "lighting"]
# Separation demanded between a mistake and the reference, in multiples of the
# pass threshold (severity 1 = just failing), and the margin demanded of
# correct rewrites (see docs/thresholds.md).
MUTANT_SEPARATION = 5.0
CORRECT_MARGIN = 0.05


def _severities(result):
    return {c.id: c.metrics.get("severity", 0.0) for c in result.checks}


@pytest.mark.parametrize("lab", LIGHTING, ids=lambda lab: lab.id)
def test_reference_scores_full_marks(grading, lab, tmp_path):
    result = grading.grade(GradingRequest.of(lab, include_hidden=True, seed=11),
                           write_reference_submission(lab, tmp_path))
    assert result.errors == ()
    assert result.score == result.max_score == lab.max_score
    assert all(c.passed for c in result.checks)
    assert max(_severities(result).values()) <= CORRECT_MARGIN


MUTANT_CASES = [(lab, mid) for lab in LIGHTING for mid in lab.mutants]


@pytest.mark.parametrize("lab,mutant", MUTANT_CASES, ids=[f"{lab.id}:{m}" for lab, m in MUTANT_CASES])
def test_catalogue_mistake_fails_and_is_diagnosed(grading, lab, mutant, tmp_path):
    folder = write_reference_submission(lab, tmp_path, mutant)
    result = grading.grade(GradingRequest.of(lab, include_hidden=True, seed=11), folder)
    failed = [c for c in result.checks if not c.passed]
    assert failed, f"{mutant} passes every check of {lab.id}"
    assert max(c.metrics["severity"] for c in failed) >= MUTANT_SEPARATION
    named = [c.id for c in failed if any(d.id == mutant for d in c.diagnoses)]
    assert named, f"{mutant} not diagnosed; got {[(c.id, [d.id for d in c.diagnoses]) for c in failed]}"
    for c in failed:
        assert c.score == 0
        assert c.message


CORRECT_CASES = [
    ("phong-correct", "lighting-terms", ROOT / "examples" / "submissions" / "phong-correct"),
    ("phong-correct", "light-sources", ROOT / "examples" / "submissions" / "phong-correct"),
    ("phong-correct", "normals", ROOT / "examples" / "submissions" / "phong-correct"),
    ("phong-split-nmatrix", "lighting-terms", CORRECT / "phong-split-nmatrix"),
    ("phong-split-nmatrix", "light-sources", CORRECT / "phong-split-nmatrix"),
    ("phong-cofactor-loop", "lighting-terms", CORRECT / "phong-cofactor-loop"),
    ("phong-cofactor-loop", "light-sources", CORRECT / "phong-cofactor-loop"),
    ("phong-cofactor-loop", "normals", CORRECT / "phong-cofactor-loop"),
    ("shading-modes-rewrite", "shading-modes", CORRECT / "shading-modes-rewrite"),
]


@pytest.mark.parametrize("name,lab_id,folder", CORRECT_CASES, ids=[f"{n}:{lab}" for n, lab, _ in CORRECT_CASES])
def test_correct_rewrite_passes_well_inside(grading, name, lab_id, folder):
    result = grading.grade(GradingRequest.of(find_lab(lab_id), include_hidden=True, seed=11), folder)
    assert result.errors == ()
    worst = max(_severities(result).items(), key=lambda kv: kv[1])
    assert all(c.passed for c in result.checks), [(c.id, c.message) for c in result.checks if not c.passed]
    assert worst[1] <= CORRECT_MARGIN, f"{name} on {lab_id}: {worst[0]} severity {worst[1]:.3g}"


def test_nmatrix_is_not_provided_in_the_normals_lab(grading):
    folder = CORRECT / "phong-split-nmatrix"  # correct where Nmatrix is given, uses the uniform
    result = grading.grade(GradingRequest.of(find_lab("normals")), folder)
    assert not result.passed
    assert any(d.id == "normal-matrix-uniform-missing" for c in result.checks for d in c.diagnoses)


@pytest.mark.parametrize("lab", list_labs(), ids=lambda lab: lab.id)
def test_starter_compiles_and_fails(grading, lab):
    result = grading.grade(GradingRequest.of(lab), lab.root / "starter")
    assert not [e for e in result.errors if e.id in ("compile-error", "link-error")], result.errors
    assert result.score < result.max_score


def test_hidden_checks_are_left_out_for_students_and_said_so(grading):
    lab = find_lab("lighting-terms")
    result = grading.grade(GradingRequest.of(lab), ROOT / "examples" / "submissions" / "phong-correct")
    assert all(not c.hidden for c in result.checks)
    assert len(result.checks) == len(lab.visible_checks()) < len(lab.checks)
    assert any("hidden" in s for s in result.skipped)


def test_hidden_variation_is_reproducible_from_the_seed(grading, tmp_path):
    lab = find_lab("lighting-terms")
    folder = write_reference_submission(lab, tmp_path, "specular-phong-reflect")
    a = grading.grade(GradingRequest.of(lab, include_hidden=True, seed=5), folder)
    b = grading.grade(GradingRequest.of(lab, include_hidden=True, seed=5), folder)
    c = grading.grade(GradingRequest.of(lab, include_hidden=True, seed=6), folder)
    sev = lambda r: next(x.metrics["mean_error"] for x in r.checks if x.id == "hidden-sum")  # noqa: E731
    assert a.seed == 5 and sev(a) == sev(b) and sev(a) != sev(c)


INDEPENDENT = ROOT / "tests" / "submissions" / "independent"


def _independent_cases():
    import tomllib

    data = tomllib.loads((INDEPENDENT / "expected.toml").read_text())
    return [(name, spec["lab"], spec["diagnosis"]) for name, spec in sorted(data.items())]


@pytest.mark.parametrize("name,lab_id,diagnosis", _independent_cases(), ids=lambda x: str(x))
def test_independently_written_mistake_is_diagnosed(grading, name, lab_id, diagnosis):
    result = grading.grade(GradingRequest.of(find_lab(lab_id), include_hidden=True, seed=3), INDEPENDENT / name)
    failed = [c for c in result.checks if not c.passed]
    assert failed and not result.errors
    assert any(d.id == diagnosis for c in failed for d in c.diagnoses)
    # The named mistake is the best match wherever it is named.
    assert all(c.diagnoses[0].id == diagnosis for c in failed if any(d.id == diagnosis for d in c.diagnoses))


def test_robustness_check_names_the_extreme_scene_and_the_mistake(grading):
    """Right on ordinary scenes, wrong outside a 90-degree spot cone (pow of a negative cosine)."""
    result = grading.grade(GradingRequest.of(find_lab("light-sources")),
                           ROOT / "tests" / "submissions" / "faulty" / "spot-pow-negative")
    failed = [c for c in result.checks if not c.passed]
    assert [c.id for c in failed] == ["robust-spot-cutoffs"]
    assert failed[0].scene == "extreme/spot-cutoffs"
    assert failed[0].diagnoses[0].id == "spot-pow-unguarded"


def test_nan_on_undefined_pixels_is_not_held_against_the_student(grading, tmp_path):
    """normalize(0) where the mesh's normals are zero: NaN there is don't-care, not a failure."""
    src = (ROOT / "examples" / "submissions" / "phong-correct")
    # n / length(n): NaN (0/0) where the stored normal is zero, and over the triangles that
    # interpolate it; the test writes NaN out there explicitly (min/max in the clamp would
    # swallow it on llvmpipe, and the compiler folds N - N to 0).
    frag = (src / "phong.frag").read_text().replace(
        "colour = vec4(min(max(sum, vec3(0.0)), vec3(1.0)), material.diffuse.a);",
        "colour = vec4(min(max(sum, vec3(0.0)), vec3(1.0)), material.diffuse.a);\n"
        "    if (any(isnan(vNormal))) colour = vec4(uintBitsToFloat(0x7fc00000u));")
    vert = (src / "phong.vert").read_text().replace("vNormal = n * inversesqrt(dot(n, n));", "vNormal = n / length(n);")
    (tmp_path / "phong.frag").write_text(frag)
    (tmp_path / "phong.vert").write_text(vert)
    result = grading.grade(GradingRequest.of(find_lab("normals")), tmp_path)
    check = next(c for c in result.checks if c.id == "robust-broken-mesh")
    assert check.metrics["nonfinite_dont_care_pixels"] > 0, "the test shader must produce NaN somewhere"
    assert check.passed, check.message
    assert not any(e.id == "nan-output" for e in result.errors)
