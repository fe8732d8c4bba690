"""The ``Executor`` of executor.py on a Dask distributed cluster (``glgrade batch --executor dask``).

Each Dask worker thread keeps one warm ``WorkerProcess`` (sandbox.py: a child
process with its own EGL context, the memory limit, and the wall-clock limit
per job), so a student's endless loop, macro bomb or driver crash kills that
child only, never the Dask worker: the child's verdict (``timeout``,
``crash``) comes back as an ordinary result and the next job starts a new
child.  What travels:

- to the worker: the job's message (executor.py ``Job.message()``: plain
  JSON-ready data naming the lab folder, the submission folder and where the
  pictures go), the time limit and the memory limit;
- back: ``SubmissionResult.to_dict(images=True)``, built on the Dask worker from the
  child's JSON lines (never a pickled object from the untrusted side), turned
  back into a ``SubmissionResult`` in the client, whose ``on_done`` (the batch)
  writes the SQLite store: one writer, resumable as with the process pool.

The submission folders, the batch's output folder (pictures) and the glgrade
checkout (labs, scenes, reference shaders; ``GLGRADE_ROOT``) must be at the
same paths on every machine: a shared file system, as SLURM clusters have and
a Kubernetes ReadWriteMany volume gives (docs/batch.md).  Tasks run with
``retries=0`` and ``pure=False``: a timeout is a verdict, and grading a
submission twice is never "the same result".  A task that dies with its Dask
worker (the machine went away) gets the ``grader-failed`` verdict, which the
next run grades again.

``DaskExecutor(jobs=N)`` starts a ``LocalCluster`` of N single-threaded
workers in this process (threads, ``processes=False``: the grading happens in
the children anyway, and the children then die with the batch, as with the
process pool); ``DaskExecutor(scheduler="tcp://host:8786")`` uses a running
cluster.  The children's environment is the process pool's (executor.worker_env:
the Dask worker's own, llvmpipe's raster threads left at its default).
"""
from __future__ import annotations

import threading
import time
from dataclasses import replace
from functools import lru_cache
from typing import Optional

from ..model.errors import GLUnavailableError, GraderError, SubmissionError
from ..model.result import SubmissionResult, Verdict
from .executor import Job, OnDone, worker_env
from ..model.verdicts import VerdictKind
from ..model.request import WorkerLimits
from .sandbox import WorkerProcess, outcome_to_result, request_of_job, run_with_retry

PLUGIN_NAME = "glgrade-grading"

try:  # the optional extra: without it this module still imports, and DaskExecutor says what to install
    from distributed import WorkerPlugin as _PluginBase
except ImportError:  # pragma: no cover
    _PluginBase = object


def _distributed():
    try:
        import distributed
    except ImportError as exc:  # the optional extra is not installed
        raise GraderError("--executor dask needs dask.distributed: pip install 'glgrade[cluster]'") from exc
    return distributed


class GradingPlugin(_PluginBase):
    """On each Dask worker: one warm grading child per worker thread, closed at teardown."""

    name = PLUGIN_NAME
    idempotent = True

    def __init__(self):
        self._local = threading.local()
        self._all: list[WorkerProcess] = []
        self._lock = threading.Lock()

    def setup(self, worker=None) -> None:
        pass

    def teardown(self, worker=None) -> None:
        with self._lock:
            children, self._all = self._all, []
        for child in children:
            try:
                child.close()
            except Exception:
                pass

    def child(self, memory_mb: int, jobs_here: Optional[int] = None) -> WorkerProcess:
        """This thread's grading child (the thread that starts a child must be the one that uses it:
        the child is killed when its parent thread ends, PR_SET_PDEATHSIG).  ``jobs_here``: how many
        grading children share this machine's CPUs (executor.worker_env), None to leave llvmpipe be."""
        pool = getattr(self._local, "children", None)
        if pool is None:
            pool = self._local.children = {}
        key = (memory_mb, jobs_here)
        if key not in pool:
            env = None if jobs_here is None else worker_env(jobs_here)
            pool[key] = WorkerProcess(memory_mb=memory_mb, env=env)
            with self._lock:
                self._all.append(pool[key])
        return pool[key]

    # The plugin is pickled to the workers: its thread-local state is made there.
    def __getstate__(self):
        return {}

    def __setstate__(self, state):
        self.__init__()


@lru_cache(maxsize=16)
def _lab(root: str):
    from ..io.labs import load_lab

    return load_lab(root)


def grade_on_worker(message: dict, limits: WorkerLimits, jobs_here: Optional[int] = None) -> dict:
    """The Dask task: grade one job in this worker's warm child; a JSON-ready answer, never an exception.

    ``{"result": ...}`` a complete result (timeouts and crashes included);
    ``{"submission_error": ...}`` the submission cannot be graded (the batch's
    bad-submission verdict); ``{"fatal": ...}`` no OpenGL on this worker.
    """
    from distributed import get_worker

    t0 = time.monotonic()
    plugin = get_worker().plugins.get(PLUGIN_NAME)
    if plugin is None:
        return {"grader_failed": "the glgrade plugin is not registered on this Dask worker"}
    child = plugin.child(int(limits.memory_mb), jobs_here)
    request = request_of_job(message, _lab(message["lab"]))
    try:
        if not child.alive():
            child.start()
        outcome = run_with_retry(child, message, float(limits.timeout))  # a dead worker retried once (sandbox.py)
        result = outcome_to_result(request, outcome, renderer=child.renderer, elapsed=time.monotonic() - t0)
    except GLUnavailableError as exc:
        return {"fatal": str(exc)}
    except SubmissionError as exc:
        return {"submission_error": str(exc), "renderer": child.renderer}
    except Exception as exc:  # a grader bug or a child that would not start: this job only
        child.kill()
        return {"grader_failed": f"{type(exc).__name__}: {exc}", "renderer": child.renderer}
    result = replace(result, timings={**result.timings, "wall": time.monotonic() - t0})
    return {"result": result.to_dict(images=True)}  # the pictures' paths: the store keeps them


class DaskExecutor:
    """Jobs graded on a Dask cluster: a local one (``jobs``) or a running one (``scheduler``)."""

    def __init__(self, jobs: int = 1, scheduler: Optional[str] = None, limits: WorkerLimits = WorkerLimits(),
                 processes: bool = False):
        if jobs < 1:
            raise GraderError(f"--jobs must be at least 1, got {jobs}")
        self.jobs = int(jobs)
        self.scheduler = scheduler
        self.limits = limits
        self.processes = bool(processes)
        self.renderer = ""

    def _client(self):
        distributed = _distributed()
        if self.scheduler:
            try:
                return distributed.Client(self.scheduler, timeout="30s"), None
            except (OSError, TimeoutError) as exc:
                raise GraderError(f"cannot reach the Dask scheduler {self.scheduler}: {exc}") from exc
        cluster = distributed.LocalCluster(n_workers=self.jobs, threads_per_worker=1, processes=self.processes,
                                           dashboard_address=None, silence_logs=50)
        return distributed.Client(cluster), cluster

    def _result(self, job: Job, answer: dict, elapsed: float) -> SubmissionResult:
        if "fatal" in answer:
            raise GLUnavailableError(answer["fatal"])
        renderer = answer.get("renderer") or self.renderer
        if "result" in answer:
            result = SubmissionResult.from_dict(answer["result"])
            self.renderer = result.renderer or self.renderer
        elif "submission_error" in answer:
            result = job.failed(Verdict(VerdictKind.BAD_SUBMISSION, answer["submission_error"]), renderer, elapsed)
        else:
            result = job.failed(Verdict(VerdictKind.GRADER_FAILED, answer.get("grader_failed", "no answer")), renderer, elapsed)
        if "wall" not in result.timings:
            result = replace(result, timings={**result.timings, "wall": elapsed})
        return result

    def map(self, jobs, on_done: OnDone) -> None:
        jobs = list(jobs)
        if not jobs:
            return
        distributed = _distributed()
        client, cluster = self._client()
        try:
            client.register_plugin(GradingPlugin(), name=PLUGIN_NAME)
            started = {}
            futures = {}
            for job in jobs:
                future = client.submit(grade_on_worker, job.message(), self.limits,
                                       None if self.scheduler else self.jobs,
                                       pure=False, retries=0, key=f"glgrade-{job.student}-{id(job):x}-{time.time_ns()}")
                futures[future] = job
                started[future] = time.monotonic()
            for future in distributed.as_completed(futures):
                job = futures[future]
                elapsed = time.monotonic() - started[future]
                try:
                    answer = future.result()
                except Exception as exc:  # the task died with its Dask worker: graded again next run
                    answer = {"grader_failed": f"the Dask worker was lost ({type(exc).__name__}: {exc})"}
                on_done(job, self._result(job, answer, elapsed))
        finally:
            try:
                client.unregister_worker_plugin(PLUGIN_NAME)  # closes the grading children (teardown)
            except Exception:
                pass
            client.close()
            if cluster is not None:
                cluster.close()
