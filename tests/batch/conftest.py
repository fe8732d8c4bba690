"""Fixtures of the batch tests: the glgrade command line and a generated class graded once."""
from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from .classgen import LAB, make_class

TIMEOUT_S = 10  # per submission: the endless loop costs this much; a cold faulty one takes up to ~5 s on 2 busy CPUs
MEMORY_MB = 2048  # the macro bomb runs out of it in about 2 s instead of hanging until the timeout
SEED = 7


def glgrade_command() -> list[str]:
    script = Path(sys.executable).with_name("glgrade")
    return [str(script)] if script.is_file() else [sys.executable, "-m", "grader.cli"]


def run_glgrade(*args, timeout: float = 240, check: bool = True, **kw) -> subprocess.CompletedProcess:
    env = {**os.environ, "COLUMNS": "160"}
    proc = subprocess.run([*glgrade_command(), *map(str, args)], capture_output=True, text=True, timeout=timeout,
                          env=env, **kw)
    if check and proc.returncode not in (0, 1):
        raise AssertionError(f"glgrade {' '.join(map(str, args))} exited {proc.returncode}\n{proc.stdout}\n{proc.stderr}")
    return proc


def batch_args(submissions: Path, out: Path, *extra) -> list:
    return ["batch", LAB, submissions, "--out", out, "--jobs", "2", "--timeout", TIMEOUT_S, "--memory", MEMORY_MB,
            "--seed", SEED, "--no-progress", *extra]


@pytest.fixture(scope="session")
def hostile_class(tmp_path_factory) -> Path:
    """SUBMISSIONS of twelve students: correct, faulty, broken, hanging and hostile ones (classgen.EXPECTED)."""
    return make_class(tmp_path_factory.mktemp("class") / "submissions")


@pytest.fixture(scope="session")
def graded_class(hostile_class, tmp_path_factory):
    """The hostile class graded once, uninterrupted: (submissions, DIR, the batch's output)."""
    out = tmp_path_factory.mktemp("graded") / "out"
    proc = run_glgrade(*batch_args(hostile_class, out))
    return hostile_class, out, proc
