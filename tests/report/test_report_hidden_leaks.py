"""Nothing a student reads on Gradescope or PrairieLearn gives a hidden check away before it is released."""
from __future__ import annotations

import json

import pytest

from grader.model.result import Verdict
from grader.report import wording
from grader.report.gradescope import gradescope_results
from grader.report.prairielearn import prairielearn_results
from report_samples import check, result

HIDDEN_ID, HIDDEN_SCENE = "hidden-sum", "two-lights-torus"
NAN = ("The shader writes NaN or Inf; look for normalize() of a zero-length vector. Seen in: diffuse (scene "
       "sphere-directional, 12 pixels, the first at x=3 y=4; likely cause: pow() of a negative base), "
       f"{HIDDEN_ID} (scene {HIDDEN_SCENE}, 4 pixels, the first at x=9 y=35; likely cause: a division by zero)")


def _leaky(*errors: Verdict, skipped=()):
    return result([check("diffuse", False, 2.0, scene="sphere-directional"),
                   check("ambient", True, 2.0, scene="sphere-directional"),
                   check(HIDDEN_ID, False, 3.0, hidden=True, scene=HIDDEN_SCENE, message="SECRET x=9 y=35")],
                  errors=list(errors), skipped=list(skipped))


def _visible_gradescope_text(d: dict) -> str:
    return d["output"] + "".join(t["name"] + t["output"] for t in d["tests"] if t["visibility"] == "visible")


def _assert_nothing_hidden(text: str) -> None:
    for secret in (HIDDEN_ID, HIDDEN_SCENE, "x=9 y=35", "4 pixels", "SECRET", "/3"):
        assert secret not in text, (secret, text)


LEAKS = [
    (Verdict("nan-output", NAN),),
    (Verdict("geometry-mismatch", f"The drawn shape differs; check the transform. Seen in: {HIDDEN_ID} (scene {HIDDEN_SCENE})"),),
    (Verdict("grader-failed", f"KeyError: '{HIDDEN_ID}'"),),
    (Verdict("timeout", f"the shaders took longer than 60 s (in {HIDDEN_ID})"),),
]


@pytest.mark.parametrize("errors", LEAKS, ids=["nan", "geometry-only-hidden", "grader-failed", "timeout"])
def test_gradescope_visible_text_names_no_hidden_check(errors):
    r = _leaky(*errors, skipped=[f"{HIDDEN_ID}: reused the render of sum-point", "diagnosis: not needed"])
    d = gradescope_results(r)
    _assert_nothing_hidden(_visible_gradescope_text(d))
    (hidden,) = [t for t in d["tests"] if HIDDEN_ID in t["name"]]
    assert hidden["visibility"] == "after_due_date" and "SECRET" in hidden["output"]  # all there once released
    if errors[0].id == "nan-output":
        assert "diffuse (scene sphere-directional, 12 pixels" in d["output"]  # the visible part stays
    assert "diagnosis: not needed" in d["output"]


@pytest.mark.parametrize("after_due", [True, False])
def test_gradescope_total_cannot_reveal_hidden_points(after_due):
    """Gradescope's spec: 'after_*' tests hide the total from students, 'hidden' tests do not (they must carry no points)."""
    d = gradescope_results(_leaky(Verdict("nan-output", NAN)), show_hidden_after_due=after_due)
    point_carrying_hidden = [t for t in d["tests"] if HIDDEN_ID in t["name"]]
    assert point_carrying_hidden and all(t["max_score"] > 0 for t in point_carrying_hidden)
    assert {t["visibility"] for t in point_carrying_hidden} == {"after_due_date" if after_due else "after_published"}
    assert all(t["visibility"] != "hidden" for t in d["tests"] if t["max_score"] > 0)


@pytest.mark.parametrize("errors", LEAKS, ids=["nan", "geometry-only-hidden", "grader-failed", "timeout"])
def test_prairielearn_shows_no_hidden_id_scene_pixels_or_points(errors):
    r = _leaky(*errors, skipped=[f"{HIDDEN_ID}: reused the render of sum-point"])
    d = prairielearn_results(r)
    _assert_nothing_hidden(json.dumps(d, ensure_ascii=False))
    (hidden,) = [t for t in d["tests"] if t["name"] == "hidden check"]
    assert "points" not in hidden and "max_points" not in hidden and hidden["message"] == "failed"


def test_a_verdict_only_about_hidden_checks_is_left_out_and_summary_does_not_name_it():
    v = Verdict("geometry-mismatch", f"The drawn shape differs. Seen in: {HIDDEN_ID} (scene {HIDDEN_SCENE})")
    r = result([check("ambient", True, scene="sphere-directional"),
                check(HIDDEN_ID, True, hidden=True, scene=HIDDEN_SCENE)], errors=[v])
    assert wording.public_errors(r) == []
    assert "geometry-mismatch" not in wording.summary(r, show_hidden=False)
    assert "geometry-mismatch" in wording.summary(r, show_hidden=True)


def test_a_hidden_scene_shared_with_a_visible_check_is_not_a_secret():
    r = result([check("diffuse", False, scene="sphere-directional"),
                check("hidden-x", False, hidden=True, scene="sphere-directional")],
               errors=[Verdict("nan-output", "NaN. Seen in: diffuse (scene sphere-directional, 2 pixels)")])
    assert wording.public_errors(r) == list(r.errors)


def _all_visible_passed(verdict: Verdict, hidden_message: str):
    return result([check("diffuse", True, 2.0, scene="sphere-directional"),
                   check("ambient", True, 2.0, scene="sphere-directional"),
                   check(HIDDEN_ID, False, 3.0, hidden=True, scene=HIDDEN_SCENE, message=hidden_message)],
                  errors=[verdict])


@pytest.mark.parametrize("verdict", [
    Verdict("timeout", "grading took longer than 60 s (an endless loop or a compiler hang in the shader?)"),
    Verdict("too-slow", f"the fragment shader of phong drew a sample of check {HIDDEN_ID} (scene {HIDDEN_SCENE}) "
                        "at least 40 times slower than the reference (the limit is 10x)"),
    Verdict("crash", "the grading process died (SIGSEGV: the shader crashed the driver or ran out of memory?)"),
    Verdict("nan-output", f"The shader writes NaN or Inf. Seen in: {HIDDEN_ID} (scene {HIDDEN_SCENE}, 4 pixels)"),
])
def test_a_problem_only_hidden_checks_met_is_not_even_named_while_every_visible_check_passed(verdict):
    """Issue 24, item 11: "Problems: timeout" beside 2 of 2 visible checks passed said that a hidden scene hangs."""
    r = _all_visible_passed(verdict, f"not graded: {verdict.message}")
    d = gradescope_results(r)
    visible = _visible_gradescope_text(d)
    assert verdict.id not in visible and "Problems" not in visible, visible
    (hidden,) = [t for t in d["tests"] if HIDDEN_ID in t["name"]]
    assert hidden["visibility"] == "after_due_date" and verdict.message in hidden["output"]  # there once released
    pl = prairielearn_results(r, show_hidden=False)
    assert verdict.id not in json.dumps(pl), pl


def test_a_stop_that_cost_a_visible_check_is_still_said():
    r = result([check("diffuse", True, 2.0, scene="sphere-directional"),
                check("ambient", False, 2.0, scene="sphere-directional", message="not graded: grading took longer"),
                check(HIDDEN_ID, False, 3.0, hidden=True, scene=HIDDEN_SCENE, message="not graded: grading took longer")],
               errors=[Verdict("timeout", "grading took longer than 60 s")])
    assert "Problems: timeout" in gradescope_results(r)["output"]
