"""Reading what a shader declares, and comparing it with a profile (no GL)."""
import numpy as np

from grader.diagnose.interface_report import interface_report
from grader.gl.binding import bind, scene_values
from grader.io.glsl_declarations import read_declarations
from grader.io.profiles import load_profile
from grader.io.scenes import load_scene_by_name
from grader.model import matrices

FRAG = """#version 330 core
#define COUNT 3
// uniform vec3 commentedOut;
struct Light { vec4 ambient; vec4 diffuse; };
uniform Light lights[COUNT];
const int K = 2;
uniform highp vec4 a, b[K];
layout(std140) uniform Block { vec4 x; } blk;
in vec3 vNormal;
out vec4 colour;
void helper(in vec3 p, out vec3 q) { q = p; }
void main() { colour = lights[0].diffuse + gl_FrontMaterial.diffuse; }
"""


def test_struct_arrays_sizes_from_defines_and_const_and_several_names():
    d = read_declarations(FRAG, "a.frag", "fragment")
    uniforms = d.of("uniform")
    assert {"lights[0].ambient", "lights[2].diffuse", "a", "b[0]", "b[1]"} <= set(uniforms)
    assert "commentedOut" not in uniforms and "lights[3].ambient" not in uniforms
    assert uniforms["a"].type == "vec4" and uniforms["lights[1].diffuse"].line == 5
    assert set(d.of("output")) == {"colour"} and not d.of("attribute")
    assert d.builtins == ("gl_FrontMaterial",)
    assert any("uniform block Block" in u for u in d.unread)


def test_attributes_in_both_spellings():
    v = read_declarations("layout (location = 0) in vec3 aPos;\nattribute vec4 vPosition;\nvarying vec3 n;\n",
                          "a.vert", "vertex")
    assert {k: x.type for k, x in v.of("attribute").items()} == {"aPos": "vec3", "vPosition": "vec4"}


LEARN_VERT = """#version 330 core
layout (location = 0) in vec3 aPos;
layout (location = 1) in vec3 aNormal;
layout (location = 2) in vec2 aTexCoords;
uniform mat4 model;
uniform mat4 view;
uniform mat4 projection;
void main() { gl_Position = projection * view * model * vec4(aPos, 1.0); }
"""
LEARN_FRAG = """#version 330 core
struct Light { vec3 position; vec4 diffuse; };
uniform Light light;
uniform vec3 viewPosition;
uniform vec3 lightColor;
out vec4 FragColor;
void main() { FragColor = vec4(light.diffuse.rgb + viewPosition + lightColor, 1.0); }
"""


def test_the_report_names_missing_wrong_unused_and_extra():
    p = load_profile("learnopengl")
    d = read_declarations(LEARN_VERT, "phong.vert", "vertex").merged(read_declarations(LEARN_FRAG, "phong.frag", "fragment"))
    active = {"aPos", "model", "view", "projection", "light.diffuse", "viewPosition", "lightColor"}
    rows = {r.name: r for r in interface_report(p, "phong", d, active).rows}
    assert rows["viewPos"].status == "missing"
    assert rows["light.diffuse"].status == "wrong-type" and rows["light.diffuse"].declared == "vec4"
    assert rows["light.position"].status == "unused"
    assert rows["aNormal"].status == "unused" and rows["aPos"].status == "ok"
    extra = rows["viewPosition"]
    assert extra.status == "extra" and extra.used and extra.hint == "viewPos"
    assert "stays 0; did you mean viewPos?" in extra.sentence("learnopengl")
    assert rows["aTexCoords"].status == "extra" and not rows["aTexCoords"].used
    report = interface_report(p, "phong", d, active)
    assert {r.name for r in report.problems} == {"light.diffuse", "viewPosition", "lightColor"}


PROBE_VERT = """#version 330 core
in vec3 aPos;
uniform mat4 model;
uniform vec3 viewPos;
struct Light { vec3 position; vec4 diffuse; };
uniform Light light;
struct Material { vec3 diffuse; };
uniform Material material;
out vec3 c;
void main() { c = viewPos + light.position + light.diffuse.rgb + material.diffuse; gl_Position = model * vec4(aPos, 1.0); }
"""


def test_world_space_values_are_the_eye_space_scene_seen_from_the_camera(ctx):
    scene = load_scene_by_name("sphere-point")
    view = matrices.view_matrix(scene.camera)
    model = matrices.model_matrix(scene.objects[0].transform)
    p = load_profile("learnopengl")
    values = scene_values(p, scene.lighting, scene.objects[0].material, model, view,
                          matrices.projection_matrix(scene.camera, scene.aspect), scene.camera.eye)
    program = ctx.program(vertex_shader=PROBE_VERT,
                          fragment_shader="#version 330 core\nin vec3 c; out vec4 o; void main() { o = vec4(c, 1.0); }")
    try:
        written = bind(program, p, values)
        world = np.linalg.inv(view) @ np.array(scene.lighting.lights[0].position)
        np.testing.assert_allclose(program["light.position"].value, world[:3] / world[3], rtol=1e-6)
        np.testing.assert_allclose(program["viewPos"].value, scene.camera.eye, rtol=1e-6)
        np.testing.assert_allclose(program["material.diffuse"].value, scene.objects[0].material.diffuse[:3], rtol=1e-6)
        # Declared vec4 where the profile uploads vec3: left unset (zero) rather than scrambled.
        assert "light.diffuse" not in written and program["light.diffuse"].value == (0.0, 0.0, 0.0, 0.0)
    finally:
        program.release()
