"""The result model: immutable values, derived totals, one exact strict-JSON codec (pure: no GL)."""
from __future__ import annotations

import dataclasses
import json
import math

import numpy as np
import pytest

from grader.model.result import CheckResult, Diagnosis, SubmissionResult, Verdict, dumps


def _check(cid="c", passed=True, points=2.0, **kw) -> CheckResult:
    return CheckResult(id=cid, title=cid, passed=passed, max_score=points, message="m", **kw)


def test_scores_and_pass_are_derived_from_the_parts():
    ok, bad = _check("a", True, 2.0), _check("b", False, 3.0)
    assert (ok.score, bad.score) == (2.0, 0.0)
    both = SubmissionResult(lab="l", max_score=5.0, checks=[ok, bad])
    assert both.score == 2.0 and not both.passed
    assert SubmissionResult(lab="l", max_score=2.0, checks=[ok]).passed
    assert not SubmissionResult(lab="l", max_score=2.0, checks=[ok], errors=[Verdict("timeout", "slow")]).passed
    assert not SubmissionResult(lab="l", max_score=2.0).passed  # nothing was graded
    with pytest.raises(TypeError):
        SubmissionResult(lab="l", max_score=1.0, score=1.0)  # a total cannot be given, only derived


def test_results_cannot_be_patched():
    c = _check(metrics={"max_error": 0.5})
    r = SubmissionResult(lab="l", max_score=2.0, checks=[c], skipped=["x"])
    with pytest.raises(dataclasses.FrozenInstanceError):
        c.passed = False
    with pytest.raises(TypeError):
        c.metrics["max_error"] = 0.0
    with pytest.raises(AttributeError):
        r.checks.append(c)
    with pytest.raises(AttributeError):
        r.skipped.append("y")
    more = r.with_skipped(["y"])
    assert more.skipped == ("x", "y") and r.skipped == ("x",)


def test_metrics_are_kept_canonical():
    c = _check(metrics={"a": np.float32(0.5), "b": np.int64(3), "c": np.bool_(True), "d": (1, 2), "e": None,
                        "f": "inf", "g": float("nan"), "h": np.array([1.0, 2.0])})
    m = c.metrics
    assert type(m["a"]) is float and type(m["b"]) is int and m["c"] is True and m["d"] == [1, 2]
    assert m["e"] is m["g"] is math.nan  # "not measured": the one NaN, so results compare equal
    assert m["f"] == math.inf and m["h"] == [1.0, 2.0]
    with pytest.raises(TypeError):
        _check(metrics={"x": object()})


@pytest.mark.parametrize("value", [math.inf, -math.inf, math.nan, 0.0, -0.0, 1e-300, 12, True, "a sentence",
                                   [0.0, math.nan, math.inf]])
def test_round_trip_is_exact_through_strict_json(value):
    r = SubmissionResult(lab="l", max_score=1.0, time_s=value if isinstance(value, float) else 0.5,
                         checks=[_check(metrics={"v": value}, time_s=math.nan,
                                        diagnoses=[Diagnosis("m", "msg", math.inf)], images={"error": "/x.png"})],
                         errors=[Verdict("compile-error", "bad", stage="fragment", line=3)],
                         timings={"compile": math.nan}, seed=4, files={"a.frag": "00"})
    text = r.to_json(images=True)
    json.loads(text, parse_constant=lambda c: pytest.fail(f"non-standard JSON {c}"))
    back = SubmissionResult.from_json(text)
    assert back == r
    assert SubmissionResult.from_json(r.to_json()).checks[0].images == {}  # without images by default


def test_a_forged_total_in_the_json_is_not_believed():
    d = SubmissionResult(lab="l", max_score=2.0, checks=[_check(passed=False)]).to_dict()
    d["score"], d["passed"], d["checks"][0]["score"] = 2.0, True, 2.0
    back = SubmissionResult.from_dict(d)
    assert back.score == 0.0 and not back.passed


def test_strict_json_refuses_a_raw_non_finite_number():
    with pytest.raises(ValueError):
        dumps({"x": math.inf})


def test_verdicts_are_of_the_closed_set():
    from grader.model.verdicts import Fault, VerdictKind

    v = Verdict("timeout", "slow")
    assert v.id is VerdictKind.TIMEOUT and v.id == "timeout" and v.fault is Fault.STUDENT
    assert Verdict("grader-failed", "bug").fault is Fault.GRADER
    with pytest.raises(ValueError):
        Verdict("timed-out", "a misspelt id is refused where it is made")
    d = SubmissionResult.failed("l", 1.0, v).to_dict()
    assert json.loads(dumps(d))["errors"] == [{"id": "timeout", "message": "slow"}]
    d["errors"][0]["id"] = "full-marks"  # a forged kind from a worker or a file
    with pytest.raises(ValueError):
        SubmissionResult.from_dict(d)


def test_feedback_json_by_line_is_the_same_json_one_key_and_one_check_to_a_line():
    from grader.model.result import dumps_by_line

    data = {"submission": {"id": "s1", "name": "Jiří"}, "passed": False, "score": 1.5,
            "checks": [{"id": "ambient", "metrics": {"max": 0.25}}, {"id": "diffuse", "findings": []}],
            "notes": [], "errors": ["x"]}
    text = dumps_by_line(data)
    assert json.loads(text) == data
    lines = text.splitlines()
    assert lines[0] == "{" and lines[-1] == "}"
    assert lines[1] == '  "submission": {"id": "s1", "name": "Jiří"},'
    assert '    {"id": "ambient", "metrics": {"max": 0.25}},' in lines
    assert dumps_by_line({}) == "{}"
    with pytest.raises(ValueError):
        dumps_by_line({"score": float("nan")})  # strict, as dumps
