"""Course platforms: grading one submission inside a Gradescope or PrairieLearn container.

``gradescope_main`` and ``prairielearn_main`` are what ``glgrade gradescope`` and
``glgrade prairielearn`` (grader/commands/platforms.py) run.

Both read the student's files the way the batch does (unpack.py: a safe copy,
the lab's files found even one folder down, a zip unpacked), grade them in a
time-limited child process with the hidden checks included, and always write
a results file: whatever goes wrong inside glgrade becomes a visible
"grader failed" result (Gradescope) or an ungradable one (PrairieLearn), never
an empty file.  They exit 0 whenever the file was written, the student's
checks failing or the grader failing: PrairieLearn reads results.json only
when the entrypoint exits 0 (any other status shows the student a generic
grading failure instead of the file), and Gradescope documents the file alone
(docs/platforms.md, "Exit codes").

``--interface NAME|FILE`` replaces the lab's interface profile, as it does for
``check`` and ``batch``.

The seed of the hidden variations is ``--seed``, else ``$GLGRADE_SEED``, else
a random one; it is recorded in the result (Gradescope: ``extra_data.seed``).
"""
from __future__ import annotations

import re
import secrets
import sys
import tempfile
import time
import traceback
from pathlib import Path
from typing import Any, Optional

from ..model.errors import GraderError
from ..model.lab import LabSpec
from ..model.result import SubmissionResult
from ..isolation.sandbox import DEFAULT_MEMORY_MB, JobOutcome, grade_in_child, outcome_to_result

GRADESCOPE_SUBMISSION = Path("/autograder/submission")
GRADESCOPE_RESULTS = Path("/autograder/results/results.json")
PRAIRIELEARN_STUDENT = Path("/grade/student")
PRAIRIELEARN_RESULTS = Path("/grade/results/results.json")
PLATFORM_TIMEOUT_S = 120.0


def grade_submission(lab: LabSpec, submission: Path, work: Path, *, timeout: float, memory_mb: int = DEFAULT_MEMORY_MB,
                     include_hidden: bool = True, seed: Optional[int] = None,
                     artifacts: Optional[Path] = None) -> SubmissionResult:
    """Safe intake of ``submission`` into ``work``, then grading in a child process."""
    from .unpack import intake, without_server_paths

    submission = Path(submission)
    if not submission.exists():
        raise GraderError(f"{submission}: no submission there (is the path right?)")
    it = intake("submission", submission, Path(work) / "submission", lab.files)
    if not it.ok:
        return outcome_to_result(lab, JobOutcome(verdict=it.verdicts[0]), include_hidden=include_hidden,
                                 renderer="", seed=seed)
    result = grade_in_child(lab, it.folder, timeout=timeout, memory_mb=memory_mb, include_hidden=include_hidden,
                            seed=seed, artifacts=artifacts)
    result = result.with_skipped(f"unpack: {n}" for n in it.notes)
    return without_server_paths(result, [it.folder, Path(work) / "submission", submission])


def _seed(seed: Optional[int]) -> int:
    return int(seed) if seed is not None else secrets.randbelow(2**31)


_ABSOLUTE_PATH = re.compile(r"(?<![\w.~:/-])(?:/[^/\s'\"():,;]+){2,}")


def _grader_failed(exc: BaseException) -> str:
    """The failure as the student sees it: the error without the container's paths (each shown by its
    last part).  On stderr, which only the instructor sees: one line for what glgrade knows (a
    missing lab or folder, a GraderError), the whole traceback for what it does not (a bug)."""
    if isinstance(exc, GraderError):
        print(f"glgrade: {exc}", file=sys.stderr)
        return _ABSOLUTE_PATH.sub(lambda m: m.group(0).rsplit("/", 1)[-1], str(exc))
    traceback.print_exc(file=sys.stderr)
    return _ABSOLUTE_PATH.sub(lambda m: m.group(0).rsplit("/", 1)[-1], f"{type(exc).__name__}: {exc}")


def _write(writer, d: dict[str, Any], results: Path) -> None:
    """The results file, or a GraderError saying why it cannot be written (the platform scripts then write theirs)."""
    try:
        writer(d, results)
    except OSError as exc:
        raise GraderError(f"{results}: the results file cannot be written ({exc.strerror or exc})") from None


# -- Gradescope -------------------------------------------------------------------


def _find_lab(lab: str, interface: Optional[str]) -> LabSpec:
    from ..io.labs import find_lab
    from ..io.profiles import with_interface

    return with_interface(find_lab(lab), interface)


def gradescope_main(*, lab: str, submission: Path = GRADESCOPE_SUBMISSION, results: Path = GRADESCOPE_RESULTS,
                    timeout: float = PLATFORM_TIMEOUT_S, memory_mb: int = DEFAULT_MEMORY_MB,
                    seed: Optional[int] = None, hidden: bool = True, interface: Optional[str] = None) -> dict[str, Any]:
    """Grade ``submission`` and write Gradescope's results.json; returns what was written.

    Hidden checks are graded with visibility ``after_due_date``.  Any
    exception becomes a failed, visible "grader failed" test (score 0 out of
    the lab's points when the lab could be loaded).
    """
    from ..report.gradescope import grader_failed_results, gradescope_results, write_gradescope
    from ..report.i18n import resolve

    t0 = time.monotonic()
    max_score = 0.0
    try:
        spec = _find_lab(lab, interface)
        max_score = spec.max_score if hidden else sum(c.points for c in spec.visible_checks())
        with tempfile.TemporaryDirectory(prefix="glgrade-") as work:
            result = grade_submission(spec, submission, Path(work), timeout=timeout, memory_mb=memory_mb,
                                      include_hidden=hidden, seed=_seed(seed))
        # The lab's language ([feedback] language), never the autograder image's locale.
        d = gradescope_results(result, show_hidden_after_due=True, lang=resolve(None, spec.feedback_language, {}))
    except Exception as exc:  # never an empty result: the student sees that the grader failed
        d = grader_failed_results(_grader_failed(exc), max_score)
        d["execution_time"] = round(time.monotonic() - t0, 3)
        d.setdefault("extra_data", {})["grader_failed"] = True
    _write(write_gradescope, d, results)
    return d


# -- PrairieLearn -----------------------------------------------------------------


def prairielearn_main(*, lab: str, student: Path = PRAIRIELEARN_STUDENT, results: Path = PRAIRIELEARN_RESULTS,
                      timeout: float = PLATFORM_TIMEOUT_S, memory_mb: int = DEFAULT_MEMORY_MB,
                      seed: Optional[int] = None, hidden: bool = True,
                      interface: Optional[str] = None) -> dict[str, Any]:
    """Grade ``student`` and write PrairieLearn's results.json; returns what was written.

    A compile error is ``gradable: false`` with ``format_errors`` (the sink's
    rule); a grader failure is ``gradable: false`` too, so that it costs the
    student no attempt, with a message saying the grader failed.
    """
    from ..report.i18n import resolve
    from ..report.prairielearn import prairielearn_results, write_prairielearn

    try:
        spec = _find_lab(lab, interface)
        with tempfile.TemporaryDirectory(prefix="glgrade-") as work:
            result = grade_submission(spec, student, Path(work), timeout=timeout, memory_mb=memory_mb,
                                      include_hidden=hidden, seed=_seed(seed), artifacts=Path(work) / "images")
            # reads the pictures before the folder goes; in the lab's language, not the image's locale
            d = prairielearn_results(result, lang=resolve(None, spec.feedback_language, {}))
    except Exception as exc:
        message = _grader_failed(exc)
        d = {
            "gradable": False,
            "score": 0.0,
            "message": "The grader failed, not your submission; this attempt does not count. Please tell your instructor.",
            "output": message,
            "format_errors": [f"grader failed: {message}"],
            "tests": [],
            "images": [],
        }
    _write(write_prairielearn, d, results)
    return d
