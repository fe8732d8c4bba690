"""Interface profiles as data: loading, rejecting, fitting scenes, translating sentences (no GL)."""
from dataclasses import replace
from pathlib import Path

import pytest

from grader.io.labs import load_lab
from grader.io.profiles import ProfileError, builtin_profile_names, load_profile, profile_from_table
from grader.io.scenes import load_scene_by_name
from grader.model.interface import fit_scene, prepare_sources, transform_hint, translate_names
from grader.model.terms import isolate_term

ROOT = Path(__file__).resolve().parents[2]

BUILTINS = ("gl-compat", "glgrade", "learnopengl", "webgl-products", "webgl-structs")


def _profile(**sections):
    table = {"name": "t", "lights": 1, **sections}
    return profile_from_table(table, "course.toml")


def _error(table) -> str:
    with pytest.raises(ProfileError) as info:
        profile_from_table(table, "course.toml")
    return str(info.value)


def test_every_built_in_profile_loads():
    assert tuple(builtin_profile_names()) == BUILTINS
    for name in BUILTINS:
        assert load_profile(name).name == name


def test_the_glgrade_profile_is_the_documented_interface():
    p = load_profile("glgrade")
    names = {b.quantity: b.name for b in p.bindings}
    assert names["matrix.model_view"] == "VMmatrix" and names["matrix.normal"] == "Nmatrix"
    assert names["light.spot_cutoff"] == "lights[{i}].spotCutoff" and names["light_model.light_count"] == "numLights"
    assert p.max_lights == 8 and p.space == "eye" and p.is_default


def test_gl_compat_reads_every_quantity_from_built_in_state():
    p = load_profile("gl-compat")
    assert p.builtin_state and all(b.builtin for b in p.bindings)
    assert p.binding("light.diffuse").name == "gl_LightSource[{i}].diffuse"
    assert p.binding("material.shininess").name == "gl_FrontMaterial.shininess"


@pytest.mark.parametrize("table, key, why", [
    ({"name": "t", "matrices": {"modelveiw": "MV"}}, "matrices.modelveiw", "did you mean 'modelview'"),
    ({"name": "t", "material": {"shininess": "s", "shine": "s2"}}, "material.shine", "maps material.shininess a second time"),
    ({"name": "t", "light": {"diffuse": "c", "specular": "c"}}, "light.specular", "already mapped to light.diffuse"),
    ({"name": "t", "material": {"shininess": {"name": "s", "type": "vec3"}}}, "material.shininess.type", "uploaded as float"),
    ({"name": "t", "light": {"position": {"name": "p", "type": "vec3", "encoding": "homogeneous"}}},
     "light.position.encoding", "does not fit a vec3"),
    ({"name": "t", "material": {"diffuse": "m[{i}].d"}}, "material.diffuse.name", "only light quantities"),
    ({"name": "t", "lights": 2, "light": {"diffuse": "lightColor"}}, "lights", "room for 1 light"),
    ({"name": "t", "light": {"diffuse": "d[{i}]"}}, "lights", "need the number of lights"),
    ({"name": "t", "space": "world", "matrices": {"model": "M", "view": "V"}}, "camera.position", "camera's position"),
    ({"name": "t", "camera": {"position": "eye"}}, "camera.position", "for space = \"world\""),
    ({"name": "t", "material": {"diffuse": "gl_FrontMaterial.diffuse"}}, "material.diffuse.name", "OpenGL's own"),
    ({"name": "t", "light_model": {"global_ambient": "ga"}, "assume": {"global_ambient": [0, 0, 0]}},
     "assume.global_ambient", "cannot also be assumed"),
    ({"name": "t", "constants": {"mode": "phong"}}, "constants.mode", "a bool, a number or a vector"),
    ({"name": "t", "omit": ["light.ambient"]}, "omit", "state = \"builtin\""),
])
def test_a_broken_profile_is_rejected_with_file_key_why(table, key, why):
    message = _error(table)
    assert message.startswith(f"course.toml: {key}: "), message
    assert why in message


def test_an_unknown_profile_name_suggests_the_closest():
    with pytest.raises(ProfileError, match="did you mean 'learnopengl'"):
        load_profile("learnopengel")


def _lab(tmp_path, interface: str, starter: dict[str, str] | None = None) -> Path:
    lab = tmp_path / "course-lab"
    lab.mkdir(parents=True)
    (lab / "lab.toml").write_text(f"""id = "course-lab"
files = ["a.vert", "a.frag"]
{interface}
[[programs]]
name = "a"
vertex = "a.vert"
fragment = "a.frag"
reference = "phong"

[[checks]]
id = "c"
program = "a"
scene = "sphere-point"
points = 1
""")
    for name, text in (starter or {}).items():
        (lab / "starter").mkdir(exist_ok=True)
        (lab / "starter" / name).write_text(text)
    return lab


def test_a_lab_names_its_profile_or_writes_one_inline(tmp_path):
    assert load_lab(_lab(tmp_path, '[interface]\nprofile = "learnopengl"')).interface.name == "learnopengl"
    inline = _lab(tmp_path / "x", '[interface]\nname = "mine"\nlights = 1\n[interface.light]\ndiffuse = "lightColour"')
    assert load_lab(inline).interface.binding("light.diffuse").name == "lightColour"
    both = _lab(tmp_path / "y", '[interface]\nprofile = "glgrade"\nname = "also"')
    with pytest.raises(ProfileError, match="either profile"):
        load_lab(both)


STARTER_VERT = """#version 330 core
layout (location = 0) in vec3 aPos;
layout (location = 1) in vec3 aNormal;
uniform mat4 model, view, projection;
void main() { gl_Position = projection * view * model * vec4(aPos, 1.0); }
"""
STARTER_FRAG = """#version 330 core
struct Light { vec3 position; vec3 ambient; vec3 diffuse; vec3 specular; float constant; float linear; float quadratic; };
struct Material { vec3 ambient; vec3 diffuse; vec3 specular; float shininess; };
uniform Light light;
uniform Material material;
uniform vec3 viewPos;
out vec4 FragColor;
void main() { FragColor = vec4(material.diffuse, 1.0); }
"""


def test_a_profile_naming_a_uniform_the_course_shaders_lack_is_rejected(tmp_path):
    good = _lab(tmp_path / "a", '[interface]\nprofile = "learnopengl"\ndeclared_in = "starter"',
                {"a.vert": STARTER_VERT, "a.frag": STARTER_FRAG})
    assert load_lab(good).interface.name == "learnopengl"
    bad = _lab(tmp_path / "b", '[interface]\nprofile = "learnopengl"\ndeclared_in = "starter"',
               {"a.vert": STARTER_VERT, "a.frag": STARTER_FRAG.replace("uniform vec3 viewPos;", "uniform vec3 eyePos;")})
    with pytest.raises(ProfileError) as info:
        load_lab(bad)
    assert str(info.value).endswith(
        "learnopengl.toml: camera.position: names 'viewPos', which starter/a.vert + a.frag does not declare")


def test_learnopengl_skips_what_its_interface_cannot_carry():
    p = load_profile("learnopengl")
    directional = fit_scene(p, load_scene_by_name("sphere-directional"))
    assert directional.skip and "directional" in directional.skip
    assert "room for 1" in fit_scene(p, load_scene_by_name("multi-light")).skip
    glow = load_scene_by_name("glow-point")
    assert "leaves emission out" in fit_scene(p, glow).skip
    assert "grades emission" in fit_scene(p, isolate_term(glow, "emission"), "emission").skip
    # Without the emission the same scene can be drawn: its ambient term, for one.
    assert fit_scene(p, isolate_term(glow, "ambient"), "ambient").skip is None


def test_assumed_values_are_drawn_for_reference_and_student_alike():
    p = load_profile("learnopengl")
    fit = fit_scene(p, load_scene_by_name("sphere-point"))
    assert fit.skip is None and fit.scene.lighting.global_ambient == (0.0, 0.0, 0.0, 1.0)
    assert any("global ambient" in n for n in fit.notes)
    compat = fit_scene(load_profile("gl-compat"), load_scene_by_name("sphere-point"))
    assert compat.scene.lighting.local_viewer is False and any("infinite viewer" in n for n in compat.notes)


def test_vec3_colours_cannot_carry_a_translucent_material():
    scene = load_scene_by_name("sphere-point")
    obj = scene.objects[0]
    see_through = replace(scene, objects=(replace(obj, material=replace(obj.material, diffuse=(1, 0, 0, 0.5))),))
    assert "alpha 0.5" in fit_scene(load_profile("learnopengl"), see_through).skip
    assert fit_scene(load_profile("glgrade"), see_through).skip is None


def test_one_light_colour_needs_equal_diffuse_and_specular():
    p = _profile(light={"color": {"name": "lightColor", "type": "vec3"}, "position": {"name": "lightPos", "type": "vec3"}},
                 assume={"global_ambient": [0, 0, 0], "local_viewer": True})
    scene = load_scene_by_name("nonuniform-scale")  # diffuse 1, specular 0.9
    assert "one colour" in fit_scene(p, scene).skip


def test_sentences_speak_the_students_names():
    glgrade, compat, learn = (load_profile(n) for n in ("glgrade", "gl-compat", "learnopengl"))
    text = "transpose(inverse(mat3(VMmatrix))) and lights[i].ambient * material.ambient"
    assert translate_names(text, glgrade, compat) == (
        "transpose(inverse(mat3(gl_ModelViewMatrix))) and gl_LightSource[i].ambient * gl_FrontMaterial.ambient")
    assert translate_names(text, glgrade, learn) is None  # learnopengl has no model-view matrix
    assert translate_names("lights[i].ambient * material.ambient", glgrade, learn) == "light.ambient * material.ambient"
    assert transform_hint(learn).endswith("gl_Position = projection * view * model * vec4(aPos, 1.0)")
    assert "ftransform()" in transform_hint(compat)


def test_webgl_sources_without_version_become_glsl_es_and_desktop_ones_stay():
    es = load_profile("webgl-structs")
    vertex = "attribute vec3 a;\nvoid main() { gl_Position = vec4(a, 1.0); }\n"
    webgl = "precision mediump float;\nvoid main() { gl_FragColor = vec4(1.0); }\n"
    assert all(t.startswith("#version 100\n#line 1\n") for t in prepare_sources((vertex, webgl), es))
    desktop = "varying vec3 n;\nvoid main() { gl_FragColor = vec4(n, 1.0); }\n"
    assert prepare_sources((vertex, desktop), es) == (vertex, desktop)
    assert prepare_sources((vertex, webgl), load_profile("glgrade")) == (vertex, webgl)


def test_built_in_state_cannot_hold_a_shininess_above_128():
    scene = load_scene_by_name("sphere-point")
    obj = scene.objects[0]
    sharp = replace(scene, objects=(replace(obj, material=replace(obj.material, shininess=200.0)),))
    assert "at most 128" in fit_scene(load_profile("gl-compat"), sharp).skip
    assert fit_scene(load_profile("learnopengl"), sharp).skip is None


def test_a_profile_knows_the_uniforms_it_uploads():
    """The one list of glgrade's uniform names is its profile: what the unprovided-uniform finding
    calls foreign is what the profile does not bind (any light index; attributes are not uniforms)."""
    own = load_profile("glgrade")
    for name in ("VMmatrix", "Pmatrix", "Nmatrix", "numLights", "globalAmbient", "localViewer",
                 "material.shininess", "lights[0].diffuse", "lights[11].quadraticAttenuation"):
        assert own.binds_uniform(name), name
    for name in ("lightPos", "lights[0].colour", "lights[x].diffuse", "position", "material", "Nmatrix2", "view"):
        assert not own.binds_uniform(name), name
    assert load_profile("learnopengl").binds_uniform("view") and not load_profile("learnopengl").binds_uniform("VMmatrix")
    assert not load_profile("gl-compat").binds_uniform("gl_LightSource[0].diffuse")  # built-in state, not a uniform


# Profiles that used to load and then fail every correct student (issue 24, item 3).
@pytest.mark.parametrize("table, key, why", [
    ({"name": "t", "space": "world", "matrices": {"model": "M", "view": "V"}, "assume": {"local_viewer": True}},
     "camera.position", "needs the camera's position"),
    ({"name": "t", "space": "world", "matrices": {"model": "M", "view": "V"},
      "light_model": {"local_viewer": "lv"}}, "camera.position", "needs the camera's position"),
    ({"name": "t", "attributes": {"position": "main"}}, "attributes.position.name", "'main' is the name of every"),
    ({"name": "t", "material": {"diffuse": "vec3"}}, "material.diffuse.name", "'vec3' is a GLSL type"),
    ({"name": "t", "material": {"diffuse": "if"}}, "material.diffuse.name", "'if' is a GLSL keyword"),
    ({"name": "t", "material": {"diffuse": "texture"}}, "material.diffuse.name", "'texture' is a GLSL built-in function"),
    ({"name": "t", "material": {"diffuse": "mat.float"}}, "material.diffuse.name", "no program can declare a struct field"),
    ({"name": "t", "lights": 2, "light": {"diffuse": "normalize[{i}]"}}, "light.diffuse.name", "built-in function"),
    ({"name": "t", "constants": {"sampler2D": 1}}, "constants.sampler2D", "a GLSL type"),
    ({"name": "../../etc/passwd"}, "name", "a word of letters"),
    ({"name": "a b"}, "name", "a word of letters"),
])
def test_a_profile_no_program_can_be_graded_through_is_rejected(table, key, why):
    message = _error(table)
    assert message.startswith(f"course.toml: {key}: "), message
    assert why in message


def test_a_struct_field_may_share_a_functions_name():
    assert _profile(material={"diffuse": "mat.texture"}).binding("material.diffuse").name == "mat.texture"


@pytest.mark.parametrize("text, why", [
    ('name = "glgrade"\n[material]\ndiffuse = "Kd"', "'glgrade' is the name of glgrade's own interface, the default"),
    ('name = "learnopengl"\n[material]\ndiffuse = "Kd"', "one of glgrade's built-in profiles"),
    ('[material]\ndiffuse = "Kd"', "a profile file needs a name"),
])
def test_a_profile_file_needs_a_name_of_its_own(tmp_path, text, why):
    path = tmp_path / "mine.toml"
    path.write_text(text)
    with pytest.raises(ProfileError) as info:
        load_profile(str(path))
    assert str(info.value).startswith(f"{path}: name: ") and why in str(info.value)


def test_an_inline_profile_may_not_take_a_built_in_name(tmp_path):
    with pytest.raises(ProfileError, match="the name of glgrade's own interface"):
        load_lab(_lab(tmp_path, '[interface]\nname = "glgrade"\nlights = 1\n[interface.light]\ndiffuse = "c"'))


def test_validate_refuses_a_profile_that_can_feed_no_check(tmp_path, grading):
    """Positions and matrices only: every check skipped, every student 0 of 0, and validate said ok."""
    from grader.commands.course import validate_lab

    lab = load_lab(_lab(tmp_path, '[interface]\nname = "geometry-only"\n[interface.attributes]\nposition = "p"\n'
                                  '[interface.matrices]\nmodel_view = "mv"\nprojection = "pr"'))
    report = validate_lab(lab, grading, tmp_path / "work")
    # (the test's lab hands out no README.md or starter/: validate says so too)
    (problem,) = [p for p in report.problems if p.key not in ("README.md", "starter/")]
    assert problem.key == "interface" and "can be given none of the lab's 1 checks" in problem.why
    assert "0 of 0" in problem.why and problem.why.count("c: ") == 1


def _solution_lab(tmp_path, profile_toml: str) -> Path:
    """point-light-terms through a profile file, with the correct LearnOpenGL shaders as its model solution."""
    lab = tmp_path / "solved-lab"
    (lab / "solution").mkdir(parents=True)
    text = (ROOT / "tests" / "interfaces" / "labs" / "point-light-terms" / "lab.toml").read_text()
    (lab / "lab.toml").write_text(text.replace('id = "point-light-terms"', 'id = "solved-lab"')
                                  + '\n[interface]\nprofile = "profile.toml"\nsolution = "solution"\n')
    (lab / "profile.toml").write_text(profile_toml)
    correct = ROOT / "tests" / "interfaces" / "shaders" / "learnopengl" / "correct"
    for name in ("phong.vert", "phong.frag"):
        (lab / "solution" / name).write_text((correct / name).read_text())
    return lab


def test_validate_grades_the_labs_model_solution_through_its_profile(tmp_path, grading):
    """A profile that loads, fits every scene and names what the shaders declare can still feed a
    quantity under the wrong name (the light's diffuse colour where the course reads specular):
    validate grades the lab's model solution through the profile, so that profile fails there,
    check by check, before any student does; the true profile passes."""
    from grader.commands.course import validate_lab

    true = (ROOT / "labs" / "interfaces" / "learnopengl.toml").read_text().replace('name = "learnopengl"',
                                                                                 'name = "course-lo"')
    lab = load_lab(_solution_lab(tmp_path / "ok", true))
    assert lab.interface_solution == "solution"
    report = validate_lab(lab, grading, tmp_path / "work-ok")
    assert not [p for p in report.problems if p.key not in ("README.md", "starter/")], report.problems
    assert not any("not proved by a graded reference" in n for n in report.notes)

    swapped = (true.replace('diffuse = { name = "light.diffuse"', 'diffuse = { name = "light.SWAP"')
                   .replace('specular = { name = "light.specular"', 'specular = { name = "light.diffuse"')
                   .replace('name = "light.SWAP"', 'name = "light.specular"'))
    assert swapped != true
    report = validate_lab(load_lab(_solution_lab(tmp_path / "bad", swapped)), grading, tmp_path / "work-bad")
    failing = [p for p in report.problems if p.key.startswith("checks[")]
    assert failing and all("graded through the interface profile 'course-lo', fails check" in p.why for p in failing)
    assert any("'diffuse'" in p.why or "'specular'" in p.why for p in failing)


def test_a_profile_without_a_model_solution_is_said_to_be_unproved_and_a_bad_solution_folder_is_refused(tmp_path):
    from grader.commands.course import _solution_problems
    from grader.model.errors import LabError

    lab = load_lab(_lab(tmp_path / "a", '[interface]\nprofile = "learnopengl"'))
    assert lab.interface_solution is None
    problems, (note,) = _solution_problems(lab, None, "lab.toml")
    assert problems == [] and "'learnopengl' is not proved by a graded reference" in note
    folder = _lab(tmp_path / "b", '[interface]\nprofile = "learnopengl"\nsolution = "sol"')
    (folder / "sol").mkdir()
    with pytest.raises(LabError, match=r"sol/ lacks a.vert, a.frag, which the lab grades"):
        load_lab(folder)
    with pytest.raises(LabError, match=r"'\.\./elsewhere' is not a folder inside the lab"):
        load_lab(_lab(tmp_path / "c", '[interface]\nprofile = "learnopengl"\nsolution = "../elsewhere"'))
