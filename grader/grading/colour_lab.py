"""Grading a colour lab's checks: the student's GLSL colour functions (grader/colour/)."""
from __future__ import annotations

from dataclasses import replace
from pathlib import Path
from typing import Optional, Sequence

from ..model.lab import CHECK_REPAIR_BUDGET_S, ColourCheck
from ..model.request import GradingRequest
from .lab_grader import LabOutcome, OnCheck


class ColourGrader:
    """The grader of ``kind = "colour"`` labs: one check per function, on the session's GL context."""

    check_type = ColourCheck

    def __init__(self, session):
        self.session = session

    def grade(self, request: GradingRequest, folder: Path, checks: Sequence[ColourCheck], *,
              on_check: Optional[OnCheck]) -> LabOutcome:
        # The request's passed_images: a colour check's pictures are few and cheap (grid plots);
        # all are written.  Its seed: a colour check's grid is fixed, nothing varies.  Imported here, not at the top:
        # a lighting lab's worker (every cold `glgrade check` of one) has no use for the
        # colour modules' import time.
        from ..colour.grade import grade_colour_checks

        notes: list[str] = []
        if request.repair_budget is None:
            request = replace(request, repair_budget=CHECK_REPAIR_BUDGET_S)
        results, verdicts = grade_colour_checks(self.session.ctx, request, folder, checks, notes=notes)
        for c in results:
            if on_check:
                on_check(c)
        return LabOutcome(tuple(results), tuple(verdicts), tuple(notes) + _read_notes(folder))


def _read_notes(folder: Path) -> tuple[str, ...]:
    """The note of a colour.glsl whose comments are not UTF-8 (read leniently, io/shaders.py),
    said as the lighting labs say it; a file that was refused has its verdict instead."""
    from ..colour.evaluate import STUDENT_FILE
    from ..io.shaders import read_student_file_noted
    from ..model.errors import SubmissionFileError
    from ..model.message import Message
    from ..model.text import printable

    try:
        _, note = read_student_file_noted(Path(folder), STUDENT_FILE)
    except SubmissionFileError:
        return ()
    if not note:
        return ()
    # a message's parameters are escaped where a report prints them (model/text.py's printable_tree)
    return (note if isinstance(note, Message) else printable(note),)
