"""The JSON report: strict JSON, the documented keys and types, the schema in docs/result-schema.md."""
from __future__ import annotations

import json
import re
from pathlib import Path

import pytest

from grader.model.result import SubmissionResult
from grader.report.json_report import clean, result_to_json, write_json

SCHEMA_DOC = Path(__file__).resolve().parents[2] / "docs" / "result-schema.md"
FIXTURES = ["all_pass", "some_fail", "compile_error", "compile_error_bare", "timed_out", "with_hidden", "nan_metrics",
            "big_images"]


def strict_loads(text: str):
    def refuse(name):
        raise ValueError(f"non-standard JSON constant {name}")

    return json.loads(text, parse_constant=refuse)


def doc_schema() -> dict:
    text = SCHEMA_DOC.read_text(encoding="utf-8")
    block = re.search(r"<!-- schema:start -->\s*```json\n(.*?)```\s*<!-- schema:end -->", text, re.S)
    assert block, "docs/result-schema.md has no schema block"
    return json.loads(block.group(1))


@pytest.fixture(params=FIXTURES)
def any_result(request) -> SubmissionResult:
    return request.getfixturevalue(request.param)


def test_file_is_strict_json_with_required_keys(any_result, tmp_path):
    data = strict_loads(write_json(any_result, tmp_path / "r.json").read_text(encoding="utf-8"))
    for key, kind in {"lab": str, "passed": bool, "score": (int, float), "max_score": (int, float),
                      "checks": list, "errors": list, "renderer": str, "grader_version": str,
                      "skipped": list, "files": dict, "timings": dict}.items():
        assert isinstance(data[key], kind), key
    assert "time_s" in data and "seed" in data
    for c in data["checks"]:
        assert set(c) >= {"id", "passed", "score", "max_score", "message", "metrics", "time_s", "diagnoses"}
        assert "images" not in c
        assert all(set(d) >= {"id", "message"} for d in c["diagnoses"])
    for e in data["errors"]:
        assert isinstance(e["id"], str) and isinstance(e["message"], str)


def test_matches_the_documented_schema(any_result):
    jsonschema = pytest.importorskip("jsonschema")
    schema = doc_schema()
    jsonschema.Draft202012Validator.check_schema(schema)
    jsonschema.validate(result_to_json(any_result), schema)


def test_the_schema_admits_every_kind_of_metric_grading_writes():
    """Lists (a pixel, a worst input) and sentences (a likely cause) are metrics too, as grading writes them."""
    jsonschema = pytest.importorskip("jsonschema")
    from report_samples import check, result

    nan = check("phong-nan", False, metrics={"nonfinite_pixels": 4, "nonfinite_at": [9, 35], "severity": float("inf"),
                                             "nonfinite_cause": "the normal is (nearly) zero there"})
    colour = check("rgb-to-hls", False, metrics={"worst_input": [0.0, 0.5, 1.0], "worst_output": [float("nan"), 0, 1],
                                                 "max_hue_error_deg": 12.5, "points": 4096})
    jsonschema.validate(result_to_json(result([nan, colour])), doc_schema())


def test_schema_rejects_a_missing_key(all_pass):
    jsonschema = pytest.importorskip("jsonschema")
    data = result_to_json(all_pass)
    del data["checks"][0]["diagnoses"]
    with pytest.raises(jsonschema.ValidationError):
        jsonschema.validate(data, doc_schema())


def test_non_finite_numbers_become_null_or_strings(nan_metrics):
    data = strict_loads(json.dumps(result_to_json(nan_metrics), allow_nan=False))
    metrics = data["checks"][0]["metrics"]
    assert metrics["max_error"] is None
    assert metrics["mean_error"] == "inf"
    assert metrics["coverage_mismatch"] == "-inf"
    assert metrics["severity"] == "inf"
    assert metrics["bad_fraction"] == 0.5 and type(metrics["bad_fraction"]) is float
    assert metrics["nonfinite_pixels"] == 17 and type(metrics["nonfinite_pixels"]) is int
    assert data["checks"][0]["time_s"] is None


def test_compile_errors_keep_stage_file_line(compile_error):
    errors = result_to_json(compile_error)["errors"]
    assert errors[0] == {"id": "compile-error", "message": compile_error.errors[0].message,
                         "stage": "fragment", "file": "phong.frag", "line": 12, "program": "phong"}


def test_optional_error_keys_are_left_out_when_unknown(timed_out, nan_metrics):
    assert result_to_json(timed_out)["errors"] == [{"id": "timeout", "message": "the shaders took longer than 60 s"}]
    assert result_to_json(nan_metrics)["errors"] == [
        {"id": "nan-output", "message": "Some pixels are NaN or infinite.", "program": "phong"}
    ]


def test_reads_back_into_a_submission_result(some_fail):
    back = SubmissionResult.from_dict(result_to_json(some_fail))
    assert [c.id for c in back.checks] == [c.id for c in some_fail.checks]
    assert back.checks[1].diagnoses[0].id == "no-specular"
    assert back.score == some_fail.score and back.seed == some_fail.seed
    assert all(c.images == {} for c in back.checks)


def test_clean_handles_numpy_and_nesting():
    np = pytest.importorskip("numpy")
    assert clean({"a": [np.float32(0.5), np.bool_(True), (np.int64(3), float("nan"))]}) == {"a": [0.5, True, [3, None]]}
