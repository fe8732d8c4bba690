"""Bounded text for size-limited results files: cut at lines, said where, never the image data."""
from __future__ import annotations

import copy
import re

from grader.report.budget import bounded, cut_list, cut_text, size


def test_cut_text_keeps_whole_lines_and_says_what_was_cut():
    text = "".join(f"error {i}: `q{i}' undeclared\n" for i in range(1000))
    cut = cut_text(text, 2000, "to fit")
    assert len(cut.encode()) < 2200 and cut.startswith("error 0: `q0' undeclared\n")
    body, note = cut.rsplit("\n", 1)
    assert all(line.startswith("error ") and line.endswith("undeclared") for line in body.split("\n"))
    kept = body.count("\n") + 1
    m = re.fullmatch(r"\[([\d,]+) more line\(s\) \((\d+) (kB|bytes)\) cut to fit\]", note)
    assert m and int(m.group(1).replace(",", "")) == 1000 - kept
    assert cut_text("short", 100, "x") == "short"


def test_cut_text_never_splits_a_character():
    text = "čřž" * 5000  # two bytes each, no newline
    cut = cut_text(text, 1001, "to fit")
    first, note = cut.split("\n")
    assert set(first) == set("čřž") and len(first.encode("utf-8")) == 1000  # 500 whole characters, not 500.5
    assert note.endswith("cut to fit]")


def test_cut_list():
    assert cut_list(["a", "b"], 5, "x") == ["a", "b"]
    assert cut_list([str(i) for i in range(10)], 3, "to fit") == ["0", "1", "2", "[7 more cut to fit]"]


def test_bounded_fits_leaves_the_input_and_the_images_alone():
    url = "data:image/png;base64," + "A" * 50_000
    d = {"message": "m", "output": "line\n" * 100_000, "format_errors": [f"e{i}" for i in range(20_000)],
         "tests": [{"name": "t", "output": "x\n" * 50_000}], "images": [{"label": "l", "url": url}]}
    before = copy.deepcopy(d)
    out = bounded(d, 200_000, "to fit")
    assert d == before, "the input is not changed"
    assert size(out) <= 200_000 and out["images"][0]["url"] == url and out["message"] == "m"
    assert out["format_errors"][-1].endswith("more cut to fit]") and "cut to fit]" in out["output"]
    assert bounded({"a": "b"}, 100, "x") == {"a": "b"}
