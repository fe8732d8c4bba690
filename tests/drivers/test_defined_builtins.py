"""GLSL's undefined pow and smoothstep given the grading renderer's values on every driver
(grader/gl/defined.py).

The values are drawn, not assumed: the same little program is drawn on llvmpipe here and on
softpipe in a child process, once as the driver gets it from glgrade and once as written.
"""
from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from grader.gl.defined import defined_text, plain_names
from grader.gl.program import ProgramBuildError, build_program
from grader.model.shader import ShaderSource

ROOT = Path(__file__).resolve().parents[2]

# Each expression with a = -0.5, z = 0 and e = 3 from uniforms, so no compiler folds them.
POWS = ["pow(a, e)", "pow(a, 2.5)", "pow(a, -1.0)", "pow(z, z)", "pow(z, -e)", "pow(z, e)",
               "pow(-a, e)", "pow(a, 2.0)", "pow(a, TWO)", "pow(a, 1.0)", "pow(a, 4.0)",
               "pow(vec3(a, z, -a), vec3(e)).x", "pow(vec3(a, z, -a), vec3(e)).y", "pow(vec3(a, z, -a), vec3(e)).z"]
# smoothstep's edges equal (undefined: llvmpipe 0, softpipe 1 above the edge), reversed (the
# formula on both: a mirrored ramp, as courses write smoothstep(outer, inner, cos)) and in order.
SMOOTHSTEPS = ["smoothstep(z, z, a)", "smoothstep(z, z, e)", "smoothstep(e, e, e)", "smoothstep(z, e, -a)",
               "smoothstep(e, z, -a)", "smoothstep(vec2(z, a), vec2(z, e), vec2(e)).x",
               "smoothstep(vec2(z, a), vec2(z, e), vec2(e)).y", "smoothstep(z, z, vec3(e)).z", "smoothstep(a, e, vec3(e)).z"]
# Other built-ins at undefined or extreme arguments (b = 2): the drivers already agree on
# these, and the suite shows that they still do.
OTHERS = ["a / z", "z / z", "-a / z", "normalize(vec3(z)).x", "inversesqrt(z)", "inversesqrt(a)", "log(a)",
          "log(z)", "log2(a)", "sqrt(a)", "asin(b)", "acos(b)", "atan(z, z)", "atan(z, a)", "mod(e, z)",
          "clamp(e, b, a)", "exp(1000.0 * e)", "min(z / z, e)", "max(z / z, e)", "min(e, z / z)", "max(e, z / z)",
          "clamp(z / z, 0.0, 1.0)", "step(z / z, e)", "float(int(z / z))", "float(int(1e20 * e))",
          "mix(a, e, z / z)", "float(z / z == z / z)", "float(isnan(z / z))", "length(vec3(z))",
          "normalize(vec3(a, z, z)).x", "fract(1e20 * e)", "float(uint(a))", "sign(z / z)", "abs(z / z)",
          "float((z / z) > 0.0)", "float((z / z) < 0.0)", "z * (a / z)",
          "refract(vec3(1, 0, 0), vec3(0, 1, 0), b).x", "float(min(0, int(a / z)))", "tan(1.5707964)",
          "cosh(1000.0)", "atanh(b)", "acosh(a)", "degrees(a / z)", "floor(z / z)"]
EXPRESSIONS = POWS + SMOOTHSTEPS + OTHERS
FRAGMENT = ("#version 330 core\nuniform float a; uniform float z; uniform float e; uniform float b; uniform int k;\n"
            "const float TWO = 2.0;\nout vec4 colour;\nvoid main() {\n    float r = -7.0;\n"
            + "".join(f"    if (k == {i}) r = {x};\n" for i, x in enumerate(EXPRESSIONS))
            + "    colour = vec4(r);\n}\n")
VERTEX = "#version 330 core\nin vec2 p;\nvoid main() { gl_Position = vec4(p, 0.0, 1.0); }\n"

DRAW = """
import json, sys
import numpy as np, moderngl
sys.path.insert(0, sys.argv[1])
from tests.drivers.test_defined_builtins import values
ctx = moderngl.create_context(standalone=True, backend="egl")
print(json.dumps({"renderer": ctx.info["GL_RENDERER"], "defined": values(ctx, True), "as_written": values(ctx, False)}))
"""


def values(ctx, defined: bool) -> list[float | None]:
    """Each expression's value as drawn (None for NaN), through glgrade's compile or as written."""
    if defined:
        program = build_program(ctx, ShaderSource("vertex", VERTEX, "t.vert"), ShaderSource("fragment", FRAGMENT, "t.frag"))
    else:
        program = ctx.program(vertex_shader=VERTEX, fragment_shader=FRAGMENT)
    program["a"].value, program["z"].value, program["e"].value, program["b"].value = -0.5, 0.0, 3.0, 2.0
    vbo = ctx.buffer(np.array([-1, -1, 3, -1, -1, 3], "f4").tobytes())
    vao = ctx.vertex_array(program, [(vbo, "2f", "p")])
    fbo = ctx.framebuffer([ctx.renderbuffer((1, 1), 4, dtype="f4")])
    fbo.use()
    out = []
    for k in range(len(EXPRESSIONS)):
        program["k"].value = k
        vao.render()
        v = float(np.frombuffer(fbo.read(components=1, dtype="f4"), "f4")[0])
        out.append(None if np.isnan(v) else v)
    # The 1x1 target stays: released while bound, the next framebuffer made would bind it again.
    for obj in (vao, vbo, program):
        obj.release()
    return out


def test_the_undefined_cases_get_the_grading_renderers_values(ctx):
    got = dict(zip(EXPRESSIONS, values(ctx, True)))
    assert got["pow(a, e)"] is None and got["pow(a, 2.5)"] is None and got["pow(a, -1.0)"] is None
    assert got["pow(z, z)"] == 0.0 and got["pow(z, -e)"] == 0.0 and got["pow(z, e)"] == 0.0
    assert got["pow(-a, e)"] == pytest.approx(0.125)
    # Exponents compilers turn into products keep their products, negative bases included.
    assert got["pow(a, 2.0)"] == got["pow(a, TWO)"] == pytest.approx(0.25)
    assert got["pow(a, 1.0)"] == -0.5 and got["pow(a, 4.0)"] == pytest.approx(0.0625)
    assert [got[x] for x in POWS[-3:]] == [None, 0.0, pytest.approx(0.125)]
    # On llvmpipe that is what pow gives anyway: the grade there does not move.
    assert values(ctx, False)[:len(POWS)] == values(ctx, True)[:len(POWS)]


def test_smoothstep_with_equal_edges_is_0_and_every_other_call_its_formula(ctx):
    got = dict(zip(EXPRESSIONS, values(ctx, True)))
    assert [got[x] for x in SMOOTHSTEPS[:3]] == [0.0, 0.0, 0.0]
    assert got["smoothstep(z, e, -a)"] == pytest.approx(0.0740741, abs=1e-6)  # t = 1/6: t^2 (3 - 2t)
    assert got["smoothstep(e, z, -a)"] == pytest.approx(1 - 0.0740741, abs=1e-6)  # reversed edges: mirrored
    assert [got[x] for x in SMOOTHSTEPS[5:]] == [0.0, 1.0, 0.0, 1.0]


def test_smoothstep_calls_become_the_helper_on_their_own_lines_and_doubles_stay_the_drivers():
    text = ("#version 400 core\nout vec4 c;\nuniform float e;\nfloat f(float s) {\n"
            "    return smoothstep(0.2, e, s) * pow(s, e);\n}\nvoid main() { c = vec4(f(e)); }\n")
    out = defined_text(text)
    assert out.count("\n") == text.count("\n")
    assert out.splitlines()[3].startswith("float glgrade_pow(") and "glgrade_smoothstep(vec3" in out.splitlines()[3]
    assert out.splitlines()[4] == "    return glgrade_smoothstep(0.2, e, s) * glgrade_pow(s, e);"
    with_doubles = text.replace("uniform float e;", "uniform double e;")
    assert "    return smoothstep(0.2, e, s) * glgrade_pow(s, e);" in defined_text(with_doubles)


@pytest.mark.slow
def test_softpipe_draws_the_same_values_through_glgrade_and_its_own_without(ctx):
    env = {**os.environ, "GALLIUM_DRIVER": "softpipe", "LIBGL_ALWAYS_SOFTWARE": "1"}
    run = subprocess.run([sys.executable, "-c", DRAW, str(ROOT)], capture_output=True, text=True, env=env,
                         cwd=ROOT, timeout=300)
    assert run.returncode == 0, run.stderr
    soft = json.loads(run.stdout)
    assert soft["renderer"].startswith("softpipe")
    assert soft["defined"] == values(ctx, True)
    # Without it softpipe computes C's powf: (-0.5)^3 = -0.125, 0^0 = 1, 0^-3 = inf.
    as_written = dict(zip(EXPRESSIONS, soft["as_written"]))
    assert as_written["pow(a, e)"] == -0.125 and as_written["pow(z, z)"] == 1.0 and as_written["pow(z, -e)"] == float("inf")
    # and a ramp that jumps to 1 at equal edges, where llvmpipe gives 0 or nothing at all.
    assert as_written["smoothstep(z, z, e)"] == 1.0


def test_every_line_keeps_its_number_and_only_calls_inside_functions_change():
    text = ("#version 330 core\n// pow(a, b) in a comment\nconst float G = pow(2.0, 2.2);\nuniform float e;\n"
            "#define SPEC(x) pow(x, e)\nout vec4 c;\n\n/* a comment\n   before */ float f(float s) {\n"
            "    return pow(s, e) + pow(s, 2.0) + pow(abs(s), e);\n}\nvoid main() { c = vec4(f(e), SPEC(e), 0, 1); }\n")
    out = defined_text(text)
    assert out.count("\n") == text.count("\n")
    lines = out.splitlines()
    assert lines[1] == "// pow(a, b) in a comment" and lines[2] == "const float G = pow(2.0, 2.2);"
    assert lines[4] == "#define SPEC(x) glgrade_pow(x, e)"
    assert lines[8].startswith("   before */ float glgrade_pow(") and lines[8].endswith(" float f(float s) {")
    assert lines[9] == "    return glgrade_pow(s, e) + pow(s, 2.0) + glgrade_pow(abs(s), e);"


def test_texts_it_cannot_place_the_helper_in_are_left_to_the_driver():
    assert defined_text("void main() { gl_FragColor = vec4(1.0); }") == "void main() { gl_FragColor = vec4(1.0); }"
    guarded = "#ifdef GL_ES\nfloat f(float s) { return pow(s, 3.0); }\n#endif\nvoid main() {}\n"
    assert defined_text(guarded) == guarded
    lowered_only = "float f(float s) { return pow(s, 2.0) * pow(s, 4.); }\n"
    assert defined_text(lowered_only) == lowered_only


def test_a_compile_error_names_the_students_pow(ctx):
    broken = "#version 330 core\nout vec4 c;\nvoid main() {\n    c = vec4(pow(vec3(0.5), 3.0), 1.0);\n}\n"
    with pytest.raises(ProgramBuildError) as err:
        build_program(ctx, ShaderSource("vertex", VERTEX, "t.vert"), ShaderSource("fragment", broken, "t.frag"))
    verdicts = err.value.verdicts
    assert "pow(vec3, float)" in verdicts[0].message
    assert all(v.line == 4 and "glgrade" not in v.message for v in verdicts)
    assert plain_names("no matching function for call to `glgrade_pow(vec3, float)'") == \
        "no matching function for call to `pow(vec3, float)'"


def _blank_comments_char_by_char(text: str) -> str:
    """The plain reading of GLSL's comments, one character at a time: the oracle of without_comments."""
    out, i, n = list(text), 0, len(text)
    while i < n:
        if text.startswith("//", i):
            j = text.find("\n", i)
            j = n if j < 0 else j
        elif text.startswith("/*", i):
            j = text.find("*/", i + 2)
            j = n if j < 0 else j + 2
        else:
            i += 1
            continue
        out[i:j] = [c if c == "\n" else " " for c in text[i:j]]
        i = j
    return "".join(out)


def test_comments_are_blanked_as_read_one_character_at_a_time():
    import random

    from grader.gl.defined import without_comments

    rng = random.Random(7)
    pieces = ["/", "*", "\n", "a", " ", "/*", "*/", "//", "\\", "x = 1;"]
    texts = ["".join(rng.choice(pieces) for _ in range(rng.randint(0, 40))) for _ in range(5000)]
    texts += [p.read_text(errors="replace") for p in sorted(Path(__file__).resolve().parents[2].glob("reference_shaders/**/*.frag"))]
    for text in texts:
        assert without_comments(text) == _blank_comments_char_by_char(text), repr(text)
