"""Running a grading job in a child process with a wall-clock and a memory limit.

A student shader can hang the compiler (a macro bomb), loop forever on the
GPU or crash the driver.  The child (worker.py) streams each check as it
finishes, so when it has to be killed the checks it finished are kept and
the rest are marked with the verdict (``timeout`` or ``crash``).

Nothing a submission controls may reach the worker's interpreter: the
folder glgrade runs from may be the student's (``cd student && glgrade
check lab .``), and ``python -m`` would put it first on the import path, so
that a ``grader/`` package or a ``json.py`` there would run inside the
grader and could forge its marks.  The worker therefore starts isolated
(``python -I``: no current folder, no user site, no ``PYTHON*`` variables),
with this very ``grader`` package's parent folder put on the path by hand
(derived from the running package, so a checkout grades with its own code),
in a private, empty working folder, with an environment scrubbed of
``PYTHON*`` variables and its own Mesa shader cache setting.
"""
from __future__ import annotations

import json
import os
import selectors
import shutil
import signal
import subprocess
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Optional

# WORKER_ENV, worker_command and worker_environment are spawn.py's, named here as before.
from .spawn import (DEFAULT_MEMORY_MB, WORKER_ENV, kill_process, start_worker, take_early,  # noqa: F401
                    worker_command, worker_environment)
from ..io import cache_files
from ..model.message import say
from ..model.errors import GLUnavailableError, GraderError, SubmissionError
from ..model.lab import LabSpec
from ..model.request import DEFAULT_TIMEOUT_S, GradingRequest, WorkerLimits
from ..model.result import CheckResult, SubmissionResult, Verdict, check_from_dict
from ..model.verdicts import VerdictKind

STARTUP_TIMEOUT_S = 60.0


@dataclass
class JobOutcome:
    result: Optional[SubmissionResult] = None
    checks: list[CheckResult] = field(default_factory=list)
    # The checks as the worker streamed them, still JSON: read only when the job ends without
    # its result (finished_checks), since a result carries every check again (decoding each
    # streamed one as it came was 288 decodes a class of 32 never used).
    streamed: list[dict] = field(default_factory=list)
    verdict: Optional[Verdict] = None  # what ended the job early (a RUN-phase kind)
    submission_error: Optional[str] = None
    attempts: int = 1
    first_failure: Optional[str] = None  # what ended the first attempt, when a second was made
    first_failure_text: object = None  # the same as a message (model/message.py), where it is one

    def finished_checks(self) -> list[CheckResult]:
        """The checks that finished before the job ended."""
        return self.checks + [check_from_dict(d) for d in self.streamed]

    @property
    def retryable(self) -> bool:
        """The worker died or the grader's own code failed: maybe not this submission's doing."""
        return self.verdict is not None and self.verdict.id in (VerdictKind.CRASH, VerdictKind.GRADER_FAILED)


def run_with_retry(worker: "WorkerProcess", job: dict, timeout: float, control: bool = True) -> JobOutcome:
    """``worker.run(job)``, once more in a fresh worker when the first attempt crashed or
    the grader failed.  The rule (docs/threat-model.md):

    * a worker that died (a signal, an exit) may have been killed from outside (the OOM
      killer, a person) or by the shader; only a death that repeats on a fresh worker is
      the student's ``crash``;
    * the grader's own exception (a bug, a MemoryError) is the grader's fault: retried,
      and ``grader-failed`` when it fails again;
    * whatever the second attempt gives is the outcome (a result, too-slow, a timeout);
      a timeout is not retried (it would double the cost and the limit is the verdict);
    * a ``crash`` or ``timeout`` is the student's only when the lab's own reference solution
      grades under the same limits (``control``; ``control_run``), and in no more than
      CLOSE_TO_LIMIT of the timeout: a memory limit too low for the grader itself, or a
      timeout too short for a cold start, fails the reference too or leaves it too close to
      tell, and is then ``grader-failed`` (graded again by the next run).
    """
    first = worker.run(job, timeout)
    outcome = first
    if first.retryable:
        worker.kill()  # a fresh process, memory and driver state for the second attempt
        outcome = worker.run(job, timeout)
        outcome.attempts, outcome.first_failure = 2, first.verdict.message
        outcome.first_failure_text = first.verdict.text
    if control and outcome.verdict is not None and outcome.verdict.id in _LIMIT_VERDICTS:
        reference = control_run(worker, job, timeout)
        if reference.too_close(timeout):
            outcome.verdict = Verdict(VerdictKind.GRADER_FAILED, say(
                "the lab's own reference solution needed {took:.1f} s of the {allowed:g} s allowed under these "
                "limits ({limits}): too close to the limit to tell a slow shader from a busy machine, so this is not "
                "counted as this submission's doing: raise --timeout (this submission's attempt ended with "
                "{verdict})", took=reference.took, allowed=float(timeout), limits=_limits(worker, timeout),
                verdict=outcome.verdict.id.value))
            return outcome
        if reference.failure is not None:
            outcome.verdict = Verdict(VerdictKind.GRADER_FAILED, say(
                "the lab's own reference solution fails in the same way ({failure}) under these limits ({limits}), "
                "so they are too tight for the grader itself, not this submission's doing: raise --memory or "
                "--timeout (this submission's attempt ended with {verdict} too)", failure=reference.failure,
                limits=_limits(worker, timeout), verdict=outcome.verdict.id.value))
            return outcome
    if outcome.attempts == 2 and outcome.verdict is not None and outcome.verdict.id == VerdictKind.CRASH == first.verdict.id:
        outcome.verdict = Verdict(VerdictKind.CRASH, say(
            "{crash}, on both attempts in fresh grading processes, so it is this submission's doing",
            crash=outcome.verdict.text or outcome.verdict.message))
    return outcome


# What a limit too tight for the grader itself looks like: the worker dies, hangs (OpenBLAS
# spins when it cannot start its threads) or raises MemoryError in glgrade's own code.
_LIMIT_VERDICTS = (VerdictKind.CRASH, VerdictKind.TIMEOUT, VerdictKind.GRADER_FAILED)


def _limits(worker: "WorkerProcess", timeout: float) -> str:
    return WorkerLimits(timeout=timeout, memory_mb=worker.memory_mb).describe()


# A reference that grades but needs more than this share of the timeout leaves the limit too
# close to tell: under a load of 5 on two cores a correct submission took over 2 s where the
# reference, graded just after, took just under, and the timeout was blamed on the student.
CLOSE_TO_LIMIT = 0.5


@dataclass(frozen=True)
class ReferenceRun:
    """How the lab's reference solution fared, graded as a job was: ``failure``, what stopped it
    (the verdict's id under the limits, or why its worker did not start; None: it graded);
    ``took``, the seconds from the job sent to its end (None: it was not run)."""

    failure: Optional[str] = None
    took: Optional[float] = None

    @classmethod
    def of(cls, verdict: Optional[Verdict], took: float) -> "ReferenceRun":
        """The run that ended with ``verdict`` (None: it graded) after ``took`` seconds."""
        if verdict is not None and verdict.id in _LIMIT_VERDICTS:
            return cls(verdict.id.value, took)  # its message would speak of "the shader": the reference's
        return cls(None, took)

    def too_close(self, timeout: float) -> bool:
        """It graded, but in more than CLOSE_TO_LIMIT of ``timeout``."""
        return self.failure is None and self.took is not None and self.took > CLOSE_TO_LIMIT * timeout


# (lab, profile, limits, options, cache) -> how the reference fared under them
_control_runs: dict[tuple, ReferenceRun] = {}


def control_run(worker: "WorkerProcess", job: dict, timeout: float) -> ReferenceRun:
    """The lab's reference solution, written as a student would submit it, graded like ``job``
    (same lab and profile, memory limit, timeout, hidden checks, seed, environment) in a fresh
    worker.  Asked once per process for the same limits: a batch under a limit too low learns
    it from its first failing student."""
    key = (job.get("lab"), job.get("interface"), worker.memory_mb, timeout, bool(job.get("include_hidden")),
           job.get("seed"), tuple(sorted((worker.env or os.environ).items())))
    if key not in _control_runs:
        _control_runs[key] = _grade_reference(worker, job, timeout)
    return _control_runs[key]


def _grade_reference(worker: "WorkerProcess", job: dict, timeout: float) -> ReferenceRun:
    import tempfile

    from ..grading.reference_submission import write_submission
    from ..io.labs import load_lab

    with tempfile.TemporaryDirectory(prefix="glgrade-reference-") as tmp:
        try:
            folder = write_submission(load_lab(job["lab"]), Path(tmp) / "reference")
        except Exception:  # noqa: BLE001 - no reference to try (a lab error is said elsewhere): no evidence
            return ReferenceRun()
        control = WorkerProcess(memory_mb=worker.memory_mb, env=worker.env)
        try:
            control.start()  # the timeout counts from the job sent, not from the worker's start
            t0 = time.monotonic()
            outcome = control.run({**job, "job": "reference", "folder": str(folder), "artifacts": None,
                                   "diagnose": False}, timeout)
            took = time.monotonic() - t0
        except GraderError as exc:  # the worker did not even start under these limits
            return ReferenceRun(str(exc).splitlines()[0])
        finally:
            control.close()
    return ReferenceRun.of(outcome.verdict, took)


class WorkerProcess:
    """One warm worker; restarted automatically after a timeout or crash."""

    def __init__(self, memory_mb: int = DEFAULT_MEMORY_MB, env: Optional[dict] = None):
        self.memory_mb = memory_mb
        self.env = env
        self.proc: Optional[subprocess.Popen] = None
        self.renderer = ""
        self._buf = b""
        self._stderr = None
        self._private: Optional[Path] = None  # the worker's working folder, cache and TMPDIR
        self._ready = False
        self._idle = False  # ready, and every job sent has been answered

    # -- process management --------------------------------------------------
    def spawn(self) -> None:
        """Start the child without waiting for it: its imports and GL context then overlap
        the caller's own work (``start`` waits for it to be ready)."""
        if self.proc is not None:  # never two workers behind one handle
            self.kill()
        if self._stderr is not None:  # a restart: the last worker's log is no longer needed
            self._stderr.close()
        self._remove_private()
        started = take_early(self.memory_mb, self.env) or start_worker(self.memory_mb, self.env)
        self.proc, self._private, self._stderr = started.proc, started.private, started.stderr
        self._buf = b""
        self._ready = self._idle = False

    def start(self) -> str:
        """The renderer's name once the child is ready (spawning it first unless ``spawn`` did)."""
        if not (self.alive() and not self._ready):  # not spawned and waiting: (re)start it
            self.kill()
            self.spawn()
        msg = self._read_message(time.monotonic() + STARTUP_TIMEOUT_S)
        if msg is None or msg.get("type") != "ready":
            detail = msg.get("message") if msg else self._stderr_tail() or "no answer"
            self.kill()
            if self.memory_mb and self._starts_without_limit():
                # EGL fails as if it were missing when the address-space limit refuses it memory.
                raise GraderError(f"the grading worker cannot start under a memory limit of {self.memory_mb} MB "
                                  f"({detail.splitlines()[0] if detail else 'no answer'}), but starts without one: "
                                  "the limit is too low for the grader itself; raise --memory")
            if msg and msg.get("type") == "fatal":
                raise GLUnavailableError(detail)
            raise GraderError(f"the grading worker did not start: {detail}")
        self.renderer = msg["renderer"]
        self._ready = self._idle = True
        return self.renderer

    def _starts_without_limit(self) -> bool:
        """Whether a worker like this one, but without the memory limit, gets ready."""
        probe = WorkerProcess(memory_mb=0, env=self.env)
        try:
            probe.start()
            return True
        except GraderError:
            return False
        finally:
            probe.close()

    def alive(self) -> bool:
        return self.proc is not None and self.proc.poll() is None

    def kill(self) -> None:
        if self.proc is not None:
            kill_process(self.proc)
        self.proc = None

    def close(self) -> None:
        """Stop the worker.  One waiting for its next job holds nothing that is not already
        written (its results are sent; the disk cache is written by atomic renames; Mesa's
        shader cache is off), so it is killed, not waited for: its interpreter and GL
        teardown were 30-70 ms of every ``glgrade check``.  One still starting is asked to
        leave first (closing its stdin), so that it is never killed inside a write."""
        if self.alive() and not self._idle:
            try:
                self.proc.stdin.close()
                self.proc.wait(timeout=5)
            except (OSError, subprocess.TimeoutExpired):
                pass
        self.kill()
        if self._stderr is not None:
            self._stderr.close()
            self._stderr = None
        self._remove_private()

    def _remove_private(self) -> None:
        if self._private is not None:
            shutil.rmtree(self._private, ignore_errors=True)
            self._private = None

    def _stderr_tail(self, n: int = 2000) -> str:
        if self._stderr is None:
            return ""
        self._stderr.seek(0, os.SEEK_END)
        size = self._stderr.tell()
        self._stderr.seek(max(0, size - n))
        return self._stderr.read().decode("utf-8", "replace").strip()

    # -- protocol --------------------------------------------------------------
    def _read_message(self, deadline: float):
        """The next JSON line, or None on EOF or when the deadline passes."""
        fd = self.proc.stdout.fileno()
        sel = selectors.DefaultSelector()
        sel.register(fd, selectors.EVENT_READ)
        try:
            while b"\n" not in self._buf:
                left = deadline - time.monotonic()
                if left <= 0 or not sel.select(timeout=left):
                    return None
                chunk = os.read(fd, 1 << 16)
                if not chunk:
                    return None
                self._buf += chunk
        finally:
            sel.close()
        line, self._buf = self._buf.split(b"\n", 1)
        return json.loads(line)

    def run(self, job: dict, timeout: float) -> JobOutcome:
        if not self.alive() or not self._ready:
            self.start()
        outcome = JobOutcome()
        start = time.monotonic()
        self._idle = False
        try:
            self.proc.stdin.write((json.dumps(job) + "\n").encode())
            self.proc.stdin.flush()
        except (BrokenPipeError, OSError):
            self.kill()
            outcome.verdict = Verdict(VerdictKind.CRASH, say("the grading process died before the job started"))
            return outcome
        deadline = start + timeout
        while True:
            msg = self._read_message(deadline)
            if msg is None:
                timed_out = time.monotonic() >= deadline
                exit_code = None
                if not timed_out:  # end of stream: the process is dying, wait for its status
                    try:
                        exit_code = self.proc.wait(timeout=10)
                    except subprocess.TimeoutExpired:
                        pass
                self.kill()
                if timed_out:
                    outcome.verdict = Verdict(VerdictKind.TIMEOUT, say(
                        "grading took longer than {timeout:g} s (an endless loop or a compiler hang in the shader?)",
                        timeout=timeout))
                else:
                    outcome.verdict = Verdict(VerdictKind.CRASH, _crash_message(exit_code))
                return outcome
            kind = msg.get("type")
            if kind == "check":
                outcome.streamed.append(msg["check"])
            elif kind == "result":
                outcome.result = SubmissionResult.from_dict(msg["result"])
                self._idle = True
                return outcome
            elif kind == "error":
                self._idle = True
                if msg.get("kind") == "submission":
                    outcome.submission_error = msg["message"]
                elif msg.get("kind") == "lab":
                    outcome.verdict = Verdict(VerdictKind.LAB_ERROR, msg["message"])
                else:
                    outcome.verdict = Verdict(VerdictKind.GRADER_FAILED, msg["message"])
                return outcome


def _crash_message(code):
    if code is not None and code < 0:
        try:
            name = signal.Signals(-code).name
        except ValueError:
            name = f"signal {-code}"
        if -code == signal.SIGKILL:  # glgrade sends it only on a timeout, which is not this path
            return say("the grading process was killed (SIGKILL: it ran out of memory, or was killed from outside)")
        return say("the grading process died ({signal}: the shader crashed the driver or ran out of memory?)",
                   signal=name)
    return say("the grading process exited unexpectedly (exit code {code})", code=code)


def make_job(request: GradingRequest, folder: Path, job: str = "1") -> dict:
    """The worker's job message for grading ``folder`` as ``request`` asks (``request_of_job`` reads
    it back); every path absolute, since the worker runs in its own folder."""
    message = {"job": str(job), "lab": str(Path(request.lab.root).resolve()), "folder": str(Path(folder).resolve()),
               "include_hidden": request.include_hidden, "seed": request.seed,
               "artifacts": None if request.artifacts is None else str(Path(request.artifacts).resolve()),
               "diagnose": request.diagnose, "passed_images": request.passed_images,
               "repair_budget": request.repair_budget, "show_edits": request.show_edits}
    if request.lab.interface_ref:  # an --interface override: the worker reloads the lab from its file
        message["interface"] = request.lab.interface_ref
    return message


def request_of_job(message: dict, lab: LabSpec) -> GradingRequest:
    """The request a job message carries, with ``lab``: the message's lab as the worker loaded it
    (through the message's interface profile)."""
    artifacts = message.get("artifacts")
    return GradingRequest.of(lab, interface=message.get("interface"),
                             include_hidden=bool(message.get("include_hidden")), seed=message.get("seed"),
                             artifacts=None if artifacts is None else Path(artifacts),
                             images=artifacts is not None, diagnose=bool(message.get("diagnose", True)),
                             passed_images=bool(message.get("passed_images", True)),
                             repair_budget=message.get("repair_budget"),
                             show_edits=bool(message.get("show_edits", False)))


def outcome_to_result(request: GradingRequest, outcome: JobOutcome, *, renderer: str,
                      elapsed: float = 0.0) -> SubmissionResult:
    """A complete result even when the worker died: finished checks kept, the rest failed."""
    lab = request.lab
    if outcome.submission_error is not None:
        raise SubmissionError(outcome.submission_error)
    retried = ([say("graded on a second attempt: the first ended with {failure}",
                    failure=outcome.first_failure_text or outcome.first_failure)]
               if outcome.attempts > 1 else [])
    if outcome.result is not None:
        if retried:
            return outcome.result.with_skipped(retried)
        return outcome.result
    from .. import __version__

    checks = request.checks
    done = {c.id: c for c in outcome.finished_checks()}
    verdict = outcome.verdict or Verdict(VerdictKind.CRASH, "no result")
    results = [done.get(spec.id) or CheckResult.of(spec, passed=False, message=say("not graded: {why}", why=verdict.text or verdict.message))
               for spec in checks]
    return SubmissionResult(
        lab=lab.id, max_score=float(sum(c.points for c in checks)), checks=results, errors=[verdict],
        time_s=elapsed, renderer=renderer, grader_version=__version__, seed=request.seed, skipped=retried,
    )


def grade_in_child(request: GradingRequest, folder: Path) -> SubmissionResult:
    """Grade one submission in a fresh child process (what ``glgrade check`` does), under the
    request's limits."""
    worker = WorkerProcess(memory_mb=request.limits.memory_mb)
    return grade_with_worker(worker, request, folder)


def grade_with_worker(worker: WorkerProcess, request: GradingRequest, folder: Path) -> SubmissionResult:
    """``grade_in_child`` with a worker the caller made (and may have spawned early); closes it.
    The request's timeout holds; its memory limit is the worker's."""
    t0 = time.monotonic()
    cache_files.exclude(folder)  # the student's files: a cache among them is not used (docs/cache.md)
    try:
        worker.start()
        outcome = run_with_retry(worker, make_job(request, folder), request.limits.timeout)
        return outcome_to_result(request, outcome, renderer=worker.renderer, elapsed=time.monotonic() - t0)
    finally:
        worker.close()
