"""The gradebook CSV."""
from __future__ import annotations

import csv

from grader.report.csv_report import write_grades_csv


def read(path):
    with open(path, newline="", encoding="utf-8") as f:
        return list(csv.reader(f))


def test_rows_and_columns(all_pass, some_fail, tmp_path):
    ids = ["phong-ambient", "phong-diffuse", "phong-specular", "phong-full"]
    rows = read(write_grades_csv([("alice", all_pass), ("bob", some_fail), ("carol", None)], tmp_path / "g.csv", ids))
    assert rows[0] == ["student", "score", "max_score", *ids]
    assert rows[1] == ["alice", "8", "8", "2", "2", "", "4"]
    assert rows[2] == ["bob", "2", "6", "", "2", "0", ""]
    assert rows[3] == ["carol", "", "", "", "", "", ""]
    assert len(rows) == 4 and all(len(r) == 3 + len(ids) for r in rows)


def test_names_that_look_like_formulas_are_quoted(all_pass, tmp_path):
    rows = read(write_grades_csv([("=HYPERLINK(1)", all_pass), ("Šárka, Nováková", all_pass)], tmp_path / "g.csv", []))
    assert rows[1][0] == "'=HYPERLINK(1)"
    assert rows[2][0] == "Šárka, Nováková"


def test_original_submission_names_in_their_own_column(all_pass, tmp_path):
    names = {"Jose_Garcia~0a1b2c3d": "José García.zip", "x~00": "=cmd|' /C calc'!A0.zip"}
    rows = read(write_grades_csv([("Jose_Garcia~0a1b2c3d", all_pass), ("x~00", None)], tmp_path / "g.csv", [],
                                 names=names))
    assert rows[0] == ["student", "submission", "score", "max_score"]
    assert rows[1] == ["Jose_Garcia~0a1b2c3d", "José García.zip", "8", "8"]
    assert rows[2] == ["x~00", "'=cmd|' /C calc'!A0.zip", "", ""]
