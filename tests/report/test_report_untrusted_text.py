"""A student's name and a shader's words carry no control characters, direction overrides or
markup into the gradebook, the HTML reports or Gradescope's page (issue 24, item 13)."""
from __future__ import annotations

import csv
import json

from grader.model.result import CheckResult, SubmissionResult, Verdict
from grader.model.verdicts import VerdictKind
from grader.report.csv_report import write_grades_csv
from grader.report.gradescope import gradescope_results, grader_failed_results, write_gradescope
from grader.report.html import render_html

NAME = "Mallory\x1b[2J\x07\u202eevil.zip\nsecond\tline"


def _result():
    check = CheckResult(id="ambient", title="Ambient", passed=False, max_score=2.0, message="wrong")
    error = Verdict(VerdictKind.COMPILE_ERROR, "#error <script>alert(1)</script>", file="phong.frag", line=3)
    return SubmissionResult(lab="lighting-terms", max_score=2.0, checks=[check], errors=[error])


def test_a_names_control_characters_and_overrides_are_escaped_in_the_gradebook(tmp_path):
    path = write_grades_csv([("mallory", _result())], tmp_path / "grades.csv", ["ambient"], names={"mallory": NAME})
    raw = path.read_text(encoding="utf-8")
    assert not any(ch in raw for ch in "\x1b\x07\u202e\t")
    (header, row) = list(csv.reader(raw.splitlines()))
    assert row[1] == "Mallory\\x1b[2J\\x07\\u202eevil.zip\\x0asecond\\x09line"


def test_an_html_title_with_a_name_shows_it_escaped(tmp_path):
    page = render_html(_result(), title=f"lighting-terms: {NAME}")
    head = page.split("</title>")[0]
    assert not any(ch in page for ch in "\x1b\x07\u202e")
    assert "Mallory\\x1b[2J\\x07\\u202eevil.zip\\x0asecond\\x09line" in head
    assert "<script>alert" not in page


def test_gradescope_is_told_every_text_is_plain(tmp_path):
    d = gradescope_results(_result())
    assert d["output_format"] == d["test_output_format"] == "text"
    assert all(t["output_format"] == "text" for t in d["tests"])
    assert any("<script>" in t["output"] for t in d["tests"])  # shown as the text it is, never as markup
    failed = grader_failed_results("MemoryError", 2.0)
    assert failed["output_format"] == failed["test_output_format"] == failed["tests"][0]["output_format"] == "text"
    written = json.loads(write_gradescope(d, tmp_path / "results.json").read_text())
    assert written["output_format"] == "text"
