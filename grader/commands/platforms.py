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
                                   PRAIRIELEARN_RESULTS, PRAIRIELEARN_STUDENT, gradescope_main, prairielearn_main)
from ..isolation.sandbox import DEFAULT_MEMORY_MB
from .cache import untrusted_cache_note
from .options import MEMORY, SECONDS


def _grading_options(*, seed_note: str, hidden_note: str):
    """The limits, seed and hidden-check options both platform commands take."""

    def apply(command):
        for option in reversed((
            click.option("--timeout", type=SECONDS, default=PLATFORM_TIMEOUT_S,
                         show_default=True, help="wall-clock limit for grading, seconds"),
            click.option("--memory", "memory_mb", type=MEMORY, default=DEFAULT_MEMORY_MB,
                         show_default=True, help="address-space limit of the grading process, MB (0: none)"),
            # A bad seed is the grader's configuration (often GLGRADE_SEED in the platform's settings):
            # classroom/platforms.py refuses it in the results file, which the platform shows.
            click.option("--seed", type=int, default=None, envvar="GLGRADE_SEED", show_envvar=True,
                         help=f"seed of the hidden checks' variations (default: random{seed_note})"),
            click.option("--hidden/--no-hidden", default=True, show_default=True,
                         help=f"grade the hidden checks ({hidden_note})"),
            click.option("--interface", "interface", metavar="NAME|FILE", default=None,
                         help="the interface profile the shaders are written to (default: the lab's; "
                              "see glgrade interface)"),
        )):
            command = option(command)
        return command

    return apply


@click.command("gradescope")
@click.argument("lab")
@click.option("--submission", type=click.Path(path_type=Path), default=GRADESCOPE_SUBMISSION, show_default=True,
              help="the student's files")
@click.option("--results", type=click.Path(dir_okay=False, path_type=Path), default=GRADESCOPE_RESULTS,
              show_default=True, help="where Gradescope reads the result")
@_grading_options(seed_note=", recorded in extra_data", hidden_note="shown after the due date")
def gradescope_command(lab, submission, results, timeout, memory_mb, seed, hidden, interface) -> None:
    """Grade a Gradescope submission and write its results.json (exit 0 once written, the grader's failure included)."""
    untrusted_cache_note(submission)
    d = gradescope_main(lab=lab, submission=submission, results=results, timeout=timeout, memory_mb=memory_mb,
                        seed=seed, hidden=hidden, interface=interface)
    failed = " (the grader failed: the result says so)" if d.get("extra_data", {}).get("grader_failed") else ""
    click.echo(f"{results}: {d.get('score', 0):g}/{d.get('max_score', 0):g}{failed}")


@click.command("prairielearn")
@click.argument("lab")
@click.option("--student", type=click.Path(path_type=Path), default=PRAIRIELEARN_STUDENT, show_default=True,
              help="the student's files")
@click.option("--results", type=click.Path(dir_okay=False, path_type=Path), default=PRAIRIELEARN_RESULTS,
              show_default=True, help="where PrairieLearn reads the result")
@_grading_options(seed_note="", hidden_note="they count; students see only passed/failed")
def prairielearn_command(lab, student, results, timeout, memory_mb, seed, hidden, interface) -> None:
    """Grade a PrairieLearn external-grader job and write its results.json (exit 0 once written, the grader's
    failure included: PrairieLearn reads the file only after exit 0)."""
    untrusted_cache_note(student)
    d = prairielearn_main(lab=lab, student=student, results=results, timeout=timeout, memory_mb=memory_mb,
                          seed=seed, hidden=hidden, interface=interface)
    failed = any(str(e).startswith("grader failed") for e in d.get("format_errors", []))
    click.echo(f"{results}: gradable={str(d.get('gradable', True)).lower()} score={d.get('score', 0):.3f}"
               + (" (the grader failed: the result says so)" if failed else ""))
