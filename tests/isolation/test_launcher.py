"""The console script starts ``glgrade check``'s worker, and ``batch``'s, before the CLI is imported, and loses none."""
from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from grader.isolation import spawn
from grader.isolation.sandbox import WorkerProcess
from grader.isolation.spawn import slotted
from grader.launcher import _jobs

ROOT = Path(__file__).resolve().parents[2]
GLGRADE = Path(sys.executable).with_name("glgrade")
CORRECT = ROOT / "examples" / "submissions" / "phong-correct"


def test_the_early_worker_is_the_one_the_check_uses():
    spawn.start_early()
    (early,) = spawn._early
    worker = WorkerProcess()
    try:
        worker.spawn()
        assert worker.proc is early.proc and spawn._early == []
        assert worker.start()  # it answers as any worker does
    finally:
        worker.close()
    assert not early.private.exists()


def test_an_early_worker_started_otherwise_than_asked_is_discarded():
    spawn.start_early()
    (early,) = spawn._early
    worker = WorkerProcess(memory_mb=1024)  # another limit: not the early worker's
    try:
        worker.spawn()
        assert worker.proc is not early.proc and early.proc.poll() is not None
        assert not early.private.exists()
    finally:
        worker.close()


def test_a_batchs_early_workers_are_the_ones_its_executor_starts_each_in_its_slot():
    spawn.start_early(2)
    early = list(spawn._early)
    workers = [WorkerProcess(env=env) for env in slotted(None, 2)][::-1]  # asked in any order
    try:
        for w in workers:
            w.spawn()
        assert [w.proc for w in workers] == [e.proc for e in early][::-1] and spawn._early == []
        assert all(w.start() for w in workers)
    finally:
        for w in workers:
            w.close()


def test_the_executors_threads_taking_their_early_workers_at_once_each_get_their_own():
    import threading

    spawn.start_early(2)
    early = {e.env[spawn.SLOT_ENV]: e.proc for e in spawn._early}
    workers = [WorkerProcess(env=env) for env in slotted(None, 2)]
    ready = threading.Barrier(2)

    def take(w):
        ready.wait()
        w.spawn()

    threads = [threading.Thread(target=take, args=(w,)) for w in workers]
    try:
        for t in threads:
            t.start()
        for t in threads:
            t.join()
        assert [w.proc for w in workers] == [early["0/2"], early["1/2"]] and spawn._early == []
    finally:
        for w in workers:
            w.close()


def test_a_batch_of_fewer_workers_discards_the_early_ones():
    spawn.start_early(2)
    early = list(spawn._early)
    (env,) = slotted(None, 1)  # one submission: one worker, slot 0 of 1
    worker = WorkerProcess(env=env)
    try:
        worker.spawn()
        assert worker.proc not in [e.proc for e in early] and spawn._early == []
        assert all(e.proc.poll() is not None and not e.private.exists() for e in early)
    finally:
        worker.close()


@pytest.mark.parametrize("args, jobs", [(["x", "--jobs", "3"], 3), (["--jobs=4", "x"], 4), (["-j", "2"], 2),
                                        (["-j5"], 5), (["x"], 0), (["--jobs", "many"], 0), (["--jobs", "0"], 0),
                                        (["--jobs"], 0), (["--jobs", "9999"], 0)])
def test_the_launcher_reads_a_batchs_jobs_as_click_will_or_leaves_them(args, jobs):
    assert _jobs(args) == jobs


def _run(tmp_path, *args):
    env = {**os.environ, "TMPDIR": str(tmp_path)}
    return subprocess.run([str(GLGRADE), *args], capture_output=True, text=True, env=env, timeout=120)


def test_a_check_and_a_usage_error_leave_no_worker_folder_behind(tmp_path):
    assert _run(tmp_path, "check", "lighting-terms", str(CORRECT)).returncode == 0
    bad = _run(tmp_path, "check", "--no-such-option", "lighting-terms", str(CORRECT))
    assert bad.returncode == 2 and "No such option" in bad.stderr
    assert _run(tmp_path, "check", "no-such-lab", str(CORRECT)).returncode == 2
    assert list(tmp_path.glob("glgrade-worker-*")) == []


def test_a_batch_and_its_usage_error_leave_no_worker_folder_behind(tmp_path):
    subs = tmp_path / "subs"
    (subs / "alice").mkdir(parents=True)
    for f in CORRECT.iterdir():
        (subs / "alice" / f.name).write_bytes(f.read_bytes())
    work = tmp_path / "work"
    work.mkdir()
    done = _run(work, "batch", "lighting-terms", str(subs), "--out", str(tmp_path / "out"), "--jobs", "2",
                "--no-progress", "--no-hidden")
    assert done.returncode == 0, done.stdout + done.stderr  # one submission: the two early workers discarded
    assert _run(work, "batch", "--no-such-option").returncode == 2
    assert list(work.glob("glgrade-worker-*")) == []


def test_the_console_script_exits_with_every_word_said_and_its_status(tmp_path):
    """It leaves without the interpreter's teardown (launcher._exit_now): what it printed is all
    there, through a pipe, and the status is click's."""
    done = _run(tmp_path, "labs")
    assert done.returncode == 0 and "lighting-terms" in done.stdout and done.stdout.endswith("\n")
    failing = ROOT / "tests" / "submissions" / "repairs" / "a-lt-specular-phong-reflect"
    failed = _run(tmp_path, "check", "lighting-terms", str(failing), "--repair-budget", "0")
    assert failed.returncode == 1 and "FAIL" in failed.stdout
    assert _run(tmp_path, "no-such-command").returncode == 2
    assert list(tmp_path.glob("glgrade-worker-*")) == []  # the exit handlers ran
