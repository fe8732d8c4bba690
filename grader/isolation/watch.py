"""``glgrade check --watch``: one warm worker regrades a folder each time a file in it is saved.

The student's loop: edit a shader, save, read the report.  The worker
(sandbox.py's ``WorkerProcess``, with the same wall-clock and memory limits as
any check) stays warm between saves, so a regrade costs a warm check (the
reference renders, masks and programs are kept), not a cold start.  A shader
that hangs or crashes the worker gets its verdict (``timeout``, ``crash``)
like any check, and the worker is started again for the next save.

Saves are noticed by polling the folder's files (name, size, modification
time, inode: an editor that saves by renaming a new file into place changes
the inode); polling needs no extra dependency, works on every file system
(network and container mounts where inotify does not) and costs a few ``stat``
calls per interval.  A change seen while grading starts another round at once.
"""
from __future__ import annotations

import os
import time
from pathlib import Path
from typing import Callable, Optional

from ..model.errors import SubmissionError
from ..model.request import GradingRequest
from ..model.result import SubmissionResult, Verdict
from ..model.verdicts import VerdictKind
from .sandbox import WorkerProcess, make_job, outcome_to_result, run_with_retry

# How often the folder is looked at: a snapshot of a submission's few files is some tens of
# microseconds, so looking every 5 ms costs about 1 % of a core and adds 2.5 ms on average
# to the 0.15 s a regrade may take (20 ms added 10).
POLL_S = 0.005
SETTLE_S = 0.005  # a save that writes in several steps: wait this long for it to finish
MAX_FILES = 2000  # a folder with more files than this is not a submission: only the first are watched

Snapshot = dict[str, tuple[int, int, int]]
OnResult = Callable[[SubmissionResult, list[str]], None]


def snapshot(folder: Path) -> Snapshot:
    """Every file under ``folder`` (hidden ones and editors' swap files left out) with its stat stamp."""
    out: Snapshot = {}
    for root, dirs, files in os.walk(folder):
        dirs[:] = sorted(d for d in dirs if not d.startswith("."))
        for name in sorted(files):
            if name.startswith(".") or name.endswith("~") or name.endswith((".swp", ".swx", ".tmp")):
                continue
            path = os.path.join(root, name)
            try:
                st = os.stat(path)
            except OSError:  # removed between listing and stat: it is not there
                continue
            out[os.path.relpath(path, folder)] = (st.st_mtime_ns, st.st_size, st.st_ino)
            if len(out) >= MAX_FILES:
                return out
    return out


def changed(before: Snapshot, after: Snapshot) -> list[str]:
    """The files added, removed or rewritten between two snapshots, sorted."""
    return sorted(k for k in before.keys() | after.keys() if before.get(k) != after.get(k))


def grade_once(worker: WorkerProcess, request: GradingRequest, folder: Path) -> SubmissionResult:
    """One grade on the warm worker, always a complete result (a broken submission included)."""
    t0 = time.monotonic()
    outcome = run_with_retry(worker, make_job(request, folder), request.limits.timeout)  # a dead worker retried once
    try:
        return outcome_to_result(request, outcome, renderer=worker.renderer, elapsed=time.monotonic() - t0)
    except SubmissionError as exc:  # e.g. a file that cannot be read: the student fixes it and saves again
        return outcome_to_result(request, type(outcome)(verdict=Verdict(VerdictKind.BAD_SUBMISSION, str(exc))),
                                 renderer=worker.renderer, elapsed=time.monotonic() - t0)


def watch(request: GradingRequest, folder: Path, on_result: OnResult, *, max_runs: Optional[int] = None,
          worker: Optional[WorkerProcess] = None, poll_s: float = POLL_S) -> Optional[SubmissionResult]:
    """Grade ``folder`` now and after every save until interrupted (or ``max_runs`` gradings).

    ``on_result(result, changed_files)`` sees each result (``changed_files`` is
    empty for the first).  Returns the last result; KeyboardInterrupt ends the
    loop quietly.  The worker is closed on the way out.
    """
    folder = Path(folder)
    worker = worker or WorkerProcess(memory_mb=request.limits.memory_mb)
    last: Optional[SubmissionResult] = None
    runs = 0
    try:
        seen = snapshot(folder)
        files: list[str] = []
        while True:
            last = grade_once(worker, request, folder)
            on_result(last, files)
            runs += 1
            if max_runs is not None and runs >= max_runs:
                return last
            if not worker.alive():  # a timeout or crash killed it: warm a new one while the student edits
                worker.spawn()
            while True:
                now = snapshot(folder)
                files = changed(seen, now)
                if files:
                    time.sleep(SETTLE_S)
                    settled = snapshot(folder)
                    files = changed(seen, settled)
                    seen = settled
                    if files:
                        break
                time.sleep(poll_s)
    except KeyboardInterrupt:
        return last
    finally:
        worker.close()
