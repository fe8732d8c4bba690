"""``glgrade gradescope`` and ``glgrade prairielearn``: the options, wired to classroom/platforms.py.

Both always write a results file and exit 0 once it is written, the
grader's own failure included (the file then says so to the student, and
stderr, which only the instructor sees, has one line for a missing lab or
folder, a traceback for a bug): PrairieLearn discards results.json when the
entrypoint exits non-zero, so any other status would hide the written result
from the student (docs/platforms.md, "Exit codes").  A results file that
cannot be written at all is exit 2, with the error on stderr (the platform
scripts then write a "grader failed" result of their own).  The grading
itself, the safe intake and the "grader failed" results are
grader.classroom.platforms'.
"""
from __future__ import annotations

from pathlib import Path

import click

from ..classroom.platforms import (GRADESCOPE_RESULTS, GRADESCOPE_SUBMISSION, PLATFORM_TIMEOUT_S,
                                   PRAIRIELEARN_RESULTS, PRAIRIELEARN_STUDENT, grade_for_platform)
from . import options
from .cache import untrusted_cache_note
from .options import grading_options


def _tell_instructor(text: str) -> None:
    """stderr: the platform shows it to the instructor only (the student reads the results file)."""
    click.echo(text, err=True)


def _grading_options(*, seed_note: str, hidden_note: str):
    """The limits, seed and hidden-check options both platform commands take (options.py's one
    decorator: the callback gets one GradingOptions)."""
    # A bad seed is the grader's configuration (often GLGRADE_SEED in the platform's settings):
    # classroom/platforms.py refuses it in the results file, which the platform shows.
    return grading_options(
        options.timeout(PLATFORM_TIMEOUT_S, "wall-clock limit for grading, seconds"),
        options.memory("address-space limit of the grading process, MB (0: none)"),
        options.seed(f"seed of the hidden checks' variations (default: random{seed_note})", type=int,
                     envvar="GLGRADE_SEED"),
        options.hidden(True, f"grade the hidden checks ({hidden_note})"),
        options.interface())


def _platform_command(platform: str, title: str, *, files_option: str, files: Path, results: Path, seed_note: str,
                      hidden_note: str, doc: str, said):
    """One platform's command: the same arguments and options for every platform, its own defaults,
    then classroom/platforms.py's grade_for_platform with the platform's sink; ``said`` turns what
    was written into the line the command prints."""

    @click.command(platform, help=doc)
    @click.argument("lab")
    @click.option(f"--{files_option}", "submission", type=click.Path(path_type=Path), default=files,
                  show_default=True, help="the student's files")
    @click.option("--results", type=click.Path(dir_okay=False, path_type=Path), default=results,
                  show_default=True, help=f"where {title} reads the result")
    @_grading_options(seed_note=seed_note, hidden_note=hidden_note)
    def command(lab, submission, results, options) -> None:
        untrusted_cache_note(submission)  # the student's files: a cache among them is never read
        d = grade_for_platform(platform, lab=lab, options=options, submission=submission, results=results,
                               tell_instructor=_tell_instructor)
        click.echo(f"{results}: {said(d)}")

    return command


def _gradescope_said(d: dict) -> str:
    failed = " (the grader failed: the result says so)" if d.get("extra_data", {}).get("grader_failed") else ""
    return f"{d.get('score', 0):g}/{d.get('max_score', 0):g}{failed}"


def _prairielearn_said(d: dict) -> str:
    failed = any(str(e).startswith("grader failed") for e in d.get("format_errors", []))
    return (f"gradable={str(d.get('gradable', True)).lower()} score={d.get('score', 0):.3f}"
            + (" (the grader failed: the result says so)" if failed else ""))


gradescope_command = _platform_command(
    "gradescope", "Gradescope", files_option="submission", files=GRADESCOPE_SUBMISSION, results=GRADESCOPE_RESULTS,
    seed_note=", recorded in extra_data", hidden_note="shown after the due date", said=_gradescope_said,
    doc="Grade a Gradescope submission and write its results.json (exit 0 once written, the grader's failure "
        "included).")
prairielearn_command = _platform_command(
    "prairielearn", "PrairieLearn", files_option="student", files=PRAIRIELEARN_STUDENT, results=PRAIRIELEARN_RESULTS,
    seed_note="", hidden_note="they count; students see only passed/failed", said=_prairielearn_said,
    doc="Grade a PrairieLearn external-grader job and write its results.json (exit 0 once written, the grader's "
        "failure included: PrairieLearn reads the file only after exit 0).")
