"""The exports' work beside the caller (isolation/forked.py): done once, in a forked copy where
one can be made, in the caller otherwise, and a copy's failure is the caller's to see.

Each case runs in a fresh interpreter: whether a process may fork depends on the threads it
runs, and a test process's depend on the tests before it (Dask's, for one)."""
from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
linux_only = pytest.mark.skipif(not sys.platform.startswith("linux"), reason="forks only on Linux")

_PRELUDE = f"""
import json, os, sys, threading
sys.path.insert(0, {str(ROOT)!r})
from grader.isolation.forked import Beside, can_fork
out = {{"parent": os.getpid(), "could_fork": can_fork()}}
"""


def _run(body: str) -> dict:
    done = subprocess.run([sys.executable, "-c", _PRELUDE + body + "\nprint(json.dumps(out))"],
                          capture_output=True, text=True, timeout=60)
    assert done.returncode == 0, done.stderr
    return json.loads(done.stdout.splitlines()[-1])


@linux_only
def test_the_work_runs_in_a_copy_of_the_process_and_wait_returns_its_value():
    out = _run("out['got'] = Beside(lambda: {'pid': os.getpid(), 'text': 'ž' * 100000}).wait()")
    assert out["could_fork"]
    assert out["got"]["pid"] != out["parent"] and out["got"]["text"] == "ž" * 100000  # more than a pipe holds


@linux_only
def test_a_copy_that_fails_leaves_the_work_to_the_caller_who_sees_its_error():
    out = _run("""
calls = []
def work():
    calls.append(os.getpid())
    with open(os.devnull, "w"):
        pass
    raise ValueError("the report could not be drawn")
try:
    Beside(work).wait()
except ValueError as exc:
    out["error"] = str(exc)
out["calls"] = calls  # the copy's own call is in the copy's memory only
""")
    assert out["could_fork"] and out["error"] == "the report could not be drawn"
    assert out["calls"] == [out["parent"]]


def test_with_another_thread_running_the_work_is_done_in_the_caller():
    out = _run("""
release = threading.Event()
other = threading.Thread(target=release.wait)
other.start()
out["could_fork_then"] = can_fork()
out["got"] = Beside(lambda: os.getpid()).wait()
release.set()
other.join()
""")
    assert not out["could_fork_then"] and out["got"] == out["parent"]
