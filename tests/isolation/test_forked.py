"""The exports' work beside the caller (isolation/forked.py): done once, in a forked copy where
one can be made, in the caller otherwise, and a copy's failure is the caller's to see."""
from __future__ import annotations

import os
import sys
import threading

import pytest

from grader.isolation.forked import Beside, can_fork

linux_only = pytest.mark.skipif(not sys.platform.startswith("linux"), reason="forks only on Linux")


@linux_only
def test_the_work_runs_in_a_copy_of_the_process_and_wait_returns_once_it_is_written(tmp_path):
    assert can_fork()  # the suite runs one Python thread per process, as the batch's coordinator does by then
    out = tmp_path / "pid"
    beside = Beside(lambda: out.write_text(str(os.getpid())))
    beside.wait()
    assert int(out.read_text()) != os.getpid()


@linux_only
def test_a_copy_that_fails_leaves_the_work_to_the_caller_who_sees_its_error(tmp_path):
    calls = tmp_path / "calls"

    def work():
        with calls.open("a") as f:
            f.write(f"{os.getpid()}\n")
        raise ValueError("the report could not be drawn")

    beside = Beside(work)
    with pytest.raises(ValueError, match="could not be drawn"):
        beside.wait()
    pids = calls.read_text().split()
    assert len(pids) == 2 and pids[1] == str(os.getpid()) != pids[0]


def test_with_another_thread_running_the_work_is_done_in_the_caller(tmp_path):
    out = tmp_path / "pid"
    release = threading.Event()
    other = threading.Thread(target=release.wait)
    other.start()
    try:
        assert not can_fork()
        beside = Beside(lambda: out.write_text(str(os.getpid())))
        assert not out.exists()  # nothing is done before wait
        beside.wait()
    finally:
        release.set()
        other.join()
    assert int(out.read_text()) == os.getpid()
