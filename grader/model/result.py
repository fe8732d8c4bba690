"""Grading results: what a check found, as plain data that travels as JSON.

Results come back from child processes that ran untrusted shaders, so they
are (de)serialised from JSON only, never pickled.  The JSON schema is
documented in docs/result-schema.md.
"""
from __future__ import annotations

from dataclasses import asdict, dataclass, field
from typing import Any, Optional

from .findings import Finding


@dataclass
class Diagnosis:
    """A known mistake the student's picture looks like."""

    id: str
    message: str
    distance: Optional[float] = None  # mean error student <-> mutant
    reference_distance: Optional[float] = None  # mean error student <-> reference
    # How well the mutant's render explains the student's (grader/diagnose/match.py):
    # "exact" when the student would pass were the mutant the reference, "resembles"
    # within RESEMBLES_FACTOR of that; ``severity`` is that comparison's severity.
    confidence: Optional[str] = None
    severity: Optional[float] = None


@dataclass
class Verdict:
    """An infrastructure verdict (compile-error, link-error, timeout, crash, ...)."""

    id: str
    message: str
    stage: Optional[str] = None  # "vertex" / "fragment" for compile errors
    file: Optional[str] = None
    line: Optional[int] = None
    program: Optional[str] = None


@dataclass
class CheckResult:
    id: str
    title: str
    passed: bool
    score: float
    max_score: float
    message: str
    metrics: dict[str, Any] = field(default_factory=dict)
    time_s: float = 0.0
    diagnoses: list[Diagnosis] = field(default_factory=list)
    images: dict[str, str] = field(default_factory=dict)  # name -> PNG path
    hidden: bool = False
    scene: Optional[str] = None
    term: Optional[str] = None
    findings: list[Finding] = field(default_factory=list)  # image-level, shown before any diagnosis

    def to_dict(self) -> dict[str, Any]:
        d = asdict(self)
        d["findings"] = [f.to_dict() for f in self.findings]
        return d

    @classmethod
    def from_dict(cls, c: dict[str, Any]) -> "CheckResult":
        return cls(**{**c, "diagnoses": [Diagnosis(**x) for x in c.get("diagnoses", [])],
                      "findings": [Finding.from_dict(f) for f in c.get("findings", [])]})


@dataclass
class SubmissionResult:
    lab: str
    passed: bool
    score: float
    max_score: float
    checks: list[CheckResult] = field(default_factory=list)
    errors: list[Verdict] = field(default_factory=list)
    time_s: float = 0.0
    renderer: str = ""
    grader_version: str = ""
    skipped: list[str] = field(default_factory=list)  # what check left out, and why
    seed: Optional[int] = None
    files: dict[str, str] = field(default_factory=dict)  # file name -> sha256
    timings: dict[str, float] = field(default_factory=dict)  # step -> seconds
    # Submission-wide findings (alpha judged once, fragment inputs never written), shown first.
    findings: list[Finding] = field(default_factory=list)

    def to_dict(self) -> dict[str, Any]:
        d = asdict(self)
        d["checks"] = [c.to_dict() for c in self.checks]
        d["findings"] = [f.to_dict() for f in self.findings]
        return d

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> "SubmissionResult":
        d = dict(d)
        d["checks"] = [CheckResult.from_dict(c) for c in d.get("checks", [])]
        d["errors"] = [Verdict(**e) for e in d.get("errors", [])]
        d["findings"] = [Finding.from_dict(f) for f in d.get("findings", [])]
        return cls(**d)

    @classmethod
    def failed(cls, lab: str, max_score: float, verdict: Verdict, **kw) -> "SubmissionResult":
        """A result for a submission that could not be graded at all (score 0)."""
        return cls(lab=lab, passed=False, score=0.0, max_score=max_score, errors=[verdict], **kw)
