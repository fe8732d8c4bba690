"""`#line` renumbers what the compiler reports; the student is shown the line of the file too, and
that line's text (issue 24, item 8: `#line 2147483647` reported "line 2147483650" and showed
another line's text)."""
from __future__ import annotations

import pytest

from grader.gl.program import ProgramBuildError, build_program
from grader.model.interface import ES_PREFIX
from grader.model.shader import ShaderSource

VS = ShaderSource("vertex", "#version 330 core\nin vec3 position;\nvoid main() { gl_Position = vec4(position, 1.0); }\n",
                  "phong.vert")
VS_ES = ShaderSource("vertex", ES_PREFIX + "attribute vec3 position;\nvoid main() { gl_Position = vec4(position, 1.0); }\n",
                     "phong.vert")
BAD = "void main() { undeclared = 1.0; }"


def _error(ctx, text: str, vs=VS):
    with pytest.raises(ProgramBuildError) as info:
        build_program(ctx, vs, ShaderSource("fragment", text, "phong.frag"))
    return info.value.verdicts[0]


@pytest.mark.parametrize("text, line, says", [
    (f"#version 330 core\nout vec4 c;\n#line 2147483647\n\n\n{BAD}\n", 6, "the compiler says line 2147483649"),
    (f"#version 330 core\n#line 1\n// a comment\n{BAD}\n", 4, "the compiler says line 2"),
    (f"#version 120\n#line 10\n{BAD}\n", 3, "the compiler says line 11"),  # before 3.30: N + 1
    (f"{ES_PREFIX}precision mediump float;\n#line 20\n{BAD}\n", 3, "the compiler says line 20"),
])
def test_an_error_after_a_line_directive_names_the_files_own_line_and_shows_it(ctx, text, line, says):
    v = _error(ctx, text, VS_ES if text.startswith(ES_PREFIX) else VS)
    assert v.line == line and says in v.message and "#line directive on line" in v.message
    assert v.source[-1] == (line, BAD)


def test_our_own_es_prefix_is_not_the_students_and_the_excerpt_is_the_files(ctx):
    v = _error(ctx, f"{ES_PREFIX}precision mediump float;\n\n{BAD}\n", VS_ES)
    assert v.line == 3 and "#line" not in v.message
    assert v.source == ((1, "precision mediump float;"), (3, BAD))  # used to show the prefix's shifted lines


def test_a_line_number_from_a_macro_is_said_and_no_line_is_shown(ctx):
    v = _error(ctx, f"#version 330 core\n#define L 7\n#line L\n{BAD}\n")
    assert v.line is None and v.source == ()
    assert "line 7 as numbered by the #line directive on line 3; which line of the file that is cannot be told" in v.message


def test_two_lines_of_code_with_one_number_are_both_named(ctx):
    v = _error(ctx, f"#version 330 core\n#line 5\nfloat a = 1.0;\n#line 5\n{BAD}\n")
    assert v.line is None and "lines 3, 5 of the file all have that number" in v.message
