"""Fixtures: the synthetic results every reporter test uses (see report_samples.py)."""
from __future__ import annotations

import math

import numpy as np
import pytest

from grader.io.images import write_image
from grader.model.result import Diagnosis, SubmissionResult, Verdict
from report_samples import MISSING_SPECULAR, check, result, write_check_images


@pytest.fixture
def all_pass() -> SubmissionResult:
    return result([check("phong-ambient", True), check("phong-diffuse", True), check("phong-full", True, 4.0)])


@pytest.fixture
def some_fail(tmp_path) -> SubmissionResult:
    failing = check(
        "phong-specular",
        False,
        3.0,
        term="specular",
        diagnoses=[
            Diagnosis("no-specular", MISSING_SPECULAR, distance=0.001, reference_distance=0.042),
            Diagnosis("half-vector", "Blinn's half vector is used instead of the reflection vector", distance=0.02),
        ],
        images=write_check_images(tmp_path / "img", "spec", mutant="no-specular"),
    )
    geometry = check(
        "phong-geometry",
        False,
        1.0,
        message="The object is not where the reference draws it: check the vertex transform.",
        metrics={"coverage_mismatch": 0.31, "covered_pixels": 3208, "severity": 155.0},
    )
    ok = check("phong-diffuse", True, images=write_check_images(tmp_path / "img", "diff"))
    return result(
        [ok, failing, geometry],
        skipped=["Spot light cones were not checked: the lab has no spot lights.", "Hidden checks were not run (no seed)."],
    )


COMPILE_VERDICTS = [
    Verdict("compile-error", "'vec3' : syntax error: syntax error [near \"nrm\"]", stage="fragment", file="phong.frag",
            line=12, program="phong"),
    Verdict("compile-error", "undeclared identifier 'uLightPos'", stage="vertex", file="phong.vert", line=30,
            program="phong"),
]


@pytest.fixture
def compile_error() -> SubmissionResult:
    """As the pipeline reports it: every check failed, not graded, and the compile errors."""
    not_run = [
        check(cid, False, pts, message="not graded: the shaders did not compile", metrics={}, time_s=0.0)
        for cid, pts in (("phong-ambient", 2.0), ("phong-diffuse", 3.0), ("phong-specular", 5.0))
    ]
    return result(not_run, errors=[Verdict(**vars(v)) for v in COMPILE_VERDICTS], time_s=0.3, renderer="llvmpipe",
                  seed=None, skipped=["Nothing was rendered: the shaders did not compile."])


@pytest.fixture
def compile_error_bare() -> SubmissionResult:
    """A result with compile errors and no checks at all (SubmissionResult.failed)."""
    return SubmissionResult.failed("phong", 10.0, Verdict(**vars(COMPILE_VERDICTS[0])), renderer="llvmpipe")


@pytest.fixture
def timed_out() -> SubmissionResult:
    """The worker was killed after the first check: the rest are not graded."""
    rest = [check(cid, False, 2.0, message="not graded: the shaders took longer than 60 s", metrics={}, time_s=0.0)
            for cid in ("phong-diffuse", "phong-specular")]
    return result([check("phong-ambient", True), *rest],
                  errors=[Verdict("timeout", "the shaders took longer than 60 s")])


@pytest.fixture
def with_hidden(tmp_path) -> SubmissionResult:
    return result(
        [
            check("visible-ok", True),
            check("hidden-lights", False, 3.0, hidden=True, message="SECRET-HIDDEN-DETAIL",
                  diagnoses=[Diagnosis("light-space", "Lights are used in world space, not eye space")]),
            check("hidden-material", True, 1.0, hidden=True),
        ]
    )


@pytest.fixture
def nan_metrics() -> SubmissionResult:
    c = check(
        "phong-nan",
        False,
        2.0,
        message="Some pixels are NaN or infinite.",
        metrics={"max_error": math.nan, "mean_error": math.inf, "bad_fraction": np.float64(0.5),
                 "nonfinite_pixels": np.int64(17), "severity": math.inf, "coverage_mismatch": -math.inf},
        time_s=math.nan,
    )
    # as the pipeline does, the failed check's verdict is in the errors too
    return result([c], errors=[Verdict("nan-output", "Some pixels are NaN or infinite.", program="phong")])


@pytest.fixture
def big_images(tmp_path) -> SubmissionResult:
    """Three failing checks whose PNGs are incompressible noise, ~0.5 MB each."""
    rng = np.random.default_rng(0)
    checks = []
    for i in range(3):
        folder = tmp_path / f"big{i}"
        folder.mkdir()
        images = {}
        for name in ("reference", "student", "error"):
            images[name] = str(write_image(folder / f"{name}.png", rng.random((400, 400, 3), dtype=np.float32)))
        checks.append(check(f"big-{i}", False, images=images, diagnoses=[Diagnosis("no-specular", MISSING_SPECULAR)]))
    return result(checks)
