"""The console script starts ``glgrade check``'s worker before the CLI is imported, and loses none."""
from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

from grader.isolation import spawn
from grader.isolation.sandbox import WorkerProcess

ROOT = Path(__file__).resolve().parents[2]
GLGRADE = Path(sys.executable).with_name("glgrade")
CORRECT = ROOT / "examples" / "submissions" / "phong-correct"


def test_the_early_worker_is_the_one_the_check_uses():
    spawn.start_early()
    early = spawn._early
    worker = WorkerProcess()
    try:
        worker.spawn()
        assert worker.proc is early.proc and spawn._early is None
        assert worker.start()  # it answers as any worker does
    finally:
        worker.close()
    assert not early.private.exists()


def test_an_early_worker_started_otherwise_than_asked_is_discarded():
    spawn.start_early()
    early = spawn._early
    worker = WorkerProcess(memory_mb=1024)  # another limit: not the early worker's
    try:
        worker.spawn()
        assert worker.proc is not early.proc and early.proc.poll() is not None
        assert not early.private.exists()
    finally:
        worker.close()


def _run(tmp_path, *args):
    env = {**os.environ, "TMPDIR": str(tmp_path)}
    return subprocess.run([str(GLGRADE), *args], capture_output=True, text=True, env=env, timeout=120)


def test_a_check_and_a_usage_error_leave_no_worker_folder_behind(tmp_path):
    assert _run(tmp_path, "check", "lighting-terms", str(CORRECT)).returncode == 0
    bad = _run(tmp_path, "check", "--no-such-option", "lighting-terms", str(CORRECT))
    assert bad.returncode == 2 and "No such option" in bad.stderr
    assert _run(tmp_path, "check", "no-such-lab", str(CORRECT)).returncode == 2
    assert list(tmp_path.glob("glgrade-worker-*")) == []
