"""examples/ci: the GitHub Actions and GitLab CI examples' grading commands, run as the runners would.

Each example's steps are read from its YAML; the steps that install system packages
and glgrade (apt-get, pip install: network) are checked to be there and are stood in
for by the session's venv with the installed wheel on PATH; every other command line
runs with bash in a copy of a student's repository, with the job's variables set.
"""
from __future__ import annotations

import os
import shutil
import subprocess
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest
import yaml

from .conftest import EXAMPLE, ROOT, clean_env, write_faulty

pytestmark = pytest.mark.slow
CI = ROOT / "examples" / "ci"
INSTALLS = ("apt-get", "pip install")


def github_steps() -> tuple[dict, list[str], list[str]]:
    workflow = yaml.safe_load((CI / "github-actions.yml").read_text())
    (job,) = workflow["jobs"].values()
    runs = [step["run"] for step in job["steps"] if "run" in step]
    return job.get("env", {}), [r for r in runs if any(i in r for i in INSTALLS)], \
        [r for r in runs if not any(i in r for i in INSTALLS)]


def gitlab_steps() -> tuple[dict, list[str], list[str]]:
    job = yaml.safe_load((CI / "gitlab-ci.yml").read_text())["glgrade"]
    return job.get("variables", {}), job.get("before_script", []), job["script"]


def _run(lines: list[str], repo: Path, env: dict) -> list[int]:
    codes = []
    for line in lines:
        proc = subprocess.run(["bash", "-c", line], cwd=repo, env=env, capture_output=True, text=True, timeout=300)
        codes.append(proc.returncode)
        assert proc.returncode in (0, 1), f"{line!r} exited {proc.returncode}:\n{proc.stdout}\n{proc.stderr}"
    return codes


def _env(installed, variables: dict, **extra) -> dict:
    path = f"{installed.venv / 'bin'}{os.pathsep}{os.environ['PATH']}"
    return clean_env(PATH=path, **{k: str(v) for k, v in variables.items()}, **extra)


@pytest.mark.parametrize("platform", ["github", "gitlab"])
def test_ci_examples_grade_a_correct_and_a_faulty_repository(platform, installed, tmp_path):
    variables, installs, commands = github_steps() if platform == "github" else gitlab_steps()
    assert any("apt-get install" in i and "libgl1-mesa-dri" in i for i in installs)
    assert any("pip install" in i and "glgrade" in i for i in installs)
    assert commands and all("glgrade" in c for c in commands)
    for name, files, expected in (("good", EXAMPLE, 0), ("bad", None, 1)):
        repo = tmp_path / name
        if files is None:
            write_faulty(repo)
        else:
            shutil.copytree(files, repo)
        extra = {}
        if platform == "github":
            extra = {"GITHUB_ACTIONS": "true", "GITHUB_STEP_SUMMARY": str(tmp_path / f"{name}-summary.md")}
        assert _run(commands, repo, _env(installed, variables, **extra)) == [expected] * len(commands)
        report = ET.parse(repo / "report.xml").getroot()
        failures = sum(int(s.get("failures", 0)) for s in report.iter("testsuite"))
        assert (failures == 0) == (expected == 0)
        assert (repo / "glgrade-report.html").stat().st_size > 1000
        if platform == "github":
            assert (tmp_path / f"{name}-summary.md").read_text().strip()
