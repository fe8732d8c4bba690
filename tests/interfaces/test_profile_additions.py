"""The profile format's additions for real courses (issue 20): keys, their validation, what
they upload, scene fitting and adapting, and the wording around them."""
from __future__ import annotations

import tomllib
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from grader.io.profiles import ProfileError, load_profile, profile_from_table
from grader.io.scenes import load_scene, load_scene_by_name
from grader.io.toml_write import dumps
from grader.model.interface import INNER_CONE_SHARE, adapt_scene, fit_scene, light_values, prepare_sources
from grader.model.message import english, render
from grader.model.scene import Light, Material
from grader.report.i18n import language
from grader.model.terms import isolate_term

HERE = Path(__file__).parent


def _error(table) -> str:
    with pytest.raises(ProfileError) as info:
        profile_from_table(table, "course.toml")
    return str(info.value)


TYPED = {"type": {"name": "lights[{i}].type", "values": {"directional": 0, "point": 1}}}


@pytest.mark.parametrize("table, key, why", [
    ({"name": "t", "light": {"type": "kind"}}, "light.type.values", "values = { directional = N"),
    ({"name": "t", "light": {"type": {"name": "kind", "values": {"area": 3}}}}, "light.type.values.area",
     "not a kind of light"),
    ({"name": "t", "light": {"type": {"name": "kind", "values": {"point": 1.5}}}}, "light.type.values.point",
     "must be an integer"),
    ({"name": "t", "light": {"type": {"name": "kind", "values": {"point": 1, "spot": 1}}}}, "light.type.values",
     "could not tell them apart"),
    ({"name": "t", "light": {"diffuse": {"name": "d", "values": {"point": 1}}}}, "light.diffuse.values",
     "only light.type has values"),
    ({"name": "t", "material": {"diffuse": {"name": "kd", "value": [1, 1, 1, 1]}}}, "material.diffuse.value",
     "fed a stated value"),
    ({"name": "t", "attributes": {"color": {"name": "c", "type": "vec3", "value": [1, 1, 1, 1]}}},
     "attributes.color.value", "must be 3 numbers"),
    ({"name": "t", "light": {"position": {"name": "p", "type": "vec3", "encoding": "typed"}}},
     "light.position.encoding", "need light.type"),
    ({"name": "t", "light": {"position": {"name": "p", "type": "vec4", "encoding": "towards"}}},
     "light.position.encoding", "does not fit a vec4"),
    ({"name": "t", "light": {"spot_cutoff": {"name": "c", "encoding": "turns"}}}, "light.spot_cutoff.encoding",
     "degrees, cosine, radians"),
    ({"name": "t", "light": {"attenuation": {"name": "att", "type": "vec4"}}}, "light.attenuation.type",
     "uploaded as vec3"),
    ({"name": "t", "material": {"texture": {"name": "tex", "type": "samplerCube"}}}, "material.texture.type",
     "uploaded as sampler2D"),
    ({"name": "t", "assume": {"light_ambient": 1.5}}, "assume.light_ambient", "from 0 (no ambient term) to 1"),
    ({"name": "t", "light": {"ambient": "la"}, "assume": {"light_ambient": 0.2}}, "assume.light_ambient",
     "cannot also be assumed"),
    ({"name": "t", "assume": {"material_ambient": "specular"}}, "assume.material_ambient", "must be 'diffuse'"),
    ({"name": "t", "material": {"ambient": "ka"}, "assume": {"material_ambient": "diffuse"}},
     "assume.material_ambient", "cannot also be assumed"),
    ({"name": "t", "spot_falloff": "cubic"}, "spot_falloff", "fixed-function, hard-edge, smoothstep"),
    ({"name": "t", "light": {"spot_inner_cutoff": "inner"}}, "light.spot_inner_cutoff", "has no inner cone"),
    ({"name": "t", "spot_falloff": "smoothstep", "light": {"spot_cutoff": "outer"}}, "spot_falloff",
     "'smoothstep' fades between two cones; give light.spot_inner_cutoff"),
    ({"name": "t", "spot_falloff": "linear-cosine", "light": {"spot_inner_cutoff": {"name": "i", "encoding": "turns"}}},
     "light.spot_inner_cutoff.encoding", "degrees, cosine, radians"),
    ({"name": "t", "spot_falloff": "linear-angle", "light": {"spot_inner_cutoff": {"name": "i", "type": "vec2"}}},
     "light.spot_inner_cutoff.type", "uploaded as float"),
    ({"name": "t", "prelude": 330}, "prelude", "or a table { vertex = TEXT"),
    ({"name": "t", "prelude": {"geometry": "#version 330"}}, "prelude.geometry", "unknown key"),
    ({"name": "t", "prelude": {"vertex": "#version 330\x00"}}, "prelude.vertex", "must be text"),
    ({"name": "t", "programs": {"flat": "other.toml"}}, "programs", "a table of program name"),
    ({"name": "t", "programs": {"flat": {"name": "x"}}}, "programs.flat", "not another name"),
    # A program's own sections are checked as a profile is: the key names the program.
    ({"name": "t", "programs": {"flat": {"material": {"shine": "s", "shininess": "s"}}}},
     "material.shininess", "a second time"),
])
def test_a_broken_addition_is_rejected_with_file_key_why(table, key, why):
    message = _error(table)
    assert f": {key}: " in message and why in message, message
    assert message.startswith("course.toml"), message


def test_the_light_type_is_uploaded_in_the_courses_numbering_and_fits_only_its_kinds():
    from grader.gl.binding import _light_value

    p = load_profile(str(HERE / "profiles" / "digipen-typed.toml"))
    numbers = p.binding("light.type").values
    assert _light_value(p, "type", "point", None, np.eye(4), numbers) == 1
    assert _light_value(p, "type", "directional", None, np.eye(4), numbers) == 0
    sun = Light(position=(0.0, 1.0, 0.0, 0.0), diffuse=(1, 1, 1, 1), specular=(1, 1, 1, 1))
    assert light_values(sun, Material())["light.shine_direction"] == (-0.0, -1.0, -0.0)
    assert fit_scene(p, load_scene_by_name("two-lights-torus")).skip is None  # a directional and a point light
    spot = fit_scene(p, load_scene_by_name("spotlight-plane")).skip
    assert "is a spot light" in spot and "numbers only directional, point lights" in spot
    # Without a shine direction beside it, a point position cannot carry a directional light.
    alone = profile_from_table({"name": "t", "lights": 2, "light": {
        **TYPED, "position": {"name": "lights[{i}].position", "type": "vec3", "encoding": "point"}}}, "course.toml")
    assert "points only" in fit_scene(alone, load_scene_by_name("sphere-directional")).skip


def test_a_vec4_position_always_read_as_a_point_gets_w_1_and_point_lights_only():
    from grader.gl.binding import _as_type, _light_value

    p = profile_from_table({"name": "t", "light": {"position": {"name": "lp", "type": "vec4", "encoding": "point"}}},
                           "course.toml")
    value = _light_value(p, "position", (2.0, 4.0, 6.0, 2.0), "point", np.eye(4))
    assert _as_type(value, "vec4") == (1.0, 2.0, 3.0, 1.0)
    assert "gives lights as points only" in fit_scene(p, load_scene_by_name("sphere-directional")).skip


def test_a_cutoff_in_radians_and_attenuation_as_one_vec3():
    import math

    from grader.gl.binding import _light_value

    p = profile_from_table({"name": "t", "light": {"attenuation": "att",
                                                  "spot_cutoff": {"name": "c", "encoding": "radians"}}},
                           "course.toml")
    assert _light_value(p, "spot_cutoff", 30.0, "radians", np.eye(4)) == pytest.approx(math.pi / 6)
    light = Light(constant_attenuation=1.0, linear_attenuation=0.25, quadratic_attenuation=0.5)
    assert light_values(light, Material())["light.attenuation"] == (1.0, 0.25, 0.5)
    # The packed vec3 carries what the three floats would: attenuated scenes are drawn.
    assert "attenuated" not in (fit_scene(p, load_scene_by_name("sphere-point")).skip or "")


def test_a_world_space_profile_with_the_camera_infers_a_local_viewer_and_says_so():
    table = {"name": "t", "space": "world", "camera": {"position": "eye"},
             "matrices": {"model": "M", "view": "V", "projection": "P"},
             "light_model": {"global_ambient": "ga"},
             "light": {"position": "lp", "ambient": "la", "diffuse": "ld", "specular": "ls"},
             "material": {"ambient": "ka", "diffuse": "kd", "specular": "ks", "shininess": "ns"}}
    p = profile_from_table(table, "course.toml")
    assert p.assumed["light_model.local_viewer"] is True and p.inferred == ("light_model.local_viewer",)
    fit = fit_scene(p, load_scene_by_name("sphere-directional"))  # an infinite viewer in the scene
    assert fit.scene.lighting.local_viewer is True
    assert any("given the camera's position" in n for n in fit.notes), fit.notes
    # Said otherwise, it is not inferred.
    said = profile_from_table({**table, "assume": {"local_viewer": False}}, "course.toml")
    assert said.assumed["light_model.local_viewer"] is False and not said.inferred


def test_light_and_global_ambient_do_not_skip_checks_whose_materials_reflect_no_ambient():
    p = profile_from_table({"name": "t", "light": {"position": {"name": "p", "type": "vec3"}, "attenuation": "att",
                                                  "diffuse": "ld", "specular": "ls"},
                            "material": {"ambient": "ka", "diffuse": "kd", "specular": "ks", "shininess": "ns"}},
                           "course.toml")
    scene = load_scene_by_name("sphere-point")  # a light ambient and a global ambient
    assert "has an ambient colour" in fit_scene(p, scene).skip  # all terms: they show
    for term in ("diffuse", "specular"):  # the material's ambient is zeroed: they cannot show
        assert fit_scene(p, isolate_term(scene, term), term).skip is None


def test_an_ambient_fraction_or_none():
    scene = load_scene_by_name("sphere-point")
    light = {"position": {"name": "p", "type": "vec3"}, "attenuation": "att", "diffuse": "ld", "specular": "ls"}
    tenth = profile_from_table({"name": "t", "light": light,
                                "assume": {"global_ambient": [0, 0, 0], "light_ambient": 0.1}}, "c.toml")
    fit = fit_scene(tenth, scene)
    assert fit.scene.lighting.lights[0].ambient[:3] == pytest.approx(
        tuple(0.1 * c for c in scene.lighting.lights[0].diffuse[:3]))
    assert any("0.1 x their colour" in n for n in fit.notes)
    none = profile_from_table({"name": "t", "light": light,
                               "assume": {"global_ambient": [0, 0, 0], "light_ambient": 0}}, "c.toml")
    ambient = fit_scene(none, isolate_term(scene, "ambient"), "ambient")
    assert ambient.skip and "no ambient light" in ambient.skip


def test_a_profile_for_several_programs_gives_each_its_own_names():
    p = load_profile(str(HERE / "profiles" / "learnopengl-two-chapters.toml"))
    gouraud, phong = p.for_program("gouraud"), p.for_program("phong")
    assert phong is p and gouraud.binding("light.position").name == "lightPos"
    assert gouraud.binding("matrix.model").name == "model"  # what the program's table leaves is the profile's
    assert gouraud.binding("light.constant_attenuation") is None  # its [light] replaces the profile's


def test_a_prelude_goes_before_each_stage_with_the_files_own_line_numbers():
    p = load_profile(str(HERE / "profiles" / "threejs-shadermaterial.toml"))
    vs, fs = prepare_sources(("void main() {}\n", "void main() {}\n"), p)
    assert vs.startswith("#version 300 es\n#define attribute in") and "#line 1\nvoid main" in vs
    assert "in vec3 position;" in vs and "in vec3 position;" not in fs and "pc_fragColor" in fs


def test_declarations_after_a_prelude_are_the_preludes_not_the_files():
    from grader.io.glsl_declarations import read_declarations_after

    d = read_declarations_after("#define N 3\nuniform mat4 M;\n", "uniform vec3 lights[N];\n", "a.vert", "vertex")
    where = {x.name: (x.file, x.line) for x in d.items}
    assert where["M"] == ("the vertex prelude", 2) and where["lights[2]"] == ("a.vert", 1)


def test_an_adapted_scene_is_one_a_single_light_course_can_be_given():
    p = load_profile(str(HERE / "profiles" / "learnopengl-materials.toml"))
    torus = load_scene_by_name("two-lights-torus")
    made, changes = adapt_scene(p, torus)
    assert len(made.lighting.lights) == 1 and made.lighting.lights[0].kind == "point"
    assert fit_scene(p, made).skip is None and any("light 1 dropped" in c for c in changes)
    glow, changes = adapt_scene(p, load_scene_by_name("glow-point"))
    light = glow.lighting.lights[0]
    assert (light.constant_attenuation, light.linear_attenuation, light.quadratic_attenuation) == (1.0, 0.0, 0.0)
    assert all(o.material.emission[:3] == (0.0, 0.0, 0.0) for o in glow.objects) and fit_scene(p, glow).skip is None
    # A scene the course can be given is left as it is, but for what the course assumes.
    lamp = load_scene(HERE / "scenes" / "white-lamp.toml")
    made, changes = adapt_scene(p, lamp)
    assert changes == ("global ambient [0.0, 0.0, 0.0] (the course has none)",)
    assert made.lighting.lights == lamp.lighting.lights and made.objects == lamp.objects
    assert adapt_scene(p, made) == (made, ())


def test_toml_written_reads_back_as_the_same_data():
    data = {"name": "x", "description": 'two\nlines with "quotes" and \\ back', "flag": True, "n": 3,
            "v": [1.0, 2.5e-7, -3.0], "rot": [[1.0, 0.0, 0.0, 30.0]], "t": {"a": 1, "b": {"c": "d"}},
            "objects": [{"name": "o", "mesh": {"primitive": "torus"}}, {"name": "p", "mesh": {"file": "m.ply"}}],
            "odd key": "é"}
    assert tomllib.loads(dumps(data, "a header\nof two lines")) == data


def test_interface_report_rows_for_constants_and_samplers():
    from grader.diagnose.interface_report import interface_report
    from grader.io.glsl_declarations import read_declarations

    p = profile_from_table({"name": "t", "lights": 2, "constants": {"lights[{i}].on": True, "mode": 1},
                            "light": {"diffuse": "lights[{i}].diffuse"}}, "course.toml")
    text = ("struct L { vec4 diffuse; bool on; };\nuniform L lights[2];\nuniform int mode;\n"
            "uniform samplerCube env;\n")
    report = interface_report(p, "phong", read_declarations(text, "a.frag", "fragment"),
                              {"lights[0].diffuse", "lights[0].on", "mode", "env"})
    rows = {r.name: r for r in report.rows}
    assert rows["lights[0].on"].status == "ok" and rows["mode"].status == "ok"
    assert "stays 0" not in " ".join(r.sentence("t") for r in report.rows if r.name != "env")
    assert rows["env"].status == "extra" and "1x1 white texture" in rows["env"].sentence("t")
    assert not report.problems  # a sampler it does not name is bound, a constant is set


def test_declared_in_checks_each_program_against_its_own_names(tmp_path):
    import shutil

    from grader.io.labs import load_lab
    from grader.model.errors import LabError

    tmp_path = tmp_path / "two"
    shutil.copytree(HERE / "shaders" / "courses" / "learnopengl-two-chapters" / "correct", tmp_path / "starter")
    profile = (HERE / "profiles" / "learnopengl-two-chapters.toml").read_text()
    checks = "".join(f'\n[[checks]]\nid = "{p}"\npoints = 1\nprogram = "{p}"\nscene = "sphere-point"\n'
                     for p in ("phong", "gouraud"))
    programs = "".join(f'\n[[programs]]\nname = "{p}"\nvertex = "{p}.vert"\nfragment = "{p}.frag"\nreference = "{p}"\n'
                       for p in ("phong", "gouraud"))

    def lab(profile_text):
        (tmp_path / "course.toml").write_text(profile_text)
        (tmp_path / "lab.toml").write_text(
            f'id = "two"\nfiles = ["phong.vert", "phong.frag", "gouraud.vert", "gouraud.frag"]\n{programs}{checks}'
            '\n[interface]\nprofile = "course.toml"\ndeclared_in = "starter"\n')
        return load_lab(tmp_path)

    assert lab(profile).interface.for_program("gouraud").binding("light.position").name == "lightPos"
    with pytest.raises(LabError) as info:
        lab(profile.replace('name = "lightPos"', 'name = "lightPosition"'))
    assert "[programs.gouraud]" in str(info.value) and "'lightPosition', which starter/gouraud.vert" in str(info.value)


def test_a_typed_vec3_is_a_point_or_the_direction_towards_a_directional_light():
    from grader.gl.binding import _light_value

    p = profile_from_table({"name": "t", "lights": 2, "light": {
        **TYPED, "position": {"name": "lights[{i}].position", "type": "vec3", "encoding": "typed"}}}, "course.toml")
    assert _light_value(p, "position", (2.0, 4.0, 6.0, 2.0), "typed", np.eye(4)) == (1.0, 2.0, 3.0)
    assert _light_value(p, "position", (0.0, 1.0, 0.0, 0.0), "typed", np.eye(4)) == (0.0, 1.0, 0.0)
    skip = fit_scene(p, load_scene_by_name("sphere-directional")).skip  # (skipped for its light's colour)
    assert "points only" not in skip and "is directional" not in skip


SPOT_LIGHT = {"position": {"name": "p", "type": "vec3", "encoding": "point"}, "spot_direction": "sd",
              "spot_cutoff": {"name": "outer", "encoding": "cosine"}, "spot_exponent": "se", "diffuse": "ld",
              "specular": "ls", "ambient": "la", "attenuation": "att"}
MATERIAL = {"ambient": "ka", "diffuse": "kd", "specular": "ks", "shininess": "ns"}


def _spot_course(falloff: str, **light):
    return profile_from_table({"name": "spot", "spot_falloff": falloff, "light": {**SPOT_LIGHT, **light},
                               "material": MATERIAL}, "c.toml")


def test_a_spot_is_drawn_with_the_course_s_own_fall_off_and_a_stated_inner_cone():
    scene = load_scene_by_name("spotlight-plane")
    diffuse = isolate_term(scene, "diffuse")
    opengl = fit_scene(_spot_course("fixed-function"), diffuse, "diffuse")  # OpenGL's: the reference's as it is
    assert opengl.skip is None and opengl.scene.lighting.lights == diffuse.lighting.lights
    assert not any("spot fades" in english(n) for n in opengl.notes), opengl.notes
    for falloff in ("smoothstep", "linear-cosine", "linear-angle"):
        course = _spot_course(falloff, spot_inner_cutoff={"name": "inner", "encoding": "cosine"})
        fit = fit_scene(course, diffuse, "diffuse")
        light = fit.scene.lighting.lights[0]
        assert fit.skip is None and light.spot_falloff == falloff and light.spot_cutoff == 25.0
        assert light.spot_inner_cutoff == INNER_CONE_SHARE * 25.0
        note = english(fit.notes[0])
        assert course.falloff.formula in note and f"spot_falloff = '{falloff}'" in note, note
        assert "an inner cone of 18.75 degrees (0.75 x the cutoff: the scene gives no inner cone)" in note, note
        # The scene's own inner cone, where it gives one; every other field as the scene's.
        own = replace(diffuse, lighting=replace(diffuse.lighting, lights=(replace(
            diffuse.lighting.lights[0], spot_inner_cutoff=10.0),)))
        fit = fit_scene(course, own, "diffuse")
        assert fit.scene.lighting.lights[0] == replace(own.lighting.lights[0], spot_falloff=falloff)
        assert "an inner cone of 10 degrees (the scene's)" in english(fit.notes[0])
        # A point light is a cone of 180 degrees: the inner cone the course reads is fed that too.
        point = load_scene_by_name("sphere-point").lighting.lights[0]
        assert light_values(point, Material())["light.spot_inner_cutoff"] == 180.0
    # The note is a message, said in Czech too.
    cs = render(fit.notes[0], language("cs").speech)
    assert "k vnitřnímu kuželi 10 stupňů (ze scény)" in cs and "pro referenci i studenta stejně" in cs, cs


def test_a_hard_edged_spot_is_drawn_with_its_edge_and_adapted_to_exponent_0():
    scene = load_scene_by_name("spotlight-plane")
    course = _spot_course("hard-edge")
    exponent = scene.lighting.lights[0].spot_exponent
    assert exponent != 0.0
    fit = fit_scene(course, isolate_term(scene, "diffuse"), "diffuse")
    assert fit.skip is None and fit.scene.lighting.lights[0].spot_falloff == "hard-edge"
    assert fit.scene.lighting.lights[0].spot_inner_cutoff is None
    assert "1 inside the cutoff, 0 outside (spot_falloff = 'hard-edge')" in english(fit.notes[0])
    adapted, changes = adapt_scene(course, scene)
    assert adapted.lighting.lights[0].kind == "spot" and adapted.lighting.lights[0].spot_exponent == 0.0
    assert any("spot exponent 0" in c for c in changes), changes
    fit = fit_scene(course, isolate_term(adapted, "diffuse"), "diffuse")  # OpenGL's spot with exponent 0 is the course's as it is
    assert fit.skip is None and not any("spot fades" in english(n) for n in fit.notes)
    # A soft fade keeps its spot, and glgrade init writes the inner cone it is graded with into
    # the course's scene, where the course tells a point light from a spot (light.type) ...
    typed = _spot_course("smoothstep", spot_inner_cutoff="inner",
                         type={"name": "kind", "values": {"point": 1, "spot": 2}})
    adapted, changes = adapt_scene(typed, scene)
    assert adapted.lighting.lights[0].kind == "spot" and adapted.lighting.lights[0].spot_inner_cutoff == 18.75
    assert any("an inner cone of 18.75 degrees (0.75 x the cutoff" in c for c in changes), changes
    fit = fit_scene(typed, isolate_term(adapted, "diffuse"), "diffuse")
    assert fit.skip is None and "(the scene's)" in english(fit.notes[0])
    # ... and where it fades every light as a spot, a point light (both cones 180) would divide by zero.
    soft = _spot_course("smoothstep", spot_inner_cutoff="inner")
    assert adapt_scene(soft, scene)[0].lighting.lights[0].kind == "spot"
    point = fit_scene(soft, isolate_term(load_scene_by_name("sphere-point"), "diffuse"), "diffuse").skip
    assert point and "draws every light as a spot fading between two cones" in point and "divides by zero" in point


def _one_colour(**assume):
    light = {"position": {"name": "p", "type": "vec3", "encoding": "point"}, "diffuse": "ld", "specular": "ls",
             "attenuation": "att"}
    if "light_ambient" not in assume:
        light["ambient"] = "la"
    return profile_from_table({"name": "one", "light": light,
                               "material": {"diffuse": "kd", "specular": "ks", "shininess": "ns"},
                               "assume": {"material_ambient": "diffuse", "global_ambient": [0, 0, 0], **assume}},
                              "c.toml")


def test_one_material_colour_feeds_each_isolated_term_consistently():
    from grader.gl.binding import lighting_values

    course = _one_colour()
    scene = load_scene_by_name("sphere-point")
    ambient = fit_scene(course, isolate_term(scene, "ambient"), "ambient")
    assert ambient.skip is None
    assert all(l.diffuse[:3] == (0, 0, 0) and l.specular[:3] == (0, 0, 0) for l in ambient.scene.lighting.lights)
    material = isolate_term(scene, "ambient").objects[0].material
    fed = lighting_values(course, ambient.scene.lighting, material)
    assert fed["material.diffuse"][:3] == tuple(material.ambient[:3])  # the course's one colour: the ambient
    diffuse = fit_scene(course, isolate_term(scene, "diffuse"), "diffuse")
    assert all(l.ambient[:3] == (0, 0, 0) for l in diffuse.scene.lighting.lights)
    material = isolate_term(scene, "diffuse").objects[0].material
    assert lighting_values(course, diffuse.scene.lighting, material)["material.diffuse"] == material.diffuse
    full = fit_scene(course, scene).skip  # sphere-point's material has two colours
    assert full and "one colour for both" in full
    adapted, changes = adapt_scene(course, scene)
    assert adapted.objects[0].material.ambient[:3] == adapted.objects[0].material.diffuse[:3]
    assert fit_scene(course, adapted).skip is None


def test_one_material_colour_beside_an_ambient_written_in_says_which_term_cannot_be_alone():
    course = _one_colour(light_ambient=0.2)
    scene = load_scene_by_name("sphere-point")
    for term in ("ambient", "diffuse"):
        skip = fit_scene(course, isolate_term(scene, term), term).skip
        assert skip and f"grades the {term} term alone" in skip and "one colour for ambient and diffuse" in skip
    assert fit_scene(course, isolate_term(scene, "specular"), "specular").skip is None


def test_a_hidden_checks_varied_material_keeps_one_colour_where_the_scene_has_one():
    from grader.model.variation import vary_scene

    scene = load_scene(HERE / "scenes" / "one-colour-lamp.toml")
    varied = vary_scene(scene, ("material",), 7).objects[0].material
    assert varied.ambient[:3] == varied.diffuse[:3] != scene.objects[0].material.diffuse[:3]
    assert fit_scene(_one_colour(), vary_scene(scene, ("material",), 7)).skip is None
    jade = vary_scene(load_scene_by_name("sphere-point"), ("material",), 7).objects[0].material
    assert jade.ambient[:3] != jade.diffuse[:3]  # two colours stay two


def test_one_material_colour_grades_a_full_check_whose_scene_has_no_ambient_light():
    scene = load_scene_by_name("sphere-point")  # jade: two colours
    lights = tuple(replace(l, ambient=(0.0, 0.0, 0.0, 1.0)) for l in scene.lighting.lights)
    dark = replace(scene, lighting=replace(scene.lighting, global_ambient=(0.0, 0.0, 0.0, 1.0), lights=lights))
    assert fit_scene(_one_colour(), dark).skip is None  # its ambient colour cannot show
    assert "one colour for both" in fit_scene(_one_colour(), scene).skip
