"""glgrade init --profile: a single-light course gets the lighting-terms lab on scenes it can
be given, validate proves it, and a correct student of that course gets nearly every point
graded; glgrade interface shows what the profile additions do."""
from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

HERE = Path(__file__).parent
PROFILE = HERE / "profiles" / "learnopengl-materials.toml"
STUDENT = HERE / "shaders" / "courses" / "learnopengl-materials" / "correct"


def _glgrade(*args, course=None):
    env = {"COLUMNS": "200", "PATH": "/usr/bin:/bin", "GLGRADE_CACHE_DIR": os.environ.get("GLGRADE_CACHE_DIR", "")}
    pre = ["--course", str(course)] if course else []
    return subprocess.run([sys.executable, "-m", "grader.cli", *pre, *map(str, args)], capture_output=True, text=True,
                          timeout=300, env=env)


def test_a_single_light_course_gets_the_lab_on_scenes_it_can_be_given(tmp_path):
    course = tmp_path / "course"
    made = _glgrade("init", course, "--profile", PROFILE)
    assert made.returncode == 0, made.stdout + made.stderr
    assert "lighting-terms: 14 of 15 points graded through the profile (93 %)" in made.stdout
    assert "emission (1 point) is still not graded" in made.stdout
    assert "mistake attenuation-missing left out (no check of the adapted scenes shows it)" in made.stdout
    scene = (course / "scenes" / "sphere-directional-learnopengl-materials.toml").read_text()
    assert 'type = "point"' in scene and "made to fit an interface profile by glgrade init" in scene
    proved = _glgrade("validate", course=course)
    assert proved.returncode == 0 and "lighting-terms: ok" in proved.stdout, proved.stdout + proved.stderr
    out = tmp_path / "course.json"
    run = _glgrade("check", "lighting-terms", STUDENT, "--json", out, "--hidden", course=course)
    result = json.loads(out.read_text())
    assert run.returncode == 0 and result["score"] == result["max_score"] == 14, run.stdout + run.stderr
    assert result["max_score"] >= 0.8 * 15  # the floor: 80 % of the lab's points


def test_validate_says_what_a_labs_profile_cannot_carry():
    from dataclasses import replace

    from grader.commands.course import _interface_notes
    from grader.io.labs import find_lab
    from grader.io.profiles import load_profile

    # Through the built-in lab this profile can carry nothing: every scene is directional,
    # attenuated or emissive.
    lab = replace(find_lab("lighting-terms"), interface=load_profile(str(PROFILE)))
    notes = _interface_notes(lab)
    assert notes[0].startswith("checks[0] (ambient, 2 points): skipped for every student: light 0 of scene")
    assert notes[-1].startswith("interface 'learnopengl-materials' grades 0 of the lab's 15 points")
    assert "--profile learnopengl-materials" in notes[-1]
    assert _interface_notes(replace(lab, interface=load_profile("glgrade"))) == ()


def test_interface_shows_the_additions():
    lab = HERE / "labs" / "point-light-terms"
    run = _glgrade("interface", lab, HERE / "shaders" / "courses" / "threejs-shadermaterial" / "correct",
                   "--interface", HERE / "profiles" / "threejs-shadermaterial.toml")
    assert run.returncode == 0, run.stdout + run.stderr
    out = run.stdout
    assert "puts before every vertex file (as the course's application does): #version 300 es" in out
    assert "sets ambientLightColor = [0.0, 0.0, 0.0] on every draw" in out
    assert "sampler2D (a 1x1 white texture)" in out and "1x1 white texture" in out.split("envMap", 1)[1]
    assert "the vertex prelude" in out  # modelViewMatrix is declared by the prelude, not the file
    assert "stays 0" not in out


def test_what_the_interface_command_says_of_each_addition():
    from grader.commands.interface import profile_lines, uploaded_as
    from grader.io.labs import find_lab
    from grader.io.profiles import load_profile

    typed = load_profile(str(HERE / "profiles" / "digipen-typed.toml"))
    assert uploaded_as(typed.binding("light.type")) == "int (directional = 0, point = 1)"
    assert any(line.startswith("assumes light_model.local_viewer = true (inferred") for line in profile_lines(typed, None))
    engine = load_profile(str(HERE / "profiles" / "engine-default.toml"))
    assert uploaded_as(engine.binding("light.position")) == "vec4 (a point; w is not read, fed 1: point lights only)"
    assert uploaded_as(engine.binding("light.attenuation")) == "vec3 (kc, kl, kq)"
    guide = load_profile(str(HERE / "profiles" / "webgl-guide.toml"))
    assert uploaded_as(guide.binding("attribute.color")) == "vec4 ([1.0, 1.0, 1.0, 1.0] at every vertex)"
    assert uploaded_as(guide.binding("attribute.normal")) == "vec4 (w = 0)"
    two = load_profile(str(HERE / "profiles" / "learnopengl-two-chapters.toml"))
    assert "program gouraud reads the names of [programs.gouraud]" in profile_lines(two, None)
    one = load_profile(str(HERE / "profiles" / "learnopengl-one-colour.toml"))
    assert any(line.startswith("assumes material.ambient = material.diffuse") for line in profile_lines(one, None))
    soft = load_profile(str(HERE / "profiles" / "learnopengl-spot-soft.toml"))
    assert uploaded_as(soft.binding("light.spot_inner_cutoff")) == "float (cosine)"
    assert any(line.startswith("spot fall-off linear-cosine: clamp((s - cos(cutoff))")
               and "their checks are graded (between a scene's cutoff and its inner cone, 0.75 x" in line
               for line in profile_lines(soft, None))
    assert not any("fall-off" in line for line in profile_lines(typed, None))  # OpenGL's, the reference's
    # A compatibility context always has gl_NormalMatrix: the normals lab cannot withhold it.
    said = profile_lines(load_profile("gl-compat"), find_lab("normals"))
    assert any("gl_NormalMatrix" in line and "cannot do" in line for line in said)
    assert not any("gl_NormalMatrix" in line for line in profile_lines(load_profile("gl-compat"),
                                                                       find_lab("lighting-terms")))
