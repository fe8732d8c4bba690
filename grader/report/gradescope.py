"""Gradescope's results.json (https://gradescope-autograders.readthedocs.io/en/latest/specs/).

Every check is a test with its points; hidden checks are graded but shown only
after the due date (or, with ``show_hidden_after_due=False``, once the teacher
publishes the grades); compile errors and other verdicts are failed, always
visible tests, so a broken submission never looks like an empty result.

Nothing visible gives a hidden check away before it is released: its id,
scene, pixels and points appear only in its own test. Gradescope's spec says
that while tests are ``after_due_date`` or ``after_published`` students do not
see their total score, but that ``hidden`` tests do *not* hide it (they are
meant to carry no points), so a point-carrying check is never ``hidden``:
otherwise the total minus the visible tests would reveal the hidden points.
"""
from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path
from typing import Any, Optional

from ..model.result import CheckResult, SubmissionResult, Verdict
from ..model.text import printable_tree
from . import wording
from .budget import bounded
from .i18n import _, said_note, said_of, speaking

# How Gradescope is told to show every text of the file: as the text it is.  Its other
# formats (simple_format, md, html) read markup, so a shader's `#error <script>...` or a
# file name with markup could be shown as markup; every text here is plain (control
# characters escaped, model/text.py, once more as the file is written), so "text" shows
# exactly what was written.  Test names are told "text" too (``test_name_format``,
# ``name_format``): a verdict's name carries the submission's words no more than its output.
OUTPUT_FORMAT = "text"

# Gradescope documents no size limit, but a page of a megabyte of compiler errors helps nobody and
# uploads slowly: the file is kept under PrairieLearn's limit too, with what was cut said where.
FILE_LIMIT = 1_000_000
CUT_WHY = "to keep the result under 1 MB"



def _check_output(c: CheckResult) -> str:
    lines = [said_of(c)] if c.message else []
    fig = wording.figures(c)
    if fig:
        lines.append(_("Figures: {figures}").format(figures=fig))
    lines.extend(wording.diagnosis_lines(c))
    return "\n".join(lines)


def _check_test(c: CheckResult, number: int, hidden_visibility: str) -> dict[str, Any]:
    return {
        "name": f"{c.title} ({c.id})" if c.title and c.title != c.id else c.id,
        "number": str(number),
        "score": wording.finite(c.score),
        "max_score": wording.finite(c.max_score),
        "status": "passed" if c.passed else "failed",
        "name_format": OUTPUT_FORMAT,
        "output": _check_output(c),
        "output_format": OUTPUT_FORMAT,
        "visibility": hidden_visibility if c.hidden else "visible",
    }


def _error_test(name: str, verdicts: list[Verdict], max_score: float) -> dict[str, Any]:
    return {
        "name": name,
        "name_format": OUTPUT_FORMAT,
        "score": 0.0,
        "max_score": max_score,
        "status": "failed",
        "output": "\n".join(wording.error_block(v) for v in verdicts),
        "output_format": OUTPUT_FORMAT,
        "visibility": "visible",
    }


def gradescope_results(result: SubmissionResult, *, show_hidden_after_due: bool = True,
                       lang: Optional[str] = None) -> dict[str, Any]:
    """The results.json dict, its words in ``lang`` (i18n.py; None: the language already spoken).

    The points no check accounts for (all of them when the shaders did not
    compile) go to the first error test, so the total out of is always the lab's.
    """
    if lang is not None:
        with speaking(lang):
            return gradescope_results(result, show_hidden_after_due=show_hidden_after_due)
    hidden_visibility = "after_due_date" if show_hidden_after_due else "after_published"  # never "hidden": see above
    unaccounted = max(wording.finite(result.max_score) - sum(wording.finite(c.max_score) for c in result.checks), 0.0)
    public = replace(result, errors=wording.public_errors(result))  # what visible tests may say
    tests: list[dict[str, Any]] = []
    compile_errors = wording.compile_errors(public)
    if compile_errors:
        tests.append(_error_test(_("Shaders compile"), compile_errors, unaccounted))
        unaccounted = 0.0
    for v in wording.other_errors(public):
        tests.append(_error_test(_("Problem: {id}").format(id=v.id), [v], unaccounted))
        unaccounted = 0.0
    tests.extend(_check_test(c, i, hidden_visibility) for i, c in enumerate(result.checks, start=1))

    output = [wording.summary(result, show_hidden=False)]
    output.extend(wording.error_line(v) for v in public.errors)
    skipped = wording.public_skipped(result)
    if skipped:
        output.append(_("Not checked:"))
        output.extend(f"- {said_note(result, s)}" for s in skipped)
    return {
        "score": wording.finite(result.score),
        "max_score": wording.finite(result.max_score),
        "execution_time": round(wording.finite(result.time_s), 3),
        "output": "\n".join(output),
        "output_format": OUTPUT_FORMAT,
        "test_output_format": OUTPUT_FORMAT,
        "test_name_format": OUTPUT_FORMAT,
        "extra_data": {
            "lab": result.lab,
            "renderer": result.renderer,
            "grader_version": result.grader_version,
            "seed": result.seed,
            # Gradescope has no "not graded": its 0 is flagged for the instructor, as a crash's is
            **({"grader_failed": True} if wording.not_graded_by(result) is not None else {}),
        },
        "tests": tests,
    }


def grader_failed_results(message: str, max_score: float) -> dict[str, Any]:
    """What to upload when the grader itself crashed: score 0 and a visible test that says so."""
    text = f"The grader failed, not your submission: {message}\nPlease tell your instructor."
    return {
        "score": 0.0,
        "max_score": wording.finite(max_score),
        "output": text,
        "output_format": OUTPUT_FORMAT,
        "test_output_format": OUTPUT_FORMAT,
        "test_name_format": OUTPUT_FORMAT,
        "tests": [
            {
                "name": "grader failed",
                "name_format": OUTPUT_FORMAT,
                "score": 0.0,
                "max_score": wording.finite(max_score),
                "status": "failed",
                "output": text,
                "output_format": OUTPUT_FORMAT,
                "visibility": "visible",
            }
        ],
    }


def write_gradescope(result_dict: dict[str, Any], path: str | Path = "/autograder/results/results.json") -> Path:
    """Write the dict, its text bounded to ``FILE_LIMIT`` (cut where it is cut, with a note saying so)
    and every string of it printable (model/text.py): whatever a message was built from (a
    grader failure's exception, a name), no control character or direction override is shown raw."""
    d = bounded(printable_tree(result_dict), FILE_LIMIT, CUT_WHY, measure=_written_size)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(_written(d), encoding="utf-8")
    return path


def _written(d: dict[str, Any]) -> str:
    return json.dumps(d, indent=2, ensure_ascii=False, allow_nan=False) + "\n"


def _written_size(d: dict[str, Any]) -> int:
    return len(_written(d).encode("utf-8"))


# -- the platform sink (report/sinks.py) ---------------------------------------------


def platform_results(result: SubmissionResult) -> dict[str, Any]:
    """Hidden checks shown after the due date (``after_due_date``)."""
    return gradescope_results(result, show_hidden_after_due=True)


def platform_failed(message: str, max_score: float, elapsed_s: float) -> dict[str, Any]:
    """The grader's own failure: a visible failed test, flagged in ``extra_data`` for the instructor."""
    d = grader_failed_results(message, max_score)
    d["execution_time"] = round(elapsed_s, 3)
    d.setdefault("extra_data", {})["grader_failed"] = True
    return d


def write_results(d: dict[str, Any], path: str | Path) -> Path:
    return write_gradescope(d, path)
