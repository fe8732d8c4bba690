"""GitHub Actions annotations and the job summary."""
from __future__ import annotations

import io

from grader.report.github import annotations, emit_github, markdown_summary
from report_samples import MISSING_SPECULAR, with_first_error


def test_compile_error_annotations(compile_error):
    assert annotations(compile_error) == [
        "::error file=phong.frag,line=12,title=compile error (fragment)::'vec3' : syntax error: syntax error [near \"nrm\"]",
        "::error file=phong.vert,line=30,title=compile error (vertex)::undeclared identifier 'uLightPos'",
    ]


def test_checks_not_graded_get_no_warning_of_their_own(compile_error, timed_out):
    assert all(line.startswith("::error") for line in annotations(compile_error))
    assert annotations(timed_out) == ["::error title=timeout::the shaders took longer than 60 s"]


def test_failed_check_warnings(some_fail):
    lines = annotations(some_fail)
    assert lines[0].startswith(f"::warning title=phong-specular::{MISSING_SPECULAR} (matches: no-specular)")
    assert lines[1].startswith("::warning title=phong-geometry::The object is not where")
    assert len(lines) == 2


def test_messages_and_properties_are_escaped(compile_error):
    changed = with_first_error(compile_error, message="line one\nline two 100%", file="shaders/a,b:c.frag")
    line = annotations(changed)[0]
    assert line == "::error file=shaders/a%2Cb%3Ac.frag,line=12,title=compile error (fragment)::line one%0Aline two 100%25"


def test_hidden_checks_are_not_annotated(with_hidden):
    assert annotations(with_hidden) == []
    assert annotations(with_hidden, show_hidden=True) == [
        "::warning title=hidden-lights::Lights are used in world space, not eye space. (matches: light-space) — "
        "max 181.0/255, mean 10.7/255, bad 18.30%25"  # % is escaped as %25
    ]


def test_markdown_summary(some_fail):
    md = markdown_summary(some_fail)
    assert md.startswith("## ❌ glgrade `phong`: 2/6 points")
    rows = [l for l in md.splitlines() if l.startswith("| `")]
    assert len(rows) == 3
    assert "| `phong-specular` | ❌ FAIL | 0/3 | 181.0/255 | 10.7/255 | 18.30% |" in rows[1]
    assert MISSING_SPECULAR in rows[1]
    assert "Spot light cones" in md


def test_markdown_compile_errors_in_a_code_block(compile_error):
    md = markdown_summary(compile_error)
    block = md.split("```text\n", 1)[1].split("```", 1)[0]
    assert "phong.frag:12 (fragment)" in block and "phong.vert:30 (vertex)" in block
    assert md.index("phong.vert:30") < md.index("| Check |")


def test_emit_in_github_actions(some_fail, tmp_path):
    summary = tmp_path / "summary.md"
    summary.write_text("earlier step\n")
    out = io.StringIO()
    emit_github(some_fail, env={"GITHUB_ACTIONS": "true", "GITHUB_STEP_SUMMARY": str(summary)}, stream=out)
    assert out.getvalue().count("::warning") == 2
    text = summary.read_text()
    assert text.startswith("earlier step\n## ❌ glgrade `phong`")


def test_emit_outside_github_actions_prints_nothing(some_fail):
    out = io.StringIO()
    emit_github(some_fail, env={}, stream=out)
    assert out.getvalue() == ""
