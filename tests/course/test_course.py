"""A teacher's own course: glgrade init, --course / GLGRADE_ROOT, glgrade validate, and the
rule that a check comparing too few pixels is the lab's fault, never a pass."""
from __future__ import annotations

import json
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

pytestmark = pytest.mark.slow
ROOT = Path(__file__).resolve().parents[2]
EXAMPLE = ROOT / "examples" / "submissions" / "phong-correct"
LINE = re.compile(r"^(?P<file>[^:]+): (?P<key>[^:]+): (?P<why>.+)$")
# validate's report (stdout): problem lines, a status line per lab ("id: ok (...)", "id: 2 problems",
# "id: did not load (...)"), scene warnings ("warning: ...", not counted) and the summary ("validated ...").
STATUS = re.compile(r"^[a-z0-9-]+: (ok \(|\d+ problems?$|did not load \()|^validated |^warning: ")


def problem_lines(stdout: str) -> list[str]:
    lines = [line for line in stdout.strip().splitlines() if not STATUS.match(line)]
    assert all(LINE.match(line) for line in lines), lines
    return lines


def glgrade(*args, env=None, cwd=None) -> subprocess.CompletedProcess:
    full = {k: v for k, v in os.environ.items() if k != "GLGRADE_ROOT"}
    full.update(env or {})
    return subprocess.run([sys.executable, "-m", "grader.cli", *map(str, args)], capture_output=True, text=True,
                          env=full, cwd=cwd or ROOT, timeout=300)


@pytest.fixture(scope="module")
def course(tmp_path_factory) -> Path:
    folder = tmp_path_factory.mktemp("c") / "course"
    proc = glgrade("init", folder, "--lab", "matte-sphere")
    assert proc.returncode == 0, proc.stderr
    return folder


def test_init_writes_a_course_and_refuses_a_used_folder(course, tmp_path):
    for rel in ("README.md", "labs/matte-sphere/lab.toml", "labs/matte-sphere/README.md",
                "labs/matte-sphere/starter/phong.vert", "scenes/course-sphere.toml",
                "reference_shaders/mutants/catalogue.toml"):
        assert (course / rel).is_file(), rel
    assert "--course" in (course / "README.md").read_text()
    (tmp_path / "used").mkdir()
    (tmp_path / "used" / "notes.txt").write_text("mine")
    proc = glgrade("init", tmp_path / "used")
    assert proc.returncode == 2 and "not an empty folder" in proc.stderr
    assert (tmp_path / "used" / "notes.txt").read_text() == "mine"


@pytest.mark.parametrize("how", ["option", "environment"])
def test_the_course_comes_first_and_the_built_in_labs_stay(course, how):
    args, env = (("--course", course), {}) if how == "option" else ((), {"GLGRADE_ROOT": str(course)})
    proc = glgrade(*args, "labs", env=env)
    assert proc.returncode == 0, proc.stderr
    assert "matte-sphere" in proc.stdout and "lighting-terms" in proc.stdout
    assert "course" in proc.stdout and "built-in" in proc.stdout
    graded = glgrade(*args, "check", "matte-sphere", EXAMPLE, env=env)
    assert graded.returncode == 0 and "5/5 points" in graded.stdout, graded.stdout + graded.stderr


def test_not_a_course_folder_is_refused(tmp_path):
    proc = glgrade("--course", tmp_path, "labs")
    assert proc.returncode == 2 and "not a course folder" in proc.stderr


def test_a_fresh_course_validates(course):
    proc = glgrade("--course", course, "validate")
    assert proc.returncode == 0, proc.stdout + proc.stderr
    # The report is stdout's (validate > log keeps it); nothing is an error.
    assert "matte-sphere: ok" in proc.stdout and proc.stderr == "", proc.stderr
    assert problem_lines(proc.stdout) == []
    assert proc.stdout.strip().splitlines()[-1].startswith("validated 1 lab and the scenes in ")
    assert proc.stdout.strip().endswith(": 1 ok; no problems")


def _broken_course(course: Path, tmp_path: Path) -> Path:
    """A copy of the course with one lab whose checks are broken in the ways a teacher breaks them."""
    broken = tmp_path / "broken"
    subprocess.run(["cp", "-r", str(course), str(broken)], check=True)
    scene = (broken / "scenes" / "course-sphere.toml").read_text()
    away = scene.replace('name = "course-sphere"', 'name = "looks-away"').replace(
        "target = [0.0, 0.0, 0.0]", "target = [0.0, 0.4, 9.0]")
    (broken / "scenes" / "looks-away.toml").write_text(away)
    dark = scene.replace('name = "course-sphere"', 'name = "no-attenuation"')
    dark = dark[:dark.index("[[lights]]")] + (
        '[[lights]]\ntype = "point"\nposition = [0.0, 0.0, 3.0]\ndiffuse = [1.0, 1.0, 1.0]\n'
        "constant_attenuation = 0.0\nlinear_attenuation = 0.0\nquadratic_attenuation = 0.0\n\n"
    ) + dark[dark.index("[[objects]]"):]
    (broken / "scenes" / "no-attenuation.toml").write_text(dark)
    lab = broken / "labs" / "matte-sphere" / "lab.toml"
    text = lab.read_text().replace(
        'mutants = ["diffuse-not-clamped", "specular-phong-reflect", "light-direction-flipped"]',
        'mutants = ["diffuse-not-clamped", "emission-missing"]')  # no check shows emission
    text = text.replace('scene = "course-sphere"\nterm = "specular"', 'scene = "looks-away"\nterm = "specular"')
    text = text.replace('scene = "course-sphere"\nterm = "full"', 'scene = "no-attenuation"\nterm = "full"')
    lab.write_text(text)
    return broken


def test_validate_names_each_broken_check_as_file_key_why(course, tmp_path):
    broken = _broken_course(course, tmp_path)
    proc = glgrade("validate", "--course", broken)
    assert proc.returncode == 1
    parsed = [LINE.match(line) for line in problem_lines(proc.stdout)]
    by_key = {m["key"]: m["why"] for m in parsed if m["file"].endswith("labs/matte-sphere/lab.toml")}
    assert "checks[1].scene" in by_key and "looks-away leaves 0 pixels" in by_key["checks[1].scene"]
    assert "checks[2].scene" in by_key and "no-attenuation leaves" in by_key["checks[2].scene"]
    # every scene file of the course is proved too, used by a lab or not
    scene_files = {Path(m["file"]).name: m["key"] for m in parsed if not m["file"].endswith("lab.toml")}
    # each under its scene's name, not a placeholder key
    assert scene_files == {"looks-away.toml": "scene looks-away", "no-attenuation.toml": "scene no-attenuation"}
    # the reference problems stop validation before mistakes are tried; with the scenes mended:
    lab = broken / "labs" / "matte-sphere" / "lab.toml"
    lab.write_text(lab.read_text().replace('"looks-away"', '"course-sphere"').replace('"no-attenuation"',
                                                                                       '"course-sphere"'))
    for name in ("looks-away", "no-attenuation"):
        (broken / "scenes" / f"{name}.toml").unlink()
    proc = glgrade("validate", "--course", broken)
    assert proc.returncode == 1
    (line,) = problem_lines(proc.stdout)
    assert LINE.match(line)["key"] == "mutants[1]" and "'emission-missing' passes every check" in line


def test_validate_catches_unknown_mistakes_and_missing_references(course, tmp_path):
    broken = tmp_path / "typos"
    subprocess.run(["cp", "-r", str(course), str(broken)], check=True)
    lab = broken / "labs" / "matte-sphere" / "lab.toml"
    lab.write_text(lab.read_text().replace('"diffuse-not-clamped"', '"diffuse-not-clamp"')
                   .replace('reference = "phong"', 'reference = "toon"'))
    # Every name of the lab file that does not resolve is reported at once, file: key: why each.
    proc = glgrade("validate", "matte-sphere", env={"GLGRADE_ROOT": str(broken)})
    assert proc.returncode == 1
    mutant, reference = problem_lines(proc.stdout)
    assert LINE.match(reference) and "programs[0].reference: no reference shader toon.vert" in reference
    assert LINE.match(mutant) and "mutants[0]" in mutant and "'diffuse-not-clamp'" in mutant
    lab.write_text(lab.read_text().replace('reference = "toon"', 'reference = "phong"'))
    proc = glgrade("validate", "matte-sphere", env={"GLGRADE_ROOT": str(broken)})
    assert proc.returncode == 1
    (line,) = problem_lines(proc.stdout)
    assert LINE.match(line) and "mutants[0]" in line and "'diffuse-not-clamp'" in line


def test_a_catalogue_that_is_not_toml_is_the_labs_fault_before_anyone_is_graded(course, tmp_path):
    """The worker reads the catalogue only when a diagnosis needs it; loading the lab says a
    broken one first, so no passing student is graded before a failing one finds it."""
    broken = tmp_path / "bad-catalogue"
    subprocess.run(["cp", "-r", str(course), str(broken)], check=True)
    catalogue = broken / "reference_shaders" / "mutants" / "catalogue.toml"
    catalogue.write_text(catalogue.read_text() + "\n[[mutant]\nid = \"x\"\n")
    proc = glgrade("--course", broken, "check", "matte-sphere", EXAMPLE)
    assert proc.returncode == 2, proc.stdout + proc.stderr  # the lab's fault: nothing graded
    assert "catalogue.toml" in proc.stderr and "not valid TOML" in proc.stderr, proc.stderr
    assert "points" not in proc.stdout
    proc = glgrade("--course", broken, "validate", "matte-sphere")
    assert proc.returncode == 1, proc.stdout + proc.stderr
    (line,) = problem_lines(proc.stdout)
    assert LINE.match(line) and line.split(":")[0].endswith("catalogue.toml") and "line 13" in line


def test_a_check_with_nothing_to_compare_is_never_a_pass(course, tmp_path):
    """At grading time the starter and a correct shader both get a lab-error verdict, not points."""
    broken = _broken_course(course, tmp_path)
    for submission in (EXAMPLE, broken / "labs" / "matte-sphere" / "starter"):
        out = tmp_path / "r.json"
        proc = glgrade("--course", broken, "check", "matte-sphere", submission, "--json", out)
        assert proc.returncode == 1, proc.stdout + proc.stderr
        result = json.loads(out.read_text())
        checks = {c["id"]: c for c in result["checks"]}
        assert not checks["specular"]["passed"] and checks["specular"]["score"] == 0
        assert not checks["sum"]["passed"]
        assert "fault of the lab" in checks["specular"]["message"]
        (verdict,) = [v for v in result["errors"] if v["id"] == "lab-error"]
        assert "specular (scene looks-away" in verdict["message"] and "sum (scene no-attenuation" in verdict["message"]


def test_builtin_labs_validate():
    """The shipped labs pass their own validation (the same proof tests/grading makes check by check)."""
    proc = glgrade("validate", "lighting-terms", "colour-models")
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert "lighting-terms: ok" in proc.stdout and "colour-models: ok" in proc.stdout
    assert proc.stdout.strip().splitlines()[-1] == "validated 2 labs: 2 ok; no problems"


def test_validate_counts_every_lab_flags_what_students_lack_and_keeps_the_report_on_stdout(course, tmp_path):
    """A second lab that does not load is counted and named; a lab without its README.md or
    with a starter/ lacking one of its files is flagged (the grader needs neither, students do)."""
    broken = tmp_path / "two-labs"
    subprocess.run(["cp", "-r", str(course), str(broken)], check=True)
    lab = broken / "labs" / "matte-sphere"
    (lab / "README.md").unlink()
    (lab / "starter" / "phong.frag").unlink()
    other = broken / "labs" / "half-written"
    other.mkdir()
    (other / "lab.toml").write_text((lab / "lab.toml").read_text().replace(
        'id = "matte-sphere"', 'id = "half-written"').replace('scene = "course-sphere"', 'scene = "course-spere"'))
    log = tmp_path / "log.txt"
    with log.open("w") as out:  # validate > log: the whole report lands in the file
        proc = subprocess.run([sys.executable, "-m", "grader.cli", "validate", "--course", str(broken)],
                              stdout=out, stderr=subprocess.PIPE, text=True, cwd=ROOT, timeout=300,
                              env={k: v for k, v in os.environ.items() if k != "GLGRADE_ROOT"})
    assert proc.returncode == 1 and proc.stderr == "", proc.stderr
    report = log.read_text()
    by_key = {(Path(m["file"]).name, m["key"]): m["why"] for m in map(LINE.match, problem_lines(report))}
    assert by_key[("matte-sphere", "README.md")].startswith("missing: the students' assignment")
    assert by_key[("matte-sphere", "starter/phong.frag")].startswith("missing")
    assert ("matte-sphere", "starter/phong.vert") not in by_key
    assert any(f == "lab.toml" and "course-spere" in why and "did you mean" in why for (f, _), why in by_key.items())
    assert "half-written: did not load (3 problems)" in report.splitlines()
    assert "matte-sphere: 2 problems" in report.splitlines()
    assert report.strip().splitlines()[-1] == (
        f"validated 2 labs and the scenes in {broken.resolve() / 'scenes'}: 0 ok, 1 did not load (half-written), "
        "1 with problems (matte-sphere); 5 problems")


def test_init_writes_a_colour_course_its_kind_gives(tmp_path):
    folder = tmp_path / "colours"
    proc = glgrade("init", folder, "--lab", "my-colours", "--kind", "colour")
    assert proc.returncode == 0, proc.stderr
    assert (folder / "labs" / "my-colours" / "starter" / "colour.glsl").is_file()
    listed = glgrade("--course", folder, "labs")
    assert listed.returncode == 0 and "my-colours" in listed.stdout, listed.stderr
    refused = glgrade("init", tmp_path / "other", "--kind", "toon")
    assert refused.returncode == 2 and "of kind 'lighting' or 'colour'" in refused.stderr
