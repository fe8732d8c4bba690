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

from ..model.lab import CheckSpec, LabSpec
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

    def grade(self, lab: LabSpec, folder: Path, checks: Sequence[CheckSpec], *, seed: Optional[int],
              artifacts: Optional[Path], diagnose: bool, on_check: Optional[OnCheck],
              passed_images: bool = True, repair_budget: Optional[float] = None,
              show_edits: bool = False) -> LabOutcome:
        """Grade ``checks`` (each a ``check_type``) of ``lab`` on the submission in ``folder``;
        ``on_check`` sees each check as it finishes; pictures go to ``artifacts`` (None: none),
        for passed checks too unless ``passed_images`` is False."""
        ...
