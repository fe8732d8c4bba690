"""A gradebook CSV for many submissions: student, score, max_score, then points per check.

A submission without a result (not handed in, not graded) gives empty cells, as
does a check a result does not contain, so that an LMS import leaves those grades alone.
"""
from __future__ import annotations

import csv
from pathlib import Path
from typing import Iterable, Optional, Sequence

from ..model.result import SubmissionResult
from ..model.text import one_line
from .i18n import DEFAULT, speaking
from .wording import number

# a cell starting like this is a formula to a spreadsheet
_FORMULA_START = ("=", "+", "-", "@", "\t", "\r")


def _safe(text: str) -> str:
    """A cell a spreadsheet shows as the text it is: a name's control characters and direction
    overrides escaped (model/text.py), a formula's first character quoted."""
    text = one_line(text)
    return "'" + text if text.startswith(_FORMULA_START) else text


def grade_row(student: str, result: Optional[SubmissionResult], check_ids: Sequence[str],
              name: Optional[str] = None) -> list[str]:
    """One row; ``name`` (the submission's original name) goes second when given."""
    who = [_safe(student)] + ([] if name is None else [_safe(name)])
    if result is None:
        return who + ["", ""] + [""] * len(check_ids)
    by_id = {c.id: c for c in result.checks}
    with speaking(DEFAULT):  # a gradebook's numbers are read by a program: a decimal point, whatever is spoken
        cells = [number(by_id[cid].score, 4) if cid in by_id else "" for cid in check_ids]
        return who + [number(result.score, 4), number(result.max_score, 4)] + cells


def write_grades_csv(
    rows: Iterable[tuple[str, Optional[SubmissionResult]]], path: str | Path, check_ids: Sequence[str],
    names: Optional[dict[str, str]] = None,
) -> Path:
    """``names``: student id -> the submission's original name, as a ``submission`` column after ``student``."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with path.open("w", newline="", encoding="utf-8") as f:
        writer = csv.writer(f)
        writer.writerow(["student", *(["submission"] if names is not None else []), "score", "max_score", *check_ids])
        for student, result in rows:
            writer.writerow(grade_row(student, result, check_ids, None if names is None else names.get(student, "")))
    return path


def write_class(rows: Iterable[tuple[str, Optional[SubmissionResult]]], path: str | Path, check_ids: Sequence[str],
                *, names: Optional[dict[str, str]] = None) -> Path:
    """The class sink (report/sinks.py): the gradebook."""
    return write_grades_csv(rows, path, check_ids, names=names)
