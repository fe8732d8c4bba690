"""GLSL ES's mediump and lowp computed at full precision on every driver (grader/gl/precision.py):
llvmpipe lowers a GLSL ES shader's mediump to 16-bit floats in places, softpipe and desktop
GPUs do not, and the reference is float32."""
from __future__ import annotations

import numpy as np

from grader.gl.precision import full_precision_text
from grader.gl.program import build_program
from grader.model.shader import ShaderSource

VERTEX = "#version 300 es\nin vec2 p;\nvoid main() { gl_Position = vec4(p, 0.0, 1.0); }\n"
# 1000.3 is no 16-bit float (their spacing is 0.5 there): lowered, it reads back as 1000.5.
FRAGMENT = ("#version 300 es\nprecision mediump float;\nuniform float a;\nout vec4 c;\n"
            "void main() { c = vec4(a * 1000.0 + 0.3); }\n")


def _drawn(ctx, program) -> float:
    program["a"].value = 1.0
    vbo = ctx.buffer(np.array([-1, -1, 3, -1, -1, 3], "f4").tobytes())
    vao = ctx.vertex_array(program, [(vbo, "2f", "p")])
    fbo = ctx.framebuffer([ctx.renderbuffer((1, 1), 4, dtype="f4")])
    fbo.use()
    vao.render()
    value = float(np.frombuffer(fbo.read(components=1, dtype="f4"), "f4")[0])
    for obj in (vao, vbo, program):
        obj.release()
    return value


def test_a_mediump_shader_is_drawn_at_float32_precision(ctx):
    graded = _drawn(ctx, build_program(ctx, ShaderSource("vertex", VERTEX, "t.vert"),
                                       ShaderSource("fragment", FRAGMENT, "t.frag")))
    assert abs(graded - 1000.3) < 1e-3
    if ctx.info["GL_RENDERER"].startswith("llvmpipe"):  # what the driver makes of it as written
        as_written = _drawn(ctx, ctx.program(vertex_shader=VERTEX, fragment_shader=FRAGMENT))
        assert as_written == 1000.5


def test_qualifiers_change_in_code_only_and_lines_keep_their_numbers():
    text = ("precision mediump float; // mediump here is a comment\nuniform lowp vec4 c;\n/* lowp\n */"
            "varying mediump vec3 v_normal_mediump;\n")
    out = full_precision_text(text)
    assert out.splitlines() == ["precision highp   float; // mediump here is a comment", "uniform highp vec4 c;",
                                "/* lowp", " */varying highp   vec3 v_normal_mediump;"]
    assert full_precision_text("void main() {}\n") == "void main() {}\n"
