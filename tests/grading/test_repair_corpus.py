"""The repair search on the fault-localisation corpus (tests/submissions/repairs/): for each of
issue 19's false causes (items 1-11) and the directional-light-as-point fault, a case where the
fault is located at its recorded line and nothing but the slip is named.

The whole corpus is measured by scripts/repair_corpus_table.py (docs/diagnosis.md has the
table); these are the cases the suite keeps true.  The budget is far above what a quiet
machine needs: the search stops at its first verified repair, in an order that depends only
on the code, so the answers do not depend on the machine's speed."""
from __future__ import annotations

import json
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

from grader.io.labs import find_lab
from grader.io.profiles import load_profile
from grader.report import wording
from grader.model.request import GradingRequest

CORPUS = Path(__file__).resolve().parents[1] / "submissions" / "repairs"
BUDGET = 120.0

pytestmark = pytest.mark.slow

# case -> the names that are true of it (beside none at all)
CASES = {
    "a-ls-spot-direction-sign": set(),  # item 1: not a cutoff-unit mistake
    "a-nl-normal-matrix-from-pvm": set(),  # item 2: not an attenuation or Nmatrix mistake
    "a-lt-gamma-on-output": set(),  # item 4: not a shininess mistake
    "a-lt-specular-times-ndotl": set(),  # item 5
    "a-lt-half-vector-swizzled": set(),  # item 6: not "the specular term is missing"
    "a-ls-ambient-not-attenuated": set(),  # item 7
    "a-ls-lights-zero-in-loop": {"loop-reads-one-light"},  # item 8: not attenuation or spot
    "a-lt-diffuse-uses-material-specular": {"diffuse-uses-material-specular"},  # item 10
    "a-lt-fixed-exponent-debug-uniform": {"shininess-fixed"},  # item 11: the unset switch is not the cause
    "a-ls-directional-as-point": {"directional-light-as-point"},
    "c-lo-lt-specular-times-ndotl": set(),  # through the learnopengl profile
}


def _graded(grading, name: str):
    """A corpus case's fault.toml and its result, graded in this process with the search on."""
    folder = CORPUS / name
    case = tomllib.loads((folder / "fault.toml").read_text(encoding="utf-8"))
    lab = find_lab(case["lab"])
    if case.get("interface"):
        lab = lab.with_interface(load_profile(case["interface"]), case["interface"])
    return case, grading.grade(GradingRequest.of(lab, repair_budget=BUDGET), folder)


def _checked(tmp_path, name: str):
    """A corpus case's fault.toml, the `glgrade check` run on it (a worker of its own: a gl-compat
    context) and the JSON it wrote; the run must have failed the submission, nothing else."""
    folder = CORPUS / name
    case = tomllib.loads((folder / "fault.toml").read_text(encoding="utf-8"))
    out = tmp_path / "result.json"
    run = subprocess.run([sys.executable, "-m", "grader.cli", "check", case["lab"], str(folder), "--interface",
                          case["interface"], "--repair-budget", str(BUDGET), "--json", str(out)],
                         capture_output=True, text=True, timeout=600, env={"COLUMNS": "200", "PATH": "/usr/bin:/bin"})
    assert run.returncode == 1, run.stdout + run.stderr
    return case, run, json.loads(out.read_text(encoding="utf-8"))


@pytest.mark.parametrize("name", sorted(CASES))
def test_fault_is_located_and_only_the_slip_is_named(grading, name):
    case, result = _graded(grading, name)
    faults = {(f["file"], int(f["line"])) for f in case["fault"]}
    failing = [c for c in result.checks if not c.passed]
    assert {c.id for c in failing} == set(case["failing"])
    for c in failing:
        assert c.repairs, (c.id, c.message)
        assert (c.repairs[0].file, c.repairs[0].line) in faults, (c.id, c.repairs[0], faults)
        named = {d.id for d in c.diagnoses}
        assert named <= CASES[name], (c.id, named)
        assert wording.diagnosis(c, result) == c.message
    # What the report says first about the submission is never the unset uniform (item 11).
    assert not [f for f in wording.submission_findings(result) if f.kind == "unprovided-uniform"]


def test_check_command_points_at_the_line_through_a_compatibility_profile(tmp_path):
    """glgrade check (its worker, a gl-compat context, the JSON sink): a fixed-function course's
    directional light treated as a point is located and named, and the JSON carries the repair."""
    case, run, data = _checked(tmp_path, "c-gl-lt-directional-as-point")
    failing = [c for c in data["checks"] if not c["passed"]]
    line = case["fault"][0]["line"]
    assert failing and all(c["repairs"] and c["repairs"][0]["line"] == line for c in failing), failing
    assert all(c["repairs"][0]["after"] is None and c["repairs"][0]["verified"] for c in failing)
    assert all([d["id"] for d in c["diagnoses"]] == ["directional-light-as-point"] for c in failing)
    assert f"phong.frag:{line}" in run.stdout


# Slips whose fix is written in names the search must find in the code or the interface
# (OpenGL's built-in state, a light copied into a local, a while loop), new code the
# operators write (the spot exponent, the flat qualifier), the colour lab's formulas, and
# two slips at once: case -> the names true of it.
FOUND_IN_THE_CODE = {
    "b-ls-directional-as-point": {"directional-light-as-point"},  # vec4 lp = lights[i].position
    "b-ls-spot-exponent-ignored": {"spot-exponent-ignored"},
    "a-sm-shading-not-flat": {"shading-not-flat"},
    "a-cm-srgb-gamma-2.2": {"srgb-gamma-2.2"},
    "b-cm-luminance-weights-reversed": set(),
    "a-cm-hls-channel-order": set(),
    "b-ls-compound-viewer-spot-degrees": {"viewer-mode-wrong", "spot-cutoff-degrees-as-cosine"},
}


@pytest.mark.parametrize("name", sorted(FOUND_IN_THE_CODE))
def test_fault_written_in_the_codes_own_names_is_located(grading, name):
    case, result = _graded(grading, name)
    faults = {(f["file"], int(f["line"])) for f in case["fault"]}
    failing = [c for c in result.checks if not c.passed]
    assert {c.id for c in failing} == set(case["failing"])
    located = {(r.file, r.line) for c in failing for r in c.repairs}
    assert faults <= located, (faults, located)  # every slip, compound ones too
    for c in failing:
        assert c.repairs, (c.id, c.message)
        assert {d.id for d in c.diagnoses} <= FOUND_IN_THE_CODE[name], (c.id, [d.id for d in c.diagnoses])


@pytest.mark.parametrize("name, true_names", [
    ("c-gl-lt-shininess-fixed", {"shininess-fixed"}),  # gl_FrontMaterial.shininess
    ("c-gl-nl-normal-with-w-one", set()),  # gl_NormalMatrix; the lab provides it: not "Nmatrix is unset"
])
def test_fault_in_opengls_built_in_names_is_located(tmp_path, name, true_names):
    """Through `glgrade check` (a gl-compat context needs a process of its own)."""
    case, _, data = _checked(tmp_path, name)
    failing = [c for c in data["checks"] if not c["passed"]]
    assert {c["id"] for c in failing} == set(case["failing"])
    line = case["fault"][0]["line"]
    assert all(c["repairs"] and c["repairs"][0]["line"] == line for c in failing), failing
    assert all({d["id"] for d in c["diagnoses"]} <= true_names for c in failing), failing
