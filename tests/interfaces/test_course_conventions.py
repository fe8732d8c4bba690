"""Shaders written in the conventions of real courses, each graded through a profile.

Every shader here is our own, written in the style of a course whose public
shaders were read (docs/interface.md, "Interface profiles", lists the
repositories).  The expected verdicts are what a reading of each shader
says: a correct one passes every term; a faulty one fails exactly the terms
its one mistake touches.
"""
from pathlib import Path

import pytest

from grader.io.labs import load_lab
from grader.io.profiles import with_interface
from grader.isolation.sandbox import grade_in_child
from grader.model.request import GradingRequest, WorkerLimits

HERE = Path(__file__).parent
SHADERS = HERE / "shaders"
TERMS = ("ambient", "diffuse", "specular", "full")
ALL = dict.fromkeys(TERMS, True)
SPECULAR_WRONG = {"ambient": True, "diffuse": True, "specular": False, "full": False}


def _scene(name: str) -> str:
    local = HERE / "scenes" / f"{name}.toml"
    return str(local) if local.is_file() else name


def _profile(name: str) -> str:
    local = HERE / "profiles" / f"{name}.toml"
    return str(local) if local.is_file() else name


CASES = [
    # (shaders, profile, scene, verdicts)
    ("learnopengl/phong-reflect", "learnopengl", "sphere-point", SPECULAR_WRONG),
    # WebGL 2 (GLSL ES 3.00) written the LearnOpenGL way.
    ("courses/webgl2-learnopengl/correct", "learnopengl", "sphere-point", ALL),
    ("courses/csc4356/correct", "gl-compat", "sphere-point", ALL),
    ("courses/csc4356/no-ambient", "gl-compat", "sphere-point",
     {"ambient": False, "diffuse": True, "specular": True, "full": False}),
    ("courses/jku-webgl/correct", "webgl-structs", "nonuniform-scale", ALL),
    ("courses/jku-webgl/phong-reflect", "webgl-structs", "nonuniform-scale", SPECULAR_WRONG),
    ("courses/angel-webgl/correct", "webgl-products", "nonuniform-scale", ALL),
    ("courses/angel-desktop/correct", "webgl-products", "nonuniform-scale", ALL),
    ("courses/cse167x/correct", "cse167x", "two-coloured-points", ALL),
    # Only light 0 is summed: what light 1 adds is missing from every term it lights.
    ("courses/cse167x/first-light-only", "cse167x", "two-coloured-points",
     {"ambient": True, "diffuse": False, "specular": False, "full": False}),
    ("courses/calpoly-471/correct", "calpoly-471", "white-point", ALL),
    ("courses/calpoly-pmv/correct", "calpoly-pmv", "white-sun", ALL),
    ("courses/calpoly-pmv/phong-reflect", "calpoly-pmv", "white-sun", SPECULAR_WRONG),
]


def _lab(tmp_path: Path, scene: str) -> Path:
    lab = tmp_path / "course-terms"
    lab.mkdir()
    checks = "".join(f"""
[[checks]]
id = "{term}"
points = 1
program = "phong"
scene = "{scene}"
term = "{term}"
""" for term in TERMS)
    (lab / "lab.toml").write_text(f"""id = "course-terms"
files = ["phong.vert", "phong.frag"]

[[programs]]
name = "phong"
vertex = "phong.vert"
fragment = "phong.frag"
reference = "phong"
{checks}""")
    return lab


@pytest.mark.parametrize("shaders, profile, scene, expected", CASES, ids=[c[0] for c in CASES])
def test_a_course_convention_graded_through_its_profile(tmp_path, shaders, profile, scene, expected):
    lab = with_interface(load_lab(_lab(tmp_path, _scene(scene))), _profile(profile))
    result = grade_in_child(GradingRequest.of(lab, diagnose=False, limits=WorkerLimits(timeout=120)), SHADERS / shaders)
    assert not result.errors, result.errors
    assert not [s for s in result.skipped if "skipped:" in s], result.skipped
    assert {c.id: c.passed for c in result.checks} == expected, [c.message for c in result.checks]
