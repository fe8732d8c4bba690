"""Running a grading job in a child process with a wall-clock and a memory limit.

A student shader can hang the compiler (a macro bomb), loop forever on the
GPU or crash the driver.  The child (worker.py) streams each check as it
finishes, so when it has to be killed the checks it finished are kept and
the rest are marked with the verdict (``timeout`` or ``crash``).
"""
from __future__ import annotations

import json
import os
import selectors
import signal
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Optional

from ..model.errors import GLUnavailableError, GraderError, SubmissionError
from ..model.lab import LabSpec
from ..model.result import CheckResult, SubmissionResult, Verdict, check_from_dict

DEFAULT_TIMEOUT_S = 60.0
DEFAULT_MEMORY_MB = 4096
STARTUP_TIMEOUT_S = 60.0


def _child_limits(mb: int, parent_pid: int):
    """preexec for the worker: its own process group, a memory limit, no core
    dumps, and (Linux) SIGKILL when the parent dies, so that a killed batch
    leaves no worker spinning in a student's shader."""

    def apply() -> None:
        import ctypes
        import resource

        os.setsid()  # its own process group, so a kill takes any grandchildren too
        if mb:
            limit = mb * 1024 * 1024
            resource.setrlimit(resource.RLIMIT_AS, (limit, limit))
        resource.setrlimit(resource.RLIMIT_CORE, (0, 0))
        if sys.platform.startswith("linux"):
            try:
                ctypes.CDLL(None, use_errno=True).prctl(1, signal.SIGKILL, 0, 0, 0)  # PR_SET_PDEATHSIG
            except (OSError, AttributeError):
                pass
            if os.getppid() != parent_pid:  # the parent died before prctl took effect
                os._exit(1)

    return apply


@dataclass
class JobOutcome:
    result: Optional[SubmissionResult] = None
    checks: list[CheckResult] = field(default_factory=list)
    verdict: Optional[Verdict] = None  # timeout / crash / grader-failed
    submission_error: Optional[str] = None


class WorkerProcess:
    """One warm worker; restarted automatically after a timeout or crash."""

    def __init__(self, memory_mb: int = DEFAULT_MEMORY_MB, env: Optional[dict] = None):
        self.memory_mb = memory_mb
        self.env = env
        self.proc: Optional[subprocess.Popen] = None
        self.renderer = ""
        self._buf = b""
        self._stderr = None

    # -- process management --------------------------------------------------
    def start(self) -> str:
        if self._stderr is not None:  # a restart: the last worker's log is no longer needed
            self._stderr.close()
        self._stderr = tempfile.TemporaryFile()
        env = dict(os.environ if self.env is None else self.env)
        env.setdefault("PYTHONUNBUFFERED", "1")
        self.proc = subprocess.Popen(
            [sys.executable, "-m", "grader.isolation.worker"],
            stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=self._stderr,
            preexec_fn=_child_limits(self.memory_mb, os.getpid()), env=env,
        )
        self._buf = b""
        msg = self._read_message(time.monotonic() + STARTUP_TIMEOUT_S)
        if msg is None or msg.get("type") != "ready":
            detail = msg.get("message") if msg else self._stderr_tail() or "no answer"
            self.kill()
            if msg and msg.get("type") == "fatal":
                raise GLUnavailableError(detail)
            raise GraderError(f"the grading worker did not start: {detail}")
        self.renderer = msg["renderer"]
        return self.renderer

    def alive(self) -> bool:
        return self.proc is not None and self.proc.poll() is None

    def kill(self) -> None:
        if self.proc is not None:
            if self.proc.poll() is None:
                try:
                    os.killpg(self.proc.pid, signal.SIGKILL)
                except (ProcessLookupError, PermissionError):
                    self.proc.kill()
            self.proc.wait()
            for s in (self.proc.stdin, self.proc.stdout):
                try:
                    s.close()
                except OSError:
                    pass
        self.proc = None

    def close(self) -> None:
        if self.alive():
            try:
                self.proc.stdin.close()
                self.proc.wait(timeout=5)
            except (OSError, subprocess.TimeoutExpired):
                pass
        self.kill()
        if self._stderr is not None:
            self._stderr.close()
            self._stderr = None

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
        if not self.alive():
            self.start()
        outcome = JobOutcome()
        start = time.monotonic()
        try:
            self.proc.stdin.write((json.dumps(job) + "\n").encode())
            self.proc.stdin.flush()
        except (BrokenPipeError, OSError):
            self.kill()
            outcome.verdict = Verdict("crash", "the grading process died before the job started")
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
                    outcome.verdict = Verdict("timeout", f"grading took longer than {timeout:g} s "
                                              "(an endless loop or a compiler hang in the shader?)")
                else:
                    outcome.verdict = Verdict("crash", _crash_message(exit_code))
                return outcome
            kind = msg.get("type")
            if kind == "check":
                outcome.checks.append(check_from_dict(msg["check"]))
            elif kind == "result":
                outcome.result = SubmissionResult.from_dict(msg["result"])
                return outcome
            elif kind == "error":
                if msg.get("kind") == "submission":
                    outcome.submission_error = msg["message"]
                else:
                    outcome.verdict = Verdict("grader-failed", msg["message"])
                return outcome


def _crash_message(code) -> str:
    if code is not None and code < 0:
        try:
            name = signal.Signals(-code).name
        except ValueError:
            name = f"signal {-code}"
        return f"the shader crashed the driver or ran out of memory ({name})"
    return f"the grading process exited unexpectedly (exit code {code})"


def make_job(lab: LabSpec, folder: Path, **kw) -> dict:
    job = {"job": str(kw.pop("job", "1")), "lab": str(lab.root), "folder": str(Path(folder).resolve()),
           **{k: (str(v) if isinstance(v, Path) else v) for k, v in kw.items()}}
    if lab.interface_ref:  # an --interface override: the worker reloads the lab from its file
        job["interface"] = lab.interface_ref
    return job


def outcome_to_result(lab: LabSpec, outcome: JobOutcome, *, include_hidden: bool, renderer: str,
                      seed: Optional[int] = None, elapsed: float = 0.0) -> SubmissionResult:
    """A complete result even when the worker died: finished checks kept, the rest failed."""
    if outcome.submission_error is not None:
        raise SubmissionError(outcome.submission_error)
    if outcome.result is not None:
        return outcome.result
    from .. import __version__

    checks = lab.checks if include_hidden else lab.visible_checks()
    done = {c.id: c for c in outcome.checks}
    verdict = outcome.verdict or Verdict("crash", "no result")
    results = [done.get(spec.id) or CheckResult.of(spec, passed=False, message=f"not graded: {verdict.message}")
               for spec in checks]
    return SubmissionResult(
        lab=lab.id, max_score=float(sum(c.points for c in checks)), checks=results, errors=[verdict],
        time_s=elapsed, renderer=renderer, grader_version=__version__, seed=seed,
    )


def grade_in_child(lab: LabSpec, folder: Path, *, timeout: float = DEFAULT_TIMEOUT_S,
                   memory_mb: int = DEFAULT_MEMORY_MB, include_hidden: bool = False,
                   seed: Optional[int] = None, artifacts: Optional[Path] = None,
                   diagnose: bool = True) -> SubmissionResult:
    """Grade one submission in a fresh child process (what ``glgrade check`` does)."""
    worker = WorkerProcess(memory_mb=memory_mb)
    t0 = time.monotonic()
    try:
        worker.start()
        job = make_job(lab, folder, include_hidden=include_hidden, seed=seed, artifacts=artifacts, diagnose=diagnose)
        outcome = worker.run(job, timeout)
        return outcome_to_result(lab, outcome, include_hidden=include_hidden, renderer=worker.renderer,
                                 seed=seed, elapsed=time.monotonic() - t0)
    finally:
        worker.close()
