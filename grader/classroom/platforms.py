"""Course platforms: grading one submission inside a Gradescope or PrairieLearn container.

``grade_for_platform`` is what ``glgrade gradescope`` and ``glgrade prairielearn``
(grader/commands/platforms.py) run, each with its platform sink (report/sinks.py):
a new platform is a sink, not a copy of this.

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
import tempfile
import time
import traceback
from dataclasses import replace
from pathlib import Path
from typing import Any, Callable, Optional

from ..io import cache_files
from ..model.errors import GraderError
from ..model.request import GradingOptions, GradingRequest
from ..model.result import SubmissionResult
from ..isolation.sandbox import JobOutcome, grade_in_child, outcome_to_result

GRADESCOPE_SUBMISSION = Path("/autograder/submission")
GRADESCOPE_RESULTS = Path("/autograder/results/results.json")
PRAIRIELEARN_STUDENT = Path("/grade/student")
PRAIRIELEARN_RESULTS = Path("/grade/results/results.json")
PLATFORM_TIMEOUT_S = 120.0


def grade_submission(request: GradingRequest, submission: Path, work: Path) -> SubmissionResult:
    """Safe intake of ``submission`` into ``work``, then grading in a child process as ``request`` asks."""
    lab = request.lab
    from .unpack import explain_missing, intake, without_server_paths

    submission = Path(submission)
    cache_files.exclude(submission)  # files a student controls, however they are owned (docs/cache.md)
    cache_files.exclude(work)
    if not submission.exists():
        raise GraderError(f"{submission}: no submission there (is the path right?)")
    it = intake("submission", submission, Path(work) / "submission", lab.files)
    if not it.ok:
        return outcome_to_result(request, JobOutcome(verdict=it.verdicts[0]), renderer="")
    result = grade_in_child(request, it.folder)
    result = explain_missing(result, it.notes).with_skipped(f"unpack: {n}" for n in it.notes)
    return without_server_paths(result, [it.folder, Path(work) / "submission", submission])


def _seed(seed: Optional[int]) -> int:
    """The given seed (refused, as the grader's error, when it is not one), else a random one."""
    from ..model.seeds import seed_problem

    if seed is None:
        return secrets.randbelow(2**31)
    problem = seed_problem(seed)
    if problem:
        raise GraderError(f"the seed (--seed or GLGRADE_SEED) {problem}: fix the autograder's settings")
    return seed


_ABSOLUTE_PATH = re.compile(r"(?<![\w.~:/-])(?:/[^/\s'\"():,;]+){2,}")


def _grader_failed(exc: BaseException, tell_instructor: Callable[[str], None]) -> str:
    """The failure as the student sees it: the error without the container's paths (each shown by its
    last part).  To ``tell_instructor`` (the command writes it to stderr, which only the instructor
    sees): one line for what glgrade knows (a missing lab or folder, a GraderError), the whole
    traceback for what it does not (a bug)."""
    if isinstance(exc, GraderError):
        tell_instructor(f"glgrade: {exc}")
        return _ABSOLUTE_PATH.sub(lambda m: m.group(0).rsplit("/", 1)[-1], str(exc))
    tell_instructor("".join(traceback.format_exception(exc)).rstrip("\n"))
    return _ABSOLUTE_PATH.sub(lambda m: m.group(0).rsplit("/", 1)[-1], f"{type(exc).__name__}: {exc}")


def _write(writer, d: dict[str, Any], results: Path) -> None:
    """The results file, or a GraderError saying why it cannot be written (the platform scripts then write theirs)."""
    try:
        writer(d, results)
    except OSError as exc:
        raise GraderError(f"{results}: the results file cannot be written ({exc.strerror or exc})") from None


def grade_for_platform(platform: str, *, lab: str, options: GradingOptions, submission: Path, results: Path,
                       tell_instructor: Callable[[str], None]) -> dict[str, Any]:
    """Grade ``submission`` and write ``platform``'s results file (its platform sink, report/sinks.py);
    returns what was written.

    Any exception becomes the sink's "grader failed" result (Gradescope: a failed, visible test,
    score 0 out of the lab's points when the lab could be loaded; PrairieLearn: not gradable, so
    that it costs the student no attempt), never an empty file: the lab and the seed of ``options``
    are resolved inside, so that a lab that does not load or a bad seed is such a result too.
    """
    from ..io.labs import resolve_request
    from ..report.i18n import resolve, speaking
    from ..report.sinks import sink

    entry = sink(platform)
    if entry.kind != "platform":
        raise ValueError(f"sink {platform!r} is not a platform's")
    writer = entry.load()
    t0 = time.monotonic()
    max_score = 0.0
    try:
        request = resolve_request(lab, options)
        spec = request.lab
        max_score = request.max_score
        with tempfile.TemporaryDirectory(prefix="glgrade-") as work:
            images = Path(work) / "images" if entry.needs_images else None
            request = replace(request, seed=_seed(request.seed), images=images is not None, artifacts=images)
            result = grade_submission(request, submission, Path(work))
            # The lab's language ([feedback] language), never the autograder image's locale;
            # reads the pictures before the folder goes.
            with speaking(resolve(None, spec.feedback_language, {})):
                d = writer.platform_results(result)
    except Exception as exc:  # never an empty result: the student sees that the grader failed
        d = writer.platform_failed(_grader_failed(exc, tell_instructor), max_score, time.monotonic() - t0)
    _write(writer.write_results, d, results)
    return d
