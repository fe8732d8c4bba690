"""Student faults told from grader faults, with real worker processes.

The rule (sandbox.run_with_retry): a worker that dies, or the grader's own
exception, is retried once in a fresh worker; only a death that repeats on
the same submission is the student's ``crash``; a grader exception that
repeats is ``grader-failed``; a lab that cannot be loaded is the teacher's.
"""
from __future__ import annotations

import os
import signal
import time
from pathlib import Path

import pytest

from grader.io.labs import find_lab
from grader.io.shaders import reference_sources
from grader.isolation.sandbox import WorkerProcess, make_job, outcome_to_result, run_with_retry
from grader.model.verdicts import Fault, VerdictKind, fault_of
from grader.model.request import GradingRequest

LAB = find_lab("lighting-terms")


@pytest.fixture()
def correct(tmp_path):
    folder = tmp_path / "correct"
    folder.mkdir()
    for src in reference_sources("phong"):
        (folder / src.file).write_text(src.text)
    return folder


@pytest.fixture()
def worker():
    w = WorkerProcess(memory_mb=1536)
    yield w
    w.close()


def _graded_in_full(outcome):
    result = outcome_to_result(GradingRequest.of(LAB, include_hidden=True), outcome, renderer="")
    assert not result.errors and result.score == result.max_score
    return result


@pytest.mark.slow
def test_a_worker_killed_from_outside_between_jobs_is_not_the_students_crash(worker, correct):
    """Dead and reaped: a fresh worker takes the job; dying as the job is sent: the retry does."""
    for reap in (True, False):
        worker.start()
        os.kill(worker.proc.pid, signal.SIGKILL)
        if reap:
            worker.proc.wait()
        outcome = run_with_retry(worker,
                                 make_job(GradingRequest.of(LAB, include_hidden=True, diagnose=False), correct), 120)
        result = _graded_in_full(outcome)
        assert (outcome.attempts == 2) == any(s.startswith("graded on a second attempt") for s in result.skipped)


@pytest.mark.slow
def test_a_worker_killed_from_outside_mid_job_is_regraded(worker, correct):
    worker.start()
    pid = worker.proc.pid
    # Killed while it grades: as soon as its first finished check arrives (a timer would race
    # a worker whose caches are warm), from outside, as the OOM killer or a person would.
    read = worker._read_message

    def read_then_kill(deadline):
        msg = read(deadline)
        if msg and msg.get("type") == "check" and worker.proc.pid == pid:
            os.kill(pid, signal.SIGKILL)
        return msg

    worker._read_message = read_then_kill
    outcome = run_with_retry(worker, make_job(GradingRequest.of(LAB, include_hidden=True, diagnose=True), correct), 120)
    assert outcome.attempts == 2 and "SIGKILL" in outcome.first_failure
    assert worker.proc.pid != pid
    _graded_in_full(outcome)


@pytest.mark.slow
def test_a_crash_that_repeats_on_the_same_submission_is_the_students(worker, tmp_path):
    """A fragment shader with a 200 MB local array: Mesa dies compiling or drawing it."""
    folder = tmp_path / "crasher"
    folder.mkdir()
    (folder / "phong.vert").write_bytes((LAB.root / "starter" / "phong.vert").read_bytes())
    (folder / "phong.frag").write_text(
        "#version 330 core\nout vec4 fragColour;\nuniform vec4 globalAmbient;\nvoid main()\n{\n"
        "    float big[50000000];\n"
        "    for (int i = 0; i < 50000000; ++i) big[i] = float(i) * globalAmbient.x;\n"
        "    fragColour = vec4(big[int(gl_FragCoord.x)]);\n}\n")
    outcome = run_with_retry(worker, make_job(GradingRequest.of(LAB, diagnose=False), folder), 120)
    assert outcome.attempts == 2 and outcome.result is None
    assert outcome.verdict.id == VerdictKind.CRASH and fault_of(outcome.verdict.id) is Fault.STUDENT
    assert "on both attempts" in outcome.verdict.message


@pytest.mark.slow
def test_a_grader_exception_that_repeats_is_grader_failed_not_the_students(worker, correct, tmp_path):
    """The grader cannot write its own pictures (artifacts under a regular file): its fault."""
    blocker = tmp_path / "not-a-folder"
    blocker.write_text("")
    outcome = run_with_retry(worker,
                             make_job(GradingRequest.of(LAB, diagnose=False, artifacts=blocker / "images", images=True), correct),
                             120)
    assert outcome.attempts == 2
    assert outcome.verdict.id == VerdictKind.GRADER_FAILED and fault_of(outcome.verdict.id) is Fault.GRADER
    result = outcome_to_result(GradingRequest.of(LAB, include_hidden=False), outcome, renderer="")
    assert [e.id for e in result.errors] == ["grader-failed"]


@pytest.mark.slow
def test_a_lab_that_cannot_be_loaded_is_the_teachers_fault_and_not_retried(worker, correct, tmp_path):
    lab_dir = tmp_path / "lab"
    lab_dir.mkdir()
    (lab_dir / "lab.toml").write_text('id = "broken"\nkind = "lighting"\nchecks = 3\n')
    job = {**make_job(GradingRequest.of(LAB, diagnose=False), correct), "lab": str(lab_dir)}
    t0 = time.monotonic()
    outcome = run_with_retry(worker, job, 120)
    assert outcome.attempts == 1 and outcome.verdict.id == VerdictKind.LAB_ERROR
    assert fault_of(outcome.verdict.id) is Fault.TEACHER and "lab.toml" in outcome.verdict.message
    assert time.monotonic() - t0 < 60


@pytest.mark.parametrize("kind, status, lab_at_fault", [("lab-error", "done", True), ("grader-failed", "failed", False),
                                                        ("crash", "done", False), ("too-slow", "done", False)])
def test_the_store_marks_what_is_not_the_students_fault(tmp_path, kind, status, lab_at_fault):
    """A grader failure is regraded by any next run; a lab error is kept for the lab it was graded with
    (tests/batch/test_lab_changes.py: graded again once that lab changes); the student's own are final."""
    from grader.classroom.store import Store
    from grader.model.result import SubmissionResult, Verdict

    store = Store(tmp_path / "results.sqlite")
    try:
        result = SubmissionResult.failed(LAB.id, LAB.max_score, Verdict(kind, "x"))
        stored = store.record(student="s", lab=LAB.id, files_sha256="0" * 64, result=result, include_hidden=True,
                              started_at="2026-01-01T00:00:00Z", lab_sha256="a" * 64)
        assert (stored.status, stored.lab_at_fault, stored.lab_sha256) == (status, lab_at_fault, "a" * 64)
    finally:
        store.close()
