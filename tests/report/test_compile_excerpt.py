"""Compile errors come with the source lines they point at: Mesa reports a missing ';' on the
next line, so the line before is shown too; control characters in a file are escaped."""
from __future__ import annotations

import pytest
from rich.console import Console

from grader.gl.program import ProgramBuildError, build_program, source_excerpt
from grader.model.result import SubmissionResult
from grader.model.shader import ShaderSource
from grader.report.console import print_result

VERTEX = """#version 330 core
in vec3 position;
void main() { gl_Position = vec4(position, 1.0); }
"""
FRAGMENT = """#version 330 core
out vec4 colour;

void main()
{
    vec3 tint = vec3(0.5)

    colour = vec4(tint, 1.0);
}
"""


def test_a_missing_semicolon_shows_its_line_and_the_reported_one(ctx):
    with pytest.raises(ProgramBuildError) as info:
        build_program(ctx, ShaderSource("vertex", VERTEX, "phong.vert"), ShaderSource("fragment", FRAGMENT, "phong.frag"))
    (v,) = info.value.verdicts
    assert v.file == "phong.frag" and v.line == 8  # Mesa points at the token after the mistake
    assert v.source == ((6, "    vec3 tint = vec3(0.5)"), (8, "    colour = vec4(tint, 1.0);"))
    console = Console(record=True, width=80, color_system=None)
    print_result(SubmissionResult(lab="phong", max_score=1, errors=[v]), console)
    text = console.export_text()
    assert "phong.frag:8 (fragment)" in text
    assert "6 |     vec3 tint = vec3(0.5)" in text and "8 |     colour = vec4(tint, 1.0);" in text


def test_excerpts_are_escaped_and_bounded():
    (line,) = source_excerpt("\x1b[2Jevil();", 1)
    assert line == (1, "\\x1b[2Jevil();")
    assert len(source_excerpt("x" * 5000, 1)[0][1]) == 160
    assert source_excerpt("a\nb", 7) == ()


def test_the_source_lines_travel_through_the_json_codec_and_schema():
    import json
    import re
    from pathlib import Path

    import jsonschema

    from grader.model.result import Verdict, verdict_from_dict, verdict_to_dict

    v = Verdict("compile-error", "syntax error", stage="fragment", file="phong.frag", line=8,
                source=((6, "    vec3 tint = vec3(0.5)"), (8, "    colour = vec4(tint, 1.0);")))
    d = json.loads(json.dumps(verdict_to_dict(v)))
    assert verdict_from_dict(d) == v
    doc = (Path(__file__).resolve().parents[2] / "docs" / "result-schema.md").read_text()
    schema = json.loads(re.search(r"<!-- schema:start -->\s*```json\n(.*?)```", doc, re.S).group(1))
    jsonschema.validate(d, {"$schema": schema["$schema"], "$defs": schema["$defs"], "$ref": "#/$defs/error"})
