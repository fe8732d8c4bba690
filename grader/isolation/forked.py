"""The grader's own work run beside the caller, in a forked copy of this process.

After a batch has graded its class, what is left runs on one core while the others idle:
the class report (its four plots, about a second) and the feedback pages (about half of
one, for a class of 32). A forked copy has everything already imported and loaded, so
it starts at once, where a new interpreter would import matplotlib again first.

Only the grader's own work runs here, never a student's shader (that is sandbox.py's).
It is forked only where that is safe: on Linux, from a process with no other Python thread
(a thread holding a lock at the fork would leave it held in the copy forever). Elsewhere,
and when the copy fails, the work runs in the caller, so its errors are raised there.
"""
from __future__ import annotations

import os
import pickle
import sys
import threading
import warnings
from typing import Callable


def can_fork() -> bool:
    """Whether a forked copy can do the work: Linux, no other Python thread running."""
    return hasattr(os, "fork") and sys.platform.startswith("linux") and threading.active_count() == 1


class Beside:
    """``work()`` started in a forked copy of this process (in the caller, by ``wait``, where it
    cannot be).  ``wait`` returns its value, which must pickle (the copy sends it back through
    a pipe): what the grader itself made, never anything a student's files decide the type of."""

    def __init__(self, work: Callable[[], object]):
        self._work = work
        self._pid = None
        self._pipe = None
        if not can_fork():
            return
        for stream in (sys.stdout, sys.stderr):  # nothing buffered is written twice
            stream.flush()
        read, write = os.pipe()
        with warnings.catch_warnings():
            # Python 3.12 warns of a fork from a process with native threads (NumPy's OpenBLAS
            # pool); the copy calls neither NumPy's BLAS nor anything that waits on them.
            warnings.simplefilter("ignore", DeprecationWarning)
            pid = os.fork()
        if pid == 0:
            code = 1
            try:
                os.close(read)
                data = pickle.dumps(work(), protocol=pickle.HIGHEST_PROTOCOL)
                with os.fdopen(write, "wb") as out:
                    out.write(data)
                code = 0
            except BaseException:  # noqa: BLE001 - the caller does it again, and sees why
                pass
            finally:
                os._exit(code)  # no atexit handler, buffer or open database of the caller's is touched
        os.close(write)
        self._pid, self._pipe = pid, read

    def wait(self):
        if self._pid is not None:
            pid, pipe, self._pid, self._pipe = self._pid, self._pipe, None, None
            with os.fdopen(pipe, "rb") as got:
                data = got.read()  # before the wait: a copy blocked on a full pipe would never end
            _, status = os.waitpid(pid, 0)
            if os.waitstatus_to_exitcode(status) == 0:
                return pickle.loads(data)
        return self._work()
