"""glgrade interface LAB DIR, and check's first finding when the program misses the interface."""
import json
import subprocess
import sys
from pathlib import Path

HERE = Path(__file__).parent
LAB = HERE / "labs" / "point-light-terms"


def _glgrade(*args):
    return subprocess.run([sys.executable, "-m", "grader.cli", *map(str, args)], capture_output=True, text=True,
                          timeout=120, env={"COLUMNS": "200", "PATH": "/usr/bin:/bin"})


def test_interface_shows_a_clean_program_and_exits_0():
    run = _glgrade("interface", LAB, HERE / "shaders" / "learnopengl" / "correct", "--interface", "learnopengl")
    assert run.returncode == 0, run.stdout + run.stderr
    assert "interface learnopengl" in run.stdout and "world space" in run.stdout
    assert "camera.position" in run.stdout and "viewPos" in run.stdout
    assert "missing" not in run.stdout and "wrong-type" not in run.stdout


def test_interface_names_a_misspelt_uniform_and_exits_1():
    run = _glgrade("interface", LAB, HERE / "shaders" / "learnopengl" / "misspelt-viewpos", "--interface", "learnopengl")
    assert run.returncode == 1, run.stdout + run.stderr
    assert "viewPosition" in run.stdout and "did you mean viewPos?" in run.stdout
    assert "stays 0" in run.stdout


def test_interface_sees_built_in_state_read_under_a_profile_without_it():
    run = _glgrade("interface", LAB, HERE / "shaders" / "gl-compat" / "correct")
    assert run.returncode == 1
    assert "gl_LightSource" in run.stdout and "--interface gl-compat" in run.stdout


def test_check_reports_the_mismatch_as_its_first_finding(tmp_path):
    out = tmp_path / "r.json"
    run = _glgrade("check", LAB, HERE / "shaders" / "learnopengl" / "misspelt-viewpos", "--interface", "learnopengl",
                   "--json", out)
    assert run.returncode == 1, run.stdout + run.stderr
    result = json.loads(out.read_text())
    first = result["errors"][0]
    assert first["id"] == "interface-mismatch" and "viewPosition" in first["message"]
    verdicts = {c["id"]: c["passed"] for c in result["checks"]}
    # The view direction points at (0, 0, 0) minus the fragment: only the highlight moves.
    assert verdicts == {"ambient": True, "diffuse": True, "specular": False, "full": False, "ellipsoid": False}


def test_a_correct_program_gets_no_interface_finding(tmp_path):
    out = tmp_path / "r.json"
    run = _glgrade("check", LAB, HERE / "shaders" / "learnopengl" / "correct", "--interface", "learnopengl",
                   "--json", out)
    assert run.returncode == 0, run.stdout + run.stderr
    assert json.loads(out.read_text())["errors"] == []


def test_a_wrong_type_under_glgrades_own_interface_is_a_finding_not_a_grader_failure(tmp_path):
    correct = HERE / "shaders" / "glgrade" / "correct"
    (tmp_path / "phong.vert").write_text((correct / "phong.vert").read_text())
    frag = (correct / "phong.frag").read_text()
    assert "uniform vec4 globalAmbient;" in frag
    (tmp_path / "phong.frag").write_text(frag.replace("uniform vec4 globalAmbient;", "uniform vec3 globalAmbient;"))
    out = tmp_path / "r.json"
    run = _glgrade("check", LAB, tmp_path, "--json", out)
    assert run.returncode == 1, run.stdout + run.stderr
    result = json.loads(out.read_text())
    # glgrade's own interface is checked against the references (gl/contract.py): the program
    # cannot receive the global ambient, so it is not drawn, and the verdict says why.
    assert result["errors"][0]["id"] == "interface-mismatch"
    assert "globalAmbient" in result["errors"][0]["message"] and "vec4" in result["errors"][0]["message"]
    assert not any(c["passed"] for c in result["checks"])


def test_a_skipped_hidden_check_names_neither_its_id_nor_its_scene(tmp_path):
    lab = tmp_path / "hidden-skip"
    lab.mkdir()
    text = (HERE / "labs" / "profile-skips" / "lab.toml").read_text().replace('id = "profile-skips"', 'id = "hidden-skip"')
    text = text.replace('id = "directional"\n', 'id = "secret-sun"\nhidden = true\n')
    (lab / "lab.toml").write_text(text)
    out = tmp_path / "r.json"
    run = _glgrade("check", lab, HERE / "shaders" / "learnopengl" / "correct", "--interface", "learnopengl",
                   "--hidden", "--json", out)
    result = json.loads(out.read_text())
    notes = " ".join(result["skipped"])
    assert "a hidden check: skipped" in notes
    assert "secret-sun" not in notes and "sphere-directional" not in notes, notes
    assert run.returncode == 0, run.stdout + run.stderr  # the one check it can carry passes


def test_probing_goes_through_the_profile(tmp_path):
    # The CSC 4356-style shader without ambient, read through OpenGL's built-in state: the
    # probes change gl_FrontMaterial / gl_LightSource through glMaterial and glLight.
    out = tmp_path / "r.json"
    _glgrade("check", LAB, HERE / "shaders" / "courses" / "csc4356" / "no-ambient", "--interface", "gl-compat",
             "--json", out)
    checks = {c["id"]: c for c in json.loads(out.read_text())["checks"]}
    assert [f["kind"] for f in checks["ambient"]["findings"]] == ["black"]  # no ambient at all
    assert checks["diffuse"]["passed"] and checks["specular"]["passed"]
    # The full check was probed: the student was drawn under changed built-in state...
    assert checks["full"]["metrics"]["probe_renders"] > 0
    # ...and since the shader reads the attenuation, no probe may say it ignores it.
    assert all("attenuat" not in d["message"] for c in checks.values() for d in c["diagnoses"])


def test_interface_shows_a_course_s_spot_fall_off_and_its_inner_cone():
    """The model's name and formula, that its spot checks are graded and from which inner cone,
    and the inner cone's own uniform in the table with its encoding."""
    shaders = HERE / "shaders" / "courses" / "webglfundamentals-spot-soft" / "correct"
    run = _glgrade("interface", LAB, shaders, "--interface", HERE / "profiles" / "webglfundamentals-spot-soft.toml")
    assert run.returncode == 0, run.stdout + run.stderr
    out = " ".join(run.stdout.split())  # rich wraps the long line
    assert ("spot fall-off smoothstep: smoothstep(cos(cutoff), cos(inner), s); the reference draws the course's spots "
            "fading so, and their checks are graded (between a scene's cutoff and its inner cone, 0.75 x the cutoff "
            "where the scene gives none)") in out, run.stdout
    row = next(line for line in run.stdout.splitlines() if "light.spot_inner_cutoff" in line)
    assert "u_innerLimit" in row and "float (cosine)" in row and "ok (used)" in row, row
    # OpenGL's own fall-off is the reference's: nothing to say about it.
    plain = _glgrade("interface", LAB, HERE / "shaders" / "learnopengl" / "correct", "--interface", "learnopengl")
    assert "spot fall-off" not in plain.stdout
