"""A shader in a version of GLSL the renderer grading it does not compile (4.60 on llvmpipe's
OpenGL 4.5, 4.50 on softpipe's 3.3) is the grading machine's limit, not the student's mistake:
grader-failed, said so, never a compile error."""
from __future__ import annotations

import pytest

from grader.gl.program import ProgramBuildError, build_program, parse_compiler_log
from grader.model.shader import ShaderSource
from grader.model.verdicts import VerdictKind


def _sources(version: str):
    return (ShaderSource("vertex", f"#version {version}\nin vec3 p;\nvoid main() {{ gl_Position = vec4(p, 1.0); }}\n",
                         "phong.vert"),
            ShaderSource("fragment", f"#version {version}\nout vec4 c;\nvoid main() {{ c = vec4(1.0); }}\n",
                         "phong.frag"))


def test_a_real_version_this_renderer_lacks_is_the_grading_machines_limit(ctx):
    with pytest.raises(ProgramBuildError) as info:
        build_program(ctx, *_sources("460 core"))
    kinds = {v.id for v in info.value.verdicts}
    assert kinds == {VerdictKind.GRADER_FAILED}, info.value.verdicts
    assert all("not a mistake in your shader" in v.message for v in info.value.verdicts)


def test_a_version_that_does_not_exist_stays_the_students_compile_error(ctx):
    with pytest.raises(ProgramBuildError) as info:
        build_program(ctx, *_sources("470 core"))
    assert {v.id for v in info.value.verdicts} == {VerdictKind.COMPILE_ERROR}


def test_softpipes_words_for_a_4x_shader_are_read_the_same():
    log = ("vertex_shader\n=============\n0:1(10): error: GLSL 4.50 is not supported. Supported versions are: "
           "1.10, 1.20, 1.30, 1.40, 1.50, 3.30, 1.00 ES, and 3.00 ES\n")
    verdicts = parse_compiler_log(log, {"vertex": "flat.vert"}, "flat")
    assert [v.id for v in verdicts] == [VerdictKind.GRADER_FAILED]
