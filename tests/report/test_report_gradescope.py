"""Gradescope's results.json."""
from __future__ import annotations

import json

from grader.report.gradescope import gradescope_results, grader_failed_results, write_gradescope
from report_samples import MISSING_SPECULAR

TEST_KEYS = {"name", "score", "max_score", "status", "output", "visibility"}


def test_documented_fields(some_fail, tmp_path):
    d = gradescope_results(some_fail)
    assert d["score"] == 2.0 and d["max_score"] == 6.0 and d["execution_time"] == 1.84
    assert "phong: 2/6 points, 1 of 3 checks passed." in d["output"]
    assert "Spot light cones were not checked" in d["output"]
    assert d["extra_data"] == {"lab": "phong", "renderer": some_fail.renderer, "grader_version": "0.1.0", "seed": 1234}
    assert all(set(t) >= TEST_KEYS for t in d["tests"])
    assert [t["status"] for t in d["tests"]] == ["passed", "failed", "failed"]
    assert [t["number"] for t in d["tests"]] == ["1", "2", "3"]
    spec = d["tests"][1]
    assert spec["name"] == "Phong specular (phong-specular)" and spec["score"] == 0 and spec["max_score"] == 3
    assert f"{MISSING_SPECULAR} (matches: no-specular)" in spec["output"] and "max 181.0/255" in spec["output"]
    assert sum(t["max_score"] for t in d["tests"]) == d["max_score"]
    back = json.loads(write_gradescope(d, tmp_path / "results" / "results.json").read_text())
    assert back == d


def test_hidden_checks_visible_after_the_due_date(with_hidden):
    d = gradescope_results(with_hidden)
    vis = {t["name"].split("(")[-1].rstrip(")"): t["visibility"] for t in d["tests"]}
    assert vis == {"visible-ok": "visible", "hidden-lights": "after_due_date", "hidden-material": "after_due_date"}
    assert "SECRET" not in d["output"] and "/6" not in d["output"]  # the summary gives nothing hidden away
    d = gradescope_results(with_hidden, show_hidden_after_due=False)
    assert [t["visibility"] for t in d["tests"]] == ["visible", "after_published", "after_published"]


def test_compile_error_is_a_failed_visible_test_first(compile_error):
    d = gradescope_results(compile_error)
    assert d["score"] == 0 and d["max_score"] == 10
    first, *checks = d["tests"]
    assert first["name"] == "Shaders compile" and first["status"] == "failed" and first["visibility"] == "visible"
    assert "phong.frag:12 (fragment)" in first["output"] and "phong.vert:30 (vertex)" in first["output"]
    assert first["max_score"] == 0  # the checks carry the points
    assert [t["status"] for t in checks] == ["failed"] * 3
    assert sum(t["max_score"] for t in d["tests"]) == 10


def test_compile_error_without_checks_is_worth_the_lab(compile_error_bare):
    d = gradescope_results(compile_error_bare)
    (test,) = d["tests"]
    assert test["status"] == "failed" and test["visibility"] == "visible"
    assert test["score"] == 0 and test["max_score"] == 10


def test_timeout_is_a_failed_test(timed_out):
    d = gradescope_results(timed_out)
    assert d["tests"][0]["name"] == "Problem: timeout" and d["tests"][0]["status"] == "failed"
    assert "Problems: timeout." in d["output"]


def test_nan_metrics_stay_strict_json(nan_metrics, tmp_path):
    text = write_gradescope(gradescope_results(nan_metrics), tmp_path / "r.json").read_text()
    json.loads(text, parse_constant=lambda c: (_ for _ in ()).throw(ValueError(c)))


def test_grader_failure_is_never_an_empty_result():
    d = grader_failed_results("Traceback: boom", 10)
    assert d["score"] == 0 and d["max_score"] == 10
    (test,) = d["tests"]
    assert test["visibility"] == "visible" and test["status"] == "failed" and test["max_score"] == 10
    assert "boom" in test["output"] and "grader failed" in test["name"]


def test_a_submission_the_grader_could_not_grade_is_flagged_and_said_so(compile_error):
    from grader.model.verdicts import VerdictKind
    from report_samples import with_first_error

    limit = with_first_error(compile_error, id=VerdictKind.GRADER_FAILED, message="GLSL 4.60 is not supported")
    d = gradescope_results(limit)
    assert d["extra_data"]["grader_failed"] is True  # Gradescope's 0 is no mark: the instructor can find it
    assert d["output"].startswith("phong: not graded: the grader failed, not a mistake of yours.")
    assert "grader_failed" not in gradescope_results(compile_error)["extra_data"]  # the student's own compile error
