"""Output that fits: tables wrap in a pipe (80 columns) without cutting words, and an empty
scene set or batch folder says so and exits 2 instead of printing an empty table."""
from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def glgrade(*args) -> subprocess.CompletedProcess:
    env = {k: v for k, v in os.environ.items() if k not in ("GLGRADE_ROOT", "COLUMNS")}
    return subprocess.run([sys.executable, "-m", "grader.cli", *map(str, args)], capture_output=True, text=True,
                          env=env, cwd=ROOT, timeout=120)


def test_labs_and_scenes_fit_a_pipe():
    for command in (("labs",), ("scenes",), ("scenes", "--set", "extreme")):
        proc = glgrade(*command)
        assert proc.returncode == 0, proc.stderr
        lines = proc.stdout.splitlines()
        assert lines and max(len(line) for line in lines) <= 80, command
        assert "…" not in proc.stdout, command
    assert "phong.vert" in glgrade("labs").stdout


def test_an_empty_scene_set_exits_2():
    proc = glgrade("scenes", "--set", "no-such-set")
    assert proc.returncode == 2 and "no scenes in the scene set 'no-such-set'" in proc.stderr


def test_an_empty_batch_folder_exits_2_and_writes_nothing(tmp_path):
    (tmp_path / "class").mkdir()
    proc = glgrade("batch", "lighting-terms", tmp_path / "class", "--out", tmp_path / "out")
    assert proc.returncode == 2 and "no submissions in it" in proc.stderr
    assert not (tmp_path / "out").exists()


def test_help_lists_every_command_with_its_whole_first_sentence():
    proc = glgrade("--help")
    commands = proc.stdout[proc.stdout.index("Commands:"):]
    assert proc.returncode == 0 and "..." not in commands
    assert max(len(line) for line in proc.stdout.splitlines()) <= 80
    for command in ("init", "validate", "gradescope-package", "check", "batch"):
        assert f"  {command} " in proc.stdout
