"""Where grading jobs run: the ``Executor`` interface and the local, process-pool backend.

The batch (batch.py) only sees this interface::

    class Executor(Protocol):
        def map(self, jobs: Iterable[Job], on_done: Callable[[Job, SubmissionResult], None]) -> None

``map`` grades every job and calls ``on_done(job, result)`` once per job, in
the caller's thread, as each finishes (in any order).  ``result`` is always a
complete ``SubmissionResult``, also when the shader hung (verdict
``timeout``), killed its process (``crash``) or the grader failed
(``grader-failed``); a dead worker or a grader exception is retried once
in a fresh worker first (``run_with_retry``: only a repeated death is the
student's crash); an executor raises only when it cannot grade at all (no
OpenGL on this machine), before any job ran.  A ``Job`` is plain data; its
``message()`` is the JSON object the worker protocol (worker.py) reads, and
results travel back as JSON, never pickled.

``LocalProcessExecutor(jobs=N, limits=WorkerLimits(timeout=S, memory_mb=M))`` keeps N warm
``WorkerProcess`` children (sandbox.py: one EGL context and the compiled
reference and mutant programs each, a memory limit, a wall-clock limit per
job), with one feeding thread per child taking jobs from a shared queue; the
heavy work happens in the children.  A child that timed out or crashed is
killed with its process group and started again for the next job.  The
children die with the thread that started them (``PR_SET_PDEATHSIG``), so a
batch killed with SIGKILL leaves no shader spinning behind it.

How many: ``default_jobs()``, the CPUs this process may use (on 2 CPUs, 2 jobs
graded 1.2-1.7x as fast as 1: benchmarks/batch_throughput.py, docs/benchmarks.md).
Each child's llvmpipe starts as many raster threads as there are CPUs, so N
children run N x CPUs of them; measured on 2 CPUs with 2 jobs, that default
beat both ``LP_NUM_THREADS=1`` (slowest: a lone raster thread only adds a
hand-off) and ``LP_NUM_THREADS=0`` (each child draws in its own thread), so
``worker_env`` leaves it to llvmpipe unless the caller's environment sets it.

A cluster backend
-----------------
dask_executor.py's ``DaskExecutor`` implements the same ``map`` on Dask
distributed without touching the grading code: a ``WorkerPlugin`` keeps one
warm ``WorkerProcess`` per Dask worker thread, each task runs a job's
``message()`` in it with the same limits and returns ``to_dict()`` (JSON-ready,
never a pickled object from the untrusted side), and ``map`` calls ``on_done``
in the client's thread, so the SQLite store is still written by one process
(docs/batch.md, "Beyond one machine").
"""
from __future__ import annotations

import os
import queue
import threading
import time
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Callable, Iterable, Optional, Protocol

from ..model.errors import GraderError, SubmissionError
from ..model.request import GradingRequest, WorkerLimits
from ..model.result import SubmissionResult, Verdict
from ..model.verdicts import VerdictKind
from .sandbox import JobOutcome, WorkerProcess, make_job, outcome_to_result, run_with_retry
from .spawn import slotted, usable_cpus

OnDone = Callable[["Job", SubmissionResult], None]


def default_jobs() -> int:
    """Workers for a batch on this machine: one per usable CPU (what measured best, docs/benchmarks.md)."""
    return usable_cpus()


def worker_env(jobs: int, base: Optional[dict] = None) -> dict:
    """The environment of ``jobs`` workers: ``base`` (default os.environ) as it is.  llvmpipe's
    own raster threads (one per CPU in every worker) measured best with 1 and 2 jobs on 2 CPUs
    (see the module docstring); set LP_NUM_THREADS in the environment to choose otherwise."""
    return dict(os.environ if base is None else base)


@dataclass(frozen=True)
class Job:
    """One submission to grade: a student's folder and the request it is graded by (the batch's,
    with this student's pictures folder), sent to the worker as JSON."""

    student: str
    folder: Path
    request: GradingRequest

    def message(self) -> dict:
        """The worker protocol's job object (worker.py)."""
        return make_job(self.request, self.folder, job=self.student)

    def failed(self, verdict: Verdict, renderer: str = "", elapsed: float = 0.0) -> SubmissionResult:
        """The complete result of a job that ended with ``verdict`` and no check."""
        return outcome_to_result(self.request, JobOutcome(verdict=verdict), renderer=renderer, elapsed=elapsed)


class Executor(Protocol):
    def map(self, jobs: Iterable[Job], on_done: OnDone) -> None:
        """Grade every job; ``on_done(job, result)`` in the caller's thread as each finishes."""


# -- the local backend -----------------------------------------------------------


class LocalProcessExecutor:
    """N warm worker processes on this machine (see the module docstring)."""

    def __init__(self, jobs: int = 1, limits: WorkerLimits = WorkerLimits(), env: Optional[dict] = None):
        if jobs < 1:
            raise GraderError(f"--jobs must be at least 1, got {jobs}")
        self.jobs = int(jobs)
        self.limits = limits
        self.env = worker_env(self.jobs) if env is None else dict(env)
        self.renderer = ""

    def _run_one(self, worker: WorkerProcess, job: Job) -> SubmissionResult:
        t0 = time.monotonic()
        try:
            outcome = run_with_retry(worker, job.message(), self.limits.timeout)
            result = outcome_to_result(job.request, outcome, renderer=worker.renderer or self.renderer,
                                       elapsed=time.monotonic() - t0)
        except SubmissionError as exc:
            result = job.failed(Verdict(VerdictKind.BAD_SUBMISSION, str(exc)), worker.renderer or self.renderer,
                                time.monotonic() - t0)
        except Exception as exc:  # a grader bug or a worker that would not restart: this job only
            worker.kill()
            result = job.failed(Verdict(VerdictKind.GRADER_FAILED, f"{type(exc).__name__}: {exc}"),
                                worker.renderer or self.renderer, time.monotonic() - t0)
        return replace(result, timings={**result.timings, "wall": time.monotonic() - t0})

    def _feed(self, worker: WorkerProcess, todo: queue.Queue, done: queue.Queue, stop: threading.Event) -> None:
        try:
            try:
                self.renderer = worker.start() or self.renderer
            except Exception as exc:
                done.put(("fatal", None, exc))
                return
            done.put(("ready", None, None))
            while not stop.is_set():
                try:
                    job = todo.get_nowait()
                except queue.Empty:
                    break
                result = self._run_one(worker, job)
                if stop.is_set():
                    break
                done.put(("done", job, result))
        except Exception as exc:  # only when the batch is being torn down
            if not stop.is_set():
                done.put(("fatal", None, exc))
        finally:
            try:
                worker.close()
            except Exception:
                pass

    def map(self, jobs: Iterable[Job], on_done: OnDone) -> None:
        jobs = list(jobs)
        if not jobs:
            return
        todo: queue.Queue = queue.Queue()
        for job in jobs:
            todo.put(job)
        done: queue.Queue = queue.Queue()
        stop = threading.Event()
        workers = [WorkerProcess(memory_mb=self.limits.memory_mb, env=env)
                   for env in slotted(self.env, min(self.jobs, len(jobs)))]
        threads = [threading.Thread(target=self._feed, args=(w, todo, done, stop), name=f"glgrade-worker-{i}",
                                    daemon=True) for i, w in enumerate(workers)]
        for t in threads:
            t.start()
        remaining = len(jobs)
        try:
            while remaining:
                kind, job, payload = done.get()
                if kind == "fatal":
                    raise payload
                if kind == "ready":  # a worker is up; only a fatal start ends the batch early
                    continue
                remaining -= 1
                on_done(job, payload)
        finally:
            stop.set()
            if remaining:
                for w in workers:  # wakes the feeding threads: their jobs end as crashes, dropped
                    try:
                        w.kill()
                    except Exception:
                        pass
            for t in threads:
                t.join(timeout=10)
