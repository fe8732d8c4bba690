"""The rich console report, read back from a recording Console."""
from __future__ import annotations

import re
from pathlib import Path

from rich.console import Console

from grader.model.lab import CheckSpec, LabSpec
from grader.report.console import print_labs, print_result
from report_samples import MISSING_SPECULAR


def text_of(result, **kw) -> str:
    console = Console(record=True, width=120, color_system=None)
    print_result(result, console, **kw)
    return console.export_text()


def flat(text: str) -> str:
    """The words of a table in reading order: box drawing gone, wrapped cells joined."""
    return " ".join(re.sub(r"[│┃┆┇┊┋║|━─═┏┓┗┛┡┩┌┐└┘├┤┬┴┼╇╈╭╮╰╯]", " ", text).split())


def test_header_table_and_diagnosis(some_fail):
    text = text_of(some_fail)
    assert "phong" in text and "2/6 points" in text
    assert "llvmpipe" in text
    for c in some_fail.checks:
        assert c.id in text
    assert "PASS" in text and "FAIL" in text
    assert f"{MISSING_SPECULAR} (matches: no-specular)" in flat(text)
    assert "181.0/255" in text and "18.30%" in text


def test_skipped_items_at_the_end(some_fail):
    text = text_of(some_fail)
    assert text.rindex("Spot light cones were not checked") > text.index("phong-geometry")


def test_compile_errors_come_before_the_table(compile_error, compile_error_bare):
    text = text_of(compile_error)
    assert "phong.frag:12 (fragment): 'vec3' : syntax error: syntax error [near \"nrm\"]" in text
    assert "phong.vert:30 (vertex): undeclared identifier 'uLightPos'" in text
    assert text.index("phong.vert:30") < text.index("phong-ambient")
    assert "FAIL" in text and "0/10 points" in text
    assert "not graded: the shaders did not compile" in flat(text)
    assert "phong.frag:12 (fragment)" in text_of(compile_error_bare)


def test_hidden_checks_are_only_counted_unless_asked(with_hidden):
    text = text_of(with_hidden)
    assert "visible-ok" in text
    assert "hidden-lights" not in text and "SECRET-HIDDEN-DETAIL" not in text
    assert "2 hidden checks: 1 passed" in text
    shown = flat(text_of(with_hidden, show_hidden=True))
    assert "hidden-lights" in shown and "Lights are used in world space, not eye space. (matches: light-space)" in shown


def test_nan_metrics_print(nan_metrics):
    text = text_of(nan_metrics)
    assert "n/a" in text and "inf" in text and "Some pixels are NaN or infinite." in text
    assert "nan-output" not in text  # the pipeline's verdict for the failed check is not repeated


def test_timeout_is_reported_with_the_checks_not_graded(timed_out):
    text = text_of(timed_out)
    assert "timeout: the shaders took longer than 60 s" in text
    assert text.index("timeout:") < text.index("phong-ambient")
    assert "not graded: the shaders took longer than 60 s" in flat(text)


def test_labs_table():
    lab = LabSpec(
        id="phong", title="Phong lighting", kind="lighting", root=Path("."), files=("phong.vert", "phong.frag"),
        checks=(CheckSpec("a", "A", 2.0), CheckSpec("b", "B", 1.5, hidden=True)),
    )
    console = Console(record=True, width=120, color_system=None)
    print_labs([lab], console)
    text = console.export_text()
    assert "phong" in text and "Phong lighting" in text and "lighting" in text
    assert "phong.vert" in text and "phong.frag" in text and "1 hidden" in text and "3.5" in text


def test_tables_fit_80_columns_without_cutting_words(with_hidden):
    """In a pipe rich has 80 columns: every word of the labs table and the check table is whole."""
    from grader.io.labs import list_labs

    console = Console(record=True, width=80, color_system=None)
    print_labs(list_labs(), console)
    print_result(with_hidden, console, show_hidden=True)
    text = console.export_text()
    assert "…" not in text
    assert max(len(line) for line in text.splitlines()) <= 80
    words = set(flat(text).split())
    for lab in list_labs():
        assert {lab.id, *lab.files, *lab.title.split()} <= words
    assert {c.id for c in with_hidden.checks} <= words


def test_long_identifiers_break_after_hyphens():
    from grader.report.console import _hyphenated

    assert _hyphenated("directional-attenuation-sum", 14) == "directional-\nattenuation-\nsum"
    assert _hyphenated("short", 3) == "short"  # one part longer than the column: rich folds it
    assert _hyphenated("a-b", 0) == "a-b"
