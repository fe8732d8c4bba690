"""Real courses' conventions that the profile format could not carry before (issue 20), graded unedited.

Every shader under shaders/courses/ named here is our own, written in the convention
of the public course code its profile's header names (docs/interface.md, "Real
courses' shaders read", lists them): a Czech course's comments saved as Windows-1250,
a per-light int type, a vec4 normal fed w = 0, a vertex colour, an ambient that is a
fraction of the light colour or none, attenuation as one vec3, two programs of one lab
with different names, a prelude the course's application puts before every file
(three.js ShaderMaterial), textures multiplied into the material (a sampler2D and a
samplerCube side by side), a spot cone in radians, a spot's own fall-off (a hard edge, a
linear ramp and a smoothstep between two cones, each drawn so by the reference and
graded, and a wrong fade failing: the cones swapped, a hard edge at either cone), a
material whose ambient colour is its diffuse one, a vec4 light position always read as a
point, and a float's f suffix that GLSL ES 1.00 lacks.  The expected verdicts are what a
reading of each shader says; every job is graded by one real worker process, as check and
batch grade.
"""
from __future__ import annotations

import re
from pathlib import Path

import pytest

from grader.io.labs import load_lab
from grader.io.profiles import with_interface
from grader.isolation.executor import Job, LocalProcessExecutor
from grader.model.request import GradingRequest, WorkerLimits

HERE = Path(__file__).parent
SHADERS = HERE / "shaders" / "courses"
TERMS = ("ambient", "diffuse", "specular", "full")


def _scene(name: str) -> str:
    local = HERE / "scenes" / f"{name}.toml"
    return str(local) if local.is_file() else name


def _lab(root: Path, name: str, scene: str, programs=("phong",)) -> Path:
    lab = root / name
    lab.mkdir()
    files = [f"{p}.{ext}" for p in programs for ext in ("vert", "frag")]
    text = f'id = "{name}"\nfiles = {files!r}\n'.replace("'", '"')
    for p in programs:
        text += f'\n[[programs]]\nname = "{p}"\nvertex = "{p}.vert"\nfragment = "{p}.frag"\nreference = "{p}"\n'
    for p in programs:
        for term in TERMS:
            check = term if len(programs) == 1 else f"{p}-{term}"
            text += f'\n[[checks]]\nid = "{check}"\npoints = 1\nprogram = "{p}"\nscene = "{_scene(scene)}"\nterm = "{term}"\n'
    (lab / "lab.toml").write_text(text)
    return lab


ALL = dict.fromkeys(TERMS, True)
# (case, shaders, profile, scene, programs, verdicts; a check left out is skipped with its note)
CASES = [
    ("vsb-pg2", "vsb-pg2/correct", "vsb-pg2", "white-lamp", ("phong",), ALL),
    ("digipen-typed", "digipen-typed/correct", "digipen-typed", "two-lights-torus", ("phong",), ALL),
    # The kinds swapped: directional light used as a point, point light as a direction.
    ("digipen-type-swapped", "digipen-typed/light-type-swapped", "digipen-typed", "two-lights-torus", ("phong",),
     {"ambient": True, "diffuse": False, "specular": False, "full": False}),
    ("dtu-vec4-normal", "dtu-vec4-normal/correct", "dtu-vec4-normal", "white-lamp-ball", ("phong",), ALL),
    ("webgl-guide", "webgl-guide/correct", "webgl-guide", "white-point", ("gouraud",), ALL),
    # 0.0f, which GLSL ES 1.00 has not and Mesa compiles: graded as written, and a note.
    ("float-suffix", "webgl-guide/float-suffix", "webgl-guide", "white-point", ("gouraud",), ALL),
    ("threejs", "threejs-shadermaterial/correct", "threejs-shadermaterial", "white-lamp", ("phong",),
     {"diffuse": True, "specular": True, "full": True}),
    ("engine-spot", "engine-default/correct", "engine-default", "spotlight-plane", ("phong",), ALL),
    ("engine-point", "engine-default/correct", "engine-default", "sphere-point", ("phong",), ALL),
    # The engine's own way: the ambient product outside the attenuation and the cone.
    ("engine-ambient", "engine-default/ambient-not-attenuated", "engine-default", "spotlight-plane", ("phong",),
     {"ambient": False, "diffuse": True, "specular": True, "full": False}),
    ("spot-radians", "webgl-spot-radians/correct", "webgl-spot-radians", "white-spot", ("phong",),
     {"diffuse": True, "specular": True, "full": True}),
    # cos(radians(cutoff)) of a cutoff already in radians: a far narrower cone.
    ("spot-degrees", "webgl-spot-radians/cone-in-degrees", "webgl-spot-radians", "white-spot", ("phong",),
     {"diffuse": False, "specular": False, "full": False}),
    # A hard-edged spot (no fade) is the reference's spot with exponent 0 as it is, and the
    # reference draws a hard edge where the scene's spot has an exponent.
    ("hard-spot", "webglfundamentals-spot/correct", "webglfundamentals-spot", "white-hard-spot", ("phong",),
     {"diffuse": True, "specular": True, "full": True}),
    ("hard-spot-cosine-twice", "webglfundamentals-spot/cone-as-angle", "webglfundamentals-spot", "white-hard-spot",
     ("phong",), {"diffuse": False, "specular": False, "full": False}),
    ("hard-spot-exponent", "webglfundamentals-spot/correct", "webglfundamentals-spot", "white-spot", ("phong",),
     {"diffuse": True, "specular": True, "full": True}),
    # A soft fade, drawn by the reference between the scene's cutoff and an inner cone: 3/4 of
    # the cutoff on spotlight-plane (which has none), white-soft-spot's own 15 degrees.  The
    # cones swapped light the floor outside the cone and darken it inside (ambient included:
    # LearnOpenGL fades every term); a hard edge at the inner cone is too dark in the band, by
    # up to 2.5/255 of this light's faint ambient (within the tolerance), and a hard edge at the
    # outer cone (webglfundamentals) too bright there.
    ("soft-spot", "learnopengl-spot-soft/correct", "learnopengl-spot-soft", "spotlight-plane", ("phong",), ALL),
    ("soft-spot-swapped", "learnopengl-spot-soft/cones-swapped", "learnopengl-spot-soft", "spotlight-plane",
     ("phong",), dict.fromkeys(TERMS, False)),
    ("soft-spot-hard-edge", "learnopengl-spot-soft/hard-edge", "learnopengl-spot-soft", "spotlight-plane",
     ("phong",), {"ambient": True, "diffuse": False, "specular": False, "full": False}),
    ("smoothstep-spot", "webglfundamentals-spot-soft/correct", "webglfundamentals-spot-soft", "white-soft-spot",
     ("phong",), {"diffuse": True, "specular": True, "full": True}),
    ("smoothstep-spot-no-fade", "webglfundamentals-spot-soft/fade-missing", "webglfundamentals-spot-soft",
     "white-soft-spot", ("phong",), {"diffuse": False, "specular": False, "full": False}),
    ("learnopengl-basic", "learnopengl-basic/correct", "learnopengl-basic", "white-lamp", ("phong",), ALL),
    # One object colour for ambient and diffuse: every term on a scene whose material is so; on jade
    # (ambient not its diffuse) the full check is skipped, the isolated terms graded.  The slip
    # (light.ambient * light.diffuse) is black where the lights' diffuse is off and adds white
    # ambient where the specular check's material has no colour to multiply it.
    ("one-colour", "learnopengl-one-colour/correct", "learnopengl-one-colour", "one-colour-lamp", ("phong",), ALL),
    ("one-colour-jade", "learnopengl-one-colour/correct", "learnopengl-one-colour", "white-lamp", ("phong",),
     {"ambient": True, "diffuse": True, "specular": True}),
    ("one-colour-slip", "learnopengl-one-colour/ambient-from-light-colour", "learnopengl-one-colour",
     "one-colour-lamp", ("phong",), {"ambient": False, "diffuse": True, "specular": False, "full": False}),
    ("two-chapters", "learnopengl-two-chapters/correct", "learnopengl-two-chapters", "white-lamp",
     ("phong", "gouraud"), {f"{p}-{t}": True for p in ("phong", "gouraud") for t in TERMS}),
]


def _unfed_colour_profile(root: Path) -> Path:
    """webgl-guide without its vertex colour: a_Color is then never fed and reads (0, 0, 0, 1)."""
    text = (HERE / "profiles" / "webgl-guide.toml").read_text()
    path = root / "webgl-guide-no-colour.toml"
    path.write_text(re.sub(r"(?m)^color = .*\n", "", text).replace('name = "webgl-guide"', 'name = "no-colour"'))
    return path


@pytest.fixture(scope="module")
def graded(tmp_path_factory):
    root = tmp_path_factory.mktemp("course-additions")
    jobs = []
    for case, shaders, profile, scene, programs, _ in CASES:
        lab = with_interface(load_lab(_lab(root, case, scene, programs)), str(HERE / "profiles" / f"{profile}.toml"))
        jobs.append(Job(case, SHADERS / shaders, GradingRequest.of(lab, include_hidden=False, diagnose=False)))
    unfed = with_interface(load_lab(_lab(root, "unfed-colour", "white-point", ("gouraud",))),
                           str(_unfed_colour_profile(root)))
    jobs.append(Job("unfed-colour", SHADERS / "webgl-guide" / "correct", GradingRequest.of(unfed, include_hidden=False, diagnose=False)))
    # One slip graded with its diagnosis too: what it says of the fade must be true of the shader.
    hard = with_interface(load_lab(_lab(root, "hard-edge-diagnosed", "spotlight-plane")),
                          str(HERE / "profiles" / "learnopengl-spot-soft.toml"))
    jobs.append(Job("hard-edge-diagnosed", SHADERS / "learnopengl-spot-soft" / "hard-edge",
                    GradingRequest.of(hard, include_hidden=False, diagnose=True)))
    results = {}
    LocalProcessExecutor(jobs=1, limits=WorkerLimits(timeout=240)).map(jobs, lambda job,
                         r: results.__setitem__(job.student, r))
    return results


@pytest.mark.parametrize("case, shaders, profile, scene, programs, expected", CASES, ids=[c[0] for c in CASES])
def test_a_course_convention_is_graded_unedited(graded, case, shaders, profile, scene, programs, expected):
    result = graded[case]
    assert not result.errors, [(e.id, e.message) for e in result.errors]
    assert {c.id: c.passed for c in result.checks} == expected, [(c.id, c.message) for c in result.checks]
    skipped = [s for s in result.skipped if ": skipped: " in s]
    assert len(skipped) == len(TERMS) * len(programs) - len(expected), skipped
    # A skipped check says why, in the course's terms: ambient, which the course has none of, or
    # a full check whose material has two colours where the course's has one.
    assert all((s.startswith("ambient: skipped: ") and "no ambient light" in s)
               or (s.startswith("full: skipped: ") and "one colour for both" in s) for s in skipped), skipped


def test_a_spot_fade_the_reference_draws_for_a_course_says_its_cones(graded):
    """Each graded spot check notes the fade it was drawn with, and from which inner cone."""
    said = {case: [s for s in graded[case].skipped if "the spot fades as interface" in s]
            for case in ("soft-spot", "smoothstep-spot", "hard-spot-exponent", "hard-spot")}
    assert said["soft-spot"] == [
        "light 0: the spot fades as interface 'learnopengl-spot-soft' says, clamp((s - cos(cutoff)) / (cos(inner) - "
        "cos(cutoff)), 0, 1) (spot_falloff = 'linear-cosine'), from its cutoff of 25 degrees to an inner cone of "
        "18.75 degrees (0.75 x the cutoff: the scene gives no inner cone), for reference and student alike "
        "(in ambient, diffuse, specular, full)"], said
    assert len(said["smoothstep-spot"]) == 1 and "an inner cone of 15 degrees (the scene's)" in said["smoothstep-spot"][0]
    assert len(said["hard-spot-exponent"]) == 1 and "1 inside the cutoff, 0 outside (spot_falloff = 'hard-edge')" \
        in said["hard-spot-exponent"][0]
    assert said["hard-spot"] == []  # exponent 0: OpenGL's spot is the course's as it is


def test_a_wrong_fade_fails_saying_where_and_what(graded):
    """Each wrong fade fails with the difference it makes; the diagnosis of a hard edge at the
    inner cone names the outer cone, which that shader never reads."""
    # (case, which way the slip is off: a fade missing at the outer cone leaves the band lit, one
    # at the inner cone leaves it dark, the cones swapped light the floor outside the cone)
    for case, way in (("soft-spot-swapped", "brighter"), ("soft-spot-hard-edge", "darker"),
                      ("smoothstep-spot-no-fade", "brighter")):
        failed = [c for c in graded[case].checks if not c.passed and c.id != "ambient"]
        assert failed and all("differs from the reference on " in c.message and c.metrics["max_error"] > 0.1
                              and f"; yours is {way} " in c.message for c in failed), (case, [c.message for c in failed])
    checks = {case: {c.id: c for c in graded[case].checks}
              for case in ("soft-spot-swapped", "soft-spot-hard-edge", "hard-edge-diagnosed")}
    ambient = checks["soft-spot-swapped"]["ambient"]  # LearnOpenGL's fade multiplies the ambient too
    assert not ambient.passed and "yours is brighter" in ambient.message, ambient.message
    # The band is a ring between the cones: a hard edge at either cone is wrong there only, the
    # cones swapped wrong nearly everywhere the floor is lit or should be.
    band = checks["soft-spot-hard-edge"]["diffuse"].metrics["bad_fraction"]
    swapped = checks["soft-spot-swapped"]["diffuse"].metrics["bad_fraction"]
    assert 0.02 < band < 0.3 and swapped > 0.9, (band, swapped)
    diffuse = checks["hard-edge-diagnosed"]["diffuse"]
    assert not diffuse.passed and "does not change with the spot cutoff (light.outerCutOff)" in diffuse.message, \
        diffuse.message


def test_windows_1250_comments_cost_nothing_and_are_said_once_per_file(graded):
    notes = [s for s in graded["vsb-pg2"].skipped if "not UTF-8" in s]
    assert len(notes) == 2 and all("costs nothing" in n for n in notes), notes
    assert notes[0].startswith("phong.vert: comments on lines 2, ") and "Windows-1250" in notes[0]


def test_a_float_suffix_that_glsl_es_1_has_not_costs_nothing_and_is_said_once(graded):
    notes = [s for s in graded["float-suffix"].skipped if "f suffix" in s]
    assert notes == ["gouraud.vert: 0.0f and 2 more numbers like it on lines 29, 31: the f suffix is not valid "
                     "GLSL ES 1.00 (it came in GLSL ES 3.00), so some drivers refuse the file as a compile error; "
                     "this one accepted it and it costs nothing here; write 0.0 to be portable"], notes
    assert not any("f suffix" in s for s in graded["webgl-guide"].skipped)


def test_an_unfed_vertex_colour_makes_every_term_black(graded):
    result = graded["unfed-colour"]
    assert not any(c.passed for c in result.checks)
    assert all("adds no light" in c.message or "black" in c.message for c in result.checks
               if c.id in ("diffuse", "specular")), [c.message for c in result.checks]


def test_an_ambient_fraction_is_drawn_for_reference_and_student_with_a_note(graded):
    notes = [s for s in graded["learnopengl-basic"].skipped if s.startswith("the light ambient:")]
    assert notes and "0.1 x their colour" in notes[0] and "(in ambient, full)" in notes[0], notes


def test_one_material_colour_is_fed_per_term_with_the_other_lights_off_and_said(graded):
    notes = [s for s in graded["one-colour"].skipped if s.startswith("the material colour:")]
    assert any("ambient check is drawn with the lights' diffuse and specular colours black" in n
               and "(in ambient)" in n for n in notes), notes
    assert any("diffuse check is drawn without ambient light" in n for n in notes), notes


def test_two_programs_read_their_own_names(graded):
    reports = graded["two-chapters"]
    assert reports.score == reports.max_score == 8
