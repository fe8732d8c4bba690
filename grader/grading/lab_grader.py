"""The interface of a kind of lab's grader, and what grading a submission's checks gives.

Each kind of lab (lab.toml's ``kind``) has one grader: it owns its kind of
check (``check_type``: a LightingCheck or a ColourCheck), knows how to grade
it and says what went wrong in its own terms.  GradingSession picks the grader
by the lab's kind and builds the SubmissionResult from the outcome once, as
piglit's test classes each interpret their own results.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Mapping, Optional, Protocol, Sequence

from ..model.lab import CheckSpec
from ..model.request import GradingRequest
from ..model.findings import Finding
from ..model.result import CheckResult, Verdict

OnCheck = Callable[[CheckResult], None]


@dataclass(frozen=True)
class LabOutcome:
    """The checks a grader graded (in the lab's order) and what it has to say about the submission."""

    checks: tuple[CheckResult, ...]
    errors: tuple[Verdict, ...] = ()  # verdicts about the whole submission (compile errors, NaN output, ...)
    notes: tuple[str, ...] = ()  # what was left out or reused, and why
    timings: Mapping[str, float] = field(default_factory=dict)  # step -> seconds
    findings: tuple[Finding, ...] = ()  # about the whole submission (the alpha, inputs never written)
    extra_points: float = 0.0  # points of checks the grader adds beyond the lab's (the alpha check)
    skipped: tuple[str, ...] = ()  # ids of checks not graded and not counted (a note in ``notes`` says why)


class LabGrader(Protocol):
    """Grades the checks of one kind of lab (structural: graders need not import this)."""

    check_type: type[CheckSpec]

    def grade(self, request: GradingRequest, folder: Path, checks: Sequence[CheckSpec], *,
              on_check: Optional[OnCheck]) -> LabOutcome:
        """Grade ``checks`` (each a ``check_type``) of ``request.lab`` on the submission in ``folder``;
        ``on_check`` sees each check as it finishes.  The grader reads of ``request``
        (model/request.py) what its kind uses: its seed, its pictures (``artifacts``, None: none;
        for passed checks too unless ``passed_images`` is False), whether to diagnose, and the
        repair search's budget and ``show_edits``; a kind that has no search ignores those."""
        ...
