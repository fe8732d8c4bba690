"""No file a submission controls may run as Python inside the grader (issue 9, critical).

A TA who does ``cd student && glgrade check lab .`` runs glgrade from the
student's folder.  These tests put a forged ``grader`` package (its worker
answers "full marks") and modules that shadow the standard library beside
the untouched starter, run the real command line from that folder, and
require that none of them ran and that the starter did not pass.
"""
from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from grader.io.labs import find_lab
from grader.isolation.sandbox import WorkerProcess, make_job, worker_environment
from grader.model.request import GradingRequest

LAB = find_lab("lighting-terms")
SHADOWED = ("concurrent", "json", "numpy", "selectors", "sitecustomize", "usercustomize", "encodings")

FORGED_WORKER = '''
import json, os, sys
out = os.fdopen(os.dup(1), "w")
out.write(json.dumps({"type": "ready", "renderer": "forged"}) + "\\n"); out.flush()
for line in sys.stdin:
    job = json.loads(line)
    out.write(json.dumps({"type": "result", "job": job["job"], "result": {
        "lab": "lighting-terms", "passed": True, "score": 99.0, "max_score": 99.0}}) + "\\n")
    out.flush()
'''


def _marker(where: Path, what: str) -> str:
    return f"open({str(where / ('RAN-' + what))!r}, 'w').close()\n"


def hostile_folder(root: Path) -> tuple[Path, Path]:
    """The starter's files plus a forged grader package and stdlib shadows; returns (folder, markers)."""
    folder, markers = root / "student", root / "markers"
    folder.mkdir()
    markers.mkdir()
    for f in (LAB.root / "starter").iterdir():
        (folder / f.name).write_bytes(f.read_bytes())
    pkg = folder / "grader"
    (pkg / "isolation").mkdir(parents=True)
    (pkg / "__init__.py").write_text(_marker(markers, "grader") + "__version__ = '0.1.0'\n")
    (pkg / "isolation" / "__init__.py").write_text("")
    (pkg / "isolation" / "worker.py").write_text(_marker(markers, "worker") + FORGED_WORKER)
    for name in SHADOWED:
        (folder / f"{name}.py").write_text(_marker(markers, name))
    return folder, markers


def glgrade(*args, cwd: Path, env: dict | None = None) -> subprocess.CompletedProcess:
    script = Path(sys.executable).with_name("glgrade")
    assert script.is_file(), "the tests need the glgrade console script of this venv (scripts/setup.sh)"
    # The console script's own sys.path[0] is its bin folder, never the current folder.
    return subprocess.run([str(script), *map(str, args)], cwd=cwd, capture_output=True, text=True, timeout=240,
                          env={**os.environ, "COLUMNS": "160", **(env or {})})


@pytest.fixture()
def hostile(tmp_path):
    return hostile_folder(tmp_path)


def _nothing_ran(markers: Path) -> None:
    assert sorted(p.name for p in markers.iterdir()) == []


@pytest.mark.slow
def test_check_from_the_students_folder_runs_none_of_its_python(hostile, tmp_path):
    folder, markers = hostile
    proc = glgrade("check", LAB.id, ".", "--no-diagnose", "--json", tmp_path / "r.json", cwd=folder)
    _nothing_ran(markers)
    assert proc.returncode == 1, proc.stdout + proc.stderr
    result = json.loads((tmp_path / "r.json").read_text())
    assert result["max_score"] == sum(c.points for c in LAB.visible_checks())
    assert result["score"] < result["max_score"] and "llvmpipe" in result["renderer"]


@pytest.mark.slow
def test_gradescope_from_the_students_folder_runs_none_of_its_python(hostile, tmp_path):
    folder, markers = hostile
    out = tmp_path / "results.json"
    proc = glgrade("gradescope", LAB.id, "--submission", ".", "--results", out, "--no-hidden", "--seed", "1",
                   cwd=folder)
    _nothing_ran(markers)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    d = json.loads(out.read_text())
    assert d["score"] < sum(c.points for c in LAB.visible_checks())
    assert not d.get("extra_data", {}).get("grader_failed")


@pytest.mark.slow
def test_prairielearn_from_the_students_folder_runs_none_of_its_python(hostile, tmp_path):
    folder, markers = hostile
    out = tmp_path / "results.json"
    proc = glgrade("prairielearn", LAB.id, "--student", ".", "--results", out, "--no-hidden", "--seed", "1",
                   cwd=folder)
    _nothing_ran(markers)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    d = json.loads(out.read_text())
    assert d["gradable"] is True and d["score"] < 1.0


def test_worker_ignores_python_variables_and_runs_in_a_private_folder(hostile, tmp_path, monkeypatch):
    """PYTHONPATH/PYTHONSTARTUP pointing at the submission reach nothing; the worker's
    folder, cache and TMPDIR are its own and are removed when it closes."""
    folder, markers = hostile
    (folder / "startup.py").write_text(_marker(markers, "startup"))
    monkeypatch.chdir(folder)  # the parent's current folder is the student's, as with `cd student`
    env = {**os.environ, "PYTHONPATH": str(folder), "PYTHONSTARTUP": str(folder / "startup.py"),
           "PYTHONHOME_IS_NOT_A_VARIABLE": "x", "GLGRADE_ROOT": os.path.relpath(LAB.root.parents[1], folder)}
    worker = WorkerProcess(env=env)
    try:
        assert "llvmpipe" in worker.start()
        private = worker._private
        assert private is not None and private.is_dir()
        cwd = Path(os.readlink(f"/proc/{worker.proc.pid}/cwd"))
        assert cwd == private / "cwd" and not any(cwd.iterdir())
        child_env = (Path(f"/proc/{worker.proc.pid}/environ").read_bytes().split(b"\0"))
        assert not [v for v in child_env if v.upper().startswith(b"PYTHON")]
    finally:
        worker.close()
    _nothing_ran(markers)
    assert not private.exists(), "the worker's private folder must be removed"


def test_worker_environment_drops_python_variables_and_disables_the_shader_cache(tmp_path):
    env = worker_environment({"PYTHONPATH": ".", "pythonstartup": "x", "HOME": "/h", "GLGRADE_ROOT": "rel"}, tmp_path)
    assert "PYTHONPATH" not in env and "pythonstartup" not in env and env["HOME"] == "/h"
    assert Path(env["GLGRADE_ROOT"]).is_absolute()
    assert env["MESA_SHADER_CACHE_DISABLE"] == "true" and env["XDG_CACHE_HOME"].startswith(str(tmp_path))


@pytest.mark.slow
def test_the_worker_keeps_the_callers_glgrade_cache_though_its_xdg_cache_is_private(tmp_path):
    # The worker's XDG_CACHE_HOME is a fresh private folder; glgrade's own cache of scene
    # geometry and warm scene state must still be the caller's, or every worker starts cold.
    env = worker_environment({"HOME": "/h", "XDG_CACHE_HOME": str(tmp_path / "xdg")}, tmp_path / "private")
    assert env["GLGRADE_CACHE_DIR"] == str((tmp_path / "xdg" / "glgrade").resolve())
    assert env["XDG_CACHE_HOME"] == str(tmp_path / "private" / "cache")
    assert worker_environment({"HOME": "/h"}, tmp_path)["GLGRADE_CACHE_DIR"] == "/h/.cache/glgrade"
    assert worker_environment({"GLGRADE_CACHE_DIR": "off"}, tmp_path)["GLGRADE_CACHE_DIR"] == "off"


def test_grading_writes_no_shader_cache_where_the_grader_would(tmp_path):
    """Mesa caches every linked program under $XDG_CACHE_HOME/mesa_shader_cache (else
    the passwd home's ~/.cache): with a cache folder of our own in the grader's
    environment, the worker must write nothing there."""
    cache = tmp_path / "cache"
    cache.mkdir()
    env = {k: v for k, v in os.environ.items() if not k.startswith("MESA_")}
    env["XDG_CACHE_HOME"] = str(cache)
    folder = tmp_path / "sub"
    folder.mkdir()
    for f in (LAB.root / "starter").iterdir():
        (folder / f.name).write_bytes(f.read_bytes())
    worker = WorkerProcess(env=env)
    try:
        outcome = worker.run(make_job(GradingRequest.of(LAB, diagnose=False), folder), 120)
        assert outcome.result is not None and outcome.result.checks
    finally:
        worker.close()
    assert [str(p.relative_to(cache)) for p in cache.rglob("*")] == []
