"""Samplers on texture units of their own, a refused draw said as what it is, and the
int-to-float compile errors lenient drivers accept (real EGL context)."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from grader.gl.program import ProgramBuildError, build_program
from grader.gl.render import SceneRenderer
from grader.io.scenes import load_scene
from grader.model.shader import ShaderSource

HERE = Path(__file__).parent

VERT = """#version 330 core
in vec3 position;
uniform mat4 VMmatrix;
uniform mat4 Pmatrix;
void main() { gl_Position = Pmatrix * VMmatrix * vec4(position, 1.0); }
"""
# A texture multiplied into the colour and an environment map beside it: both samplers
# default to unit 0, which OpenGL refuses to draw with (two types on one unit).
FRAG = """#version 330 core
uniform sampler2D detail;
uniform samplerCube environment;
out vec4 colour;
void main() { colour = texture(detail, vec2(0.5)) * texture(environment, vec3(0.0, 0.0, 1.0)); }
"""


@pytest.fixture
def renderer(ctx):
    r = SceneRenderer(ctx, load_scene(HERE / "scenes" / "white-point.toml"))
    yield r
    r.release()


def test_each_sampler_gets_its_own_unit_and_a_white_texture(ctx, renderer):
    program = build_program(ctx, ShaderSource("vertex", VERT, "a.vert"), ShaderSource("fragment", FRAG, "a.frag"))
    try:
        image = renderer.render(program)
        assert image.gl_error is None and image.coverage.any()
        assert np.allclose(image.colour[image.coverage], 1.0)  # white times white
        assert {program["detail"].value, program["environment"].value} == {0, 1}
    finally:
        renderer.forget(program)
        program.release()


def test_a_draw_gl_refuses_is_reported_as_refused(ctx, renderer):
    program = build_program(ctx, ShaderSource("vertex", VERT, "a.vert"), ShaderSource("fragment", FRAG, "a.frag"))
    try:
        renderer._samplers[program.glo] = ()  # left where GL puts them: both on unit 0
        program["detail"].value = program["environment"].value = 0
        image = renderer.render(program)
        assert image.gl_error.startswith("GL_INVALID_OPERATION") and not image.coverage.any()
        # Mesa's validation log says why: "active samplers with a different type refer to the
        # same texture image unit".
        assert "program validation:" in image.gl_error and "same texture image unit" in image.gl_error
    finally:
        renderer.forget(program)
        program.release()


def test_the_refused_draw_is_worded_as_refused_not_as_a_transform():
    from grader.compare.metrics import Comparison
    from grader.gl.render import RenderedImage
    from grader.grading.lighting import REFUSED_HINT, _refused
    from grader.grading.wording import check_message
    from grader.io.labs import find_lab
    from grader.model.findings import Finding

    image = RenderedImage(np.zeros((4, 4, 4), np.float32), np.ones((4, 4), np.float32), gl_error="GL_INVALID_OPERATION")
    assert _refused(image) and not _refused(RenderedImage(image.colour, image.depth))
    check = find_lab("lighting-terms").checks[0]
    cmp = Comparison(False, "geometry", {"coverage_mismatch": 1.0})
    found = Finding("draw-refused", f"OpenGL refused to draw with your program (GL_INVALID_OPERATION). {REFUSED_HINT}.")
    message = check_message(cmp, check, [], (found,)).english  # a message: its English words
    assert message.startswith("OpenGL refused to draw") and message.endswith("was not compared.")
    assert "check the vertex transform" not in message


@pytest.mark.parametrize("line", ["colour = vec4(1.0) * 2;", "float x = 1; colour = vec4(x);",
                                  "colour = vec4(pow(0.5, 2));"])
def test_an_int_where_glsl_es_wants_a_float_says_how_to_write_it(ctx, line):
    vert = "#version 300 es\nin vec3 position;\nvoid main() { gl_Position = vec4(position, 1.0); }\n"
    frag = f"#version 300 es\nprecision mediump float;\nout vec4 colour;\nvoid main() {{\n  {line}\n}}\n"
    with pytest.raises(ProgramBuildError) as info:
        build_program(ctx, ShaderSource("vertex", vert, "a.vert"), ShaderSource("fragment", frag, "a.frag"))
    first = info.value.verdicts[0]
    assert first.line == 5 and "convert no int to a float implicitly" in first.message
    assert "some drivers accept it anyway" in first.message and "2.0 for 2" in first.message


def test_glsl_1_10_refusals_and_a_strict_drivers_f_suffix_say_how_to_write_it_portably(ctx):
    vert = "#version 110\nvoid main() { gl_Position = ftransform(); }\n"

    def first_error(line):
        frag = f"#version 110\nvoid main() {{\n  {line}\n}}\n"
        with pytest.raises(ProgramBuildError) as info:
            build_program(ctx, ShaderSource("vertex", vert, "a.vert"), ShaderSource("fragment", frag, "a.frag"))
        return info.value.verdicts[0]

    refused = first_error("gl_FragColor = vec4(1.0) * 2;")  # vec4 * int: Mesa refuses it in GLSL 1.10
    assert refused.line == 3 and "GLSL 1.10 and GLSL ES convert no int" in refused.message
    # Mesa compiles 0.0f in GLSL 1.10; on a line a driver refuses, the message says what a strict one would.
    other = first_error("gl_FragColor = vec4(undeclared + 0.5f);")
    assert other.line == 3 and other.message.endswith(
        "(this line writes 0.5f: the f suffix is not valid GLSL 1.10 (it came in GLSL 1.20), which some drivers "
        "accept anyway; write 0.5)"), other.message
    frag = "#version 120\nvoid main() {\n  gl_FragColor = vec4(undeclared + 0.5f);\n}\n"
    with pytest.raises(ProgramBuildError) as info:  # GLSL 1.20 has the suffix: nothing to say of it
        build_program(ctx, ShaderSource("vertex", vert, "a.vert"), ShaderSource("fragment", frag, "a.frag"))
    assert "f suffix" not in info.value.verdicts[0].message
