"""What a student can write reaches neither platform's page as markup or as a control
character (issue 24, item 13): Gradescope is told every text is plain (``output_format``,
``test_output_format``, ``test_name_format``, each test's ``output_format`` and
``name_format``); PrairieLearn has no such field (its documented results.json: gradable,
score, message, output, format_errors, tests, images), shows ``message`` and ``output``
through an ANSI-to-HTML converter (which escapes markup but reads ESC sequences as colours)
and escapes ``name`` and ``description`` in its template, so there the text must carry no
control character, which both writers make sure of for every string of the file."""
from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from grader.model.result import CheckResult, SubmissionResult, Verdict
from grader.model.verdicts import VerdictKind
from grader.report.gradescope import gradescope_results, write_gradescope
from grader.report.prairielearn import prairielearn_results, write_prairielearn

from .schemas import validate_gradescope, validate_prairielearn

ROOT = Path(__file__).resolve().parents[2]
RAW = ("\x1b", "\x07", "\u202e", "\x08", "\x9b")  # ESC, BEL, a right-to-left override, backspace, a C1 CSI
NAME = "Mallory\x1b[2J\x07\u202eevil.zip"
SCRIPT = "<script>alert(1)</script>"


def _inert(path: Path) -> dict:
    """The written file: none of RAW in its text, even JSON-escaped (a reader decodes \\u001b to ESC)."""
    text = path.read_text(encoding="utf-8")
    d = json.loads(text)
    strings = []

    def walk(v):
        if isinstance(v, str):
            strings.append(v)
        elif isinstance(v, dict):
            for k, x in v.items():
                walk(k), walk(x)
        elif isinstance(v, list):
            for x in v:
                walk(x)

    walk(d)
    assert not [s for s in strings if any(ch in s for ch in RAW)]
    return d


def _hostile_result() -> SubmissionResult:
    """A result whose words were built from raw text, as a path that forgot model/text.py's
    printable would build them (a name in a verdict, a driver's words in a check)."""
    check = CheckResult(id="ambient", title=f"Ambient {NAME}", passed=False, max_score=2.0,
                        message=f"the picture of {NAME} differs {SCRIPT}")
    error = Verdict(VerdictKind.MISSING_FILE, f"the submission has no phong.frag: skipped {NAME!s}")
    return SubmissionResult(lab="lighting-terms", max_score=2.0, checks=[check], errors=[error])


def test_every_string_either_platform_writes_is_printable_and_gradescope_reads_it_as_text(tmp_path):
    gs = _inert(write_gradescope(gradescope_results(_hostile_result()), tmp_path / "gs.json"))
    validate_gradescope(gs)
    assert gs["output_format"] == gs["test_output_format"] == gs["test_name_format"] == "text"
    assert all(t["output_format"] == t["name_format"] == "text" for t in gs["tests"])
    assert any("Mallory\\x1b[2J\\x07\\u202eevil.zip" in t["output"] for t in gs["tests"])  # said, as escapes
    pl = _inert(write_prairielearn(prairielearn_results(_hostile_result()), tmp_path / "pl.json"))
    validate_prairielearn(pl)
    assert "Mallory\\x1b[2J\\x07\\u202eevil.zip" in pl["tests"][0]["description"]


@pytest.mark.parametrize("platform", ["gradescope", "prairielearn"])
def test_an_error_directive_with_a_script_and_control_characters_comes_out_inert(tmp_path, platform):
    """A real run of each platform command on a student whose ``#error`` line carries a script
    tag, an ESC sequence, a bell and a direction override, beside an upload whose file name
    carries them too."""
    student = tmp_path / "student"
    student.mkdir()
    correct = ROOT / "examples" / "submissions" / "phong-correct"
    (student / "phong.vert").write_text((correct / "phong.vert").read_text())
    (student / "phong.frag").write_text(f"#version 330 core\n#error {SCRIPT} \x1b[31mred\x07 \u202eevil\n")
    (student / f"notes {NAME}.txt").write_text("stray")
    results = tmp_path / "results" / "results.json"
    option = "--submission" if platform == "gradescope" else "--student"
    proc = subprocess.run([sys.executable, "-m", "grader.cli", platform, "lighting-terms", option, str(student),
                           "--results", str(results), "--timeout", "60"],
                          capture_output=True, text=True, timeout=300, env=dict(os.environ))
    assert proc.returncode == 0, proc.stdout + proc.stderr
    d = _inert(results)
    text = json.dumps(d, ensure_ascii=False)
    assert SCRIPT in text  # the student's words are shown, as the text they are
    assert "\\\\x1b[31mred\\\\x07 \\\\u202eevil" in text  # the controls as visible escapes
    if platform == "gradescope":
        validate_gradescope(d)
        assert d["output_format"] == d["test_output_format"] == d["test_name_format"] == "text"
        assert all(t.get("output_format") == "text" and t.get("name_format") == "text" for t in d["tests"])
    else:
        validate_prairielearn(d)
        assert d["gradable"] is False  # a compile error: invalid input, no attempt lost
        assert not set(d) - {"gradable", "score", "message", "output", "format_errors", "tests", "images"}
