"""Grading results: what a check found, as immutable values that travel as JSON.

A result is built once, from its parts, and never patched: a check's score
follows from whether it passed, a submission's score and pass flag from its
checks and verdicts (as Otter-Grader's result totals and piglit's derived
statuses do).  Anything that adds to a result makes a new one
(``dataclasses.replace``, ``SubmissionResult.with_skipped``).

Results come back from child processes that ran untrusted shaders, so they
are (de)serialised from JSON only, never pickled, by the one codec at the end
of this module.  Its JSON is strict (no ``NaN`` or ``Infinity`` tokens) and
the round trip is exact: ``SubmissionResult.from_dict(r.to_dict(images=True))
== r``, infinities and NaN included.  The schema is docs/result-schema.md.
"""
from __future__ import annotations

import json
import math
from dataclasses import dataclass, field, replace
from typing import Any, Iterable, Mapping, Optional

from .findings import Finding
from .message import Message, split, text_from_json, text_to_json
from .values import NOT_MEASURED, frozen_map as _frozen_map, plain, real as _real
from .verdicts import Fault, VerdictKind, kind_of

def _set(obj, **values) -> None:
    """Assign normalised fields in a frozen dataclass's __post_init__."""
    for name, value in values.items():
        object.__setattr__(obj, name, value)


@dataclass(frozen=True)
class Diagnosis:
    """A known mistake the student's picture looks like."""

    id: str
    message: str
    distance: float = NOT_MEASURED  # mean error student <-> mutant
    reference_distance: float = NOT_MEASURED  # mean error student <-> reference
    # How well the mutant's render explains the student's (grader/diagnose/match.py):
    # "exact" when the student would pass were the mutant the reference, "resembles"
    # within RESEMBLES_FACTOR of that; ``severity`` is that comparison's severity.
    confidence: Optional[str] = None
    severity: float = NOT_MEASURED
    text: Optional[Message] = None  # ``message`` as its id and parameters (model/message.py)

    def __post_init__(self) -> None:
        _set(self, **dict(zip(("message", "text"), split(self.message, self.text))))
        _set(self, distance=_real(self.distance), reference_distance=_real(self.reference_distance),
             severity=_real(self.severity))


@dataclass(frozen=True)
class Repair:
    """A verified edit of the student's own code: applied, it makes the checks ``fixes`` pass
    and breaks no passing visible check (grader/grading/repair.py).  ``after`` is None where
    the lab shows only where and what kind of change (``[feedback] repairs = "line"``)."""

    file: str
    line: int
    column: int
    before: str  # the code the edit replaces
    after: Optional[str]
    change: str  # the kind of change in words; with the code where the lab shows edits
    fixes: tuple[str, ...]  # check ids it makes pass (visible checks only)
    operator: str = ""
    source_line: str = ""  # the whole line, as the student wrote it
    verified: bool = True
    excerpt: tuple[tuple[int, str], ...] = ()  # (line number, text) around the line, for the reports
    change_text: Optional[Message] = None  # ``change`` as its id and parameters

    def __post_init__(self) -> None:
        _set(self, **dict(zip(("change", "change_text"), split(self.change, self.change_text))))
        _set(self, line=int(self.line), column=int(self.column), fixes=tuple(str(f) for f in self.fixes),
             verified=bool(self.verified), excerpt=tuple((int(n), str(t)) for n, t in self.excerpt))


@dataclass(frozen=True)
class Verdict:
    """An infrastructure verdict (compile-error, link-error, timeout, crash, ...).

    ``id`` is one of the closed set of model/verdicts.py (a VerdictKind, equal to its
    JSON string); an id this version does not know is refused where the verdict is
    made, or read back from a worker or a file.
    """

    id: VerdictKind
    message: str
    stage: Optional[str] = None  # "vertex" / "fragment" for compile errors
    file: Optional[str] = None
    line: Optional[int] = None
    program: Optional[str] = None
    # Compile errors: (line number, text) of the source lines shown with the message: the
    # reported line and the code line before it (Mesa reports a missing ';' on the next line).
    source: tuple[tuple[int, str], ...] = ()
    text: Optional[Message] = None  # ``message`` as its id and parameters

    def __post_init__(self) -> None:
        _set(self, **dict(zip(("message", "text"), split(self.message, self.text))))
        _set(self, id=kind_of(self.id), source=tuple((int(n), str(text)) for n, text in self.source))

    @property
    def fault(self) -> Fault:
        """Whose fault it is: the student's, the teacher's or the grader's."""
        return self.id.fault


@dataclass(frozen=True)
class CheckResult:
    """The outcome of one check; ``score`` follows from ``passed`` and ``max_score``."""

    id: str
    title: str
    passed: bool
    max_score: float
    message: str
    metrics: Mapping[str, Any] = field(default_factory=dict)
    time_s: float = 0.0
    diagnoses: tuple[Diagnosis, ...] = ()
    images: Mapping[str, str] = field(default_factory=dict)  # name -> PNG path
    hidden: bool = False
    scene: Optional[str] = None
    term: Optional[str] = None
    findings: tuple[Finding, ...] = ()  # image-level, said before any diagnosis (model/findings.py)
    repairs: tuple[Repair, ...] = ()  # verified edits that make this check pass, the first the one shown
    text: Optional[Message] = None  # ``message`` as its id and parameters

    def __post_init__(self) -> None:
        _set(self, **dict(zip(("message", "text"), split(self.message, self.text))))
        _set(self, passed=bool(self.passed), max_score=float(self.max_score), metrics=_frozen_map(self.metrics),
             time_s=_real(self.time_s), diagnoses=tuple(self.diagnoses), images=_frozen_map(self.images, str),
             hidden=bool(self.hidden), findings=tuple(self.findings), repairs=tuple(self.repairs))

    @classmethod
    def of(cls, spec, *, passed: bool, message: str, **kw) -> "CheckResult":
        """The result of check ``spec`` (a CheckSpec): its id, title, points, hidden flag, and the
        scene and term of a check that has them (a lighting check)."""
        fields = dict(id=spec.id, title=spec.title, max_score=spec.points, hidden=spec.hidden,
                      scene=getattr(spec, "scene", None), term=getattr(spec, "term", None))
        return cls(**{**fields, **kw}, passed=passed, message=message)

    @property
    def score(self) -> float:
        return self.max_score if self.passed else 0.0


@dataclass(frozen=True)
class SubmissionResult:
    """One submission's grading: its checks and the verdicts about it.

    ``score`` is the sum of the checks' scores; ``passed`` holds when there are
    checks, every one passed, and no verdict stopped or limited grading.
    """

    lab: str
    max_score: float
    checks: tuple[CheckResult, ...] = ()
    errors: tuple[Verdict, ...] = ()
    time_s: float = 0.0
    renderer: str = ""
    grader_version: str = ""
    skipped: tuple[str, ...] = ()  # what check left out, and why
    seed: Optional[int] = None
    files: Mapping[str, str] = field(default_factory=dict)  # file name -> sha256
    timings: Mapping[str, float] = field(default_factory=dict)  # step -> seconds
    # Judged once for the whole submission (the alpha, inputs never written), shown first.
    findings: tuple[Finding, ...] = ()
    # The notes of ``skipped`` that were given as messages, by their English text.
    skipped_text: Mapping[str, Message] = field(default_factory=dict)

    def __post_init__(self) -> None:
        texts = dict(self.skipped_text)
        texts.update((s.english, s) for s in self.skipped if isinstance(s, Message))
        _set(self, skipped_text=_frozen_map(texts, lambda m: m))
        _set(self, max_score=float(self.max_score), checks=tuple(self.checks), errors=tuple(self.errors),
             time_s=_real(self.time_s), skipped=tuple(str(s) for s in self.skipped),
             seed=None if self.seed is None else int(self.seed), files=_frozen_map(self.files, str),
             timings=_frozen_map(self.timings, _real), findings=tuple(self.findings))

    @property
    def score(self) -> float:
        return float(sum(c.score for c in self.checks))

    @property
    def passed(self) -> bool:
        return bool(self.checks) and all(c.passed for c in self.checks) and not self.errors

    @classmethod
    def failed(cls, lab: str, max_score: float, verdict: Verdict, **kw) -> "SubmissionResult":
        """A result for a submission that could not be graded at all (score 0)."""
        return cls(lab=lab, max_score=max_score, errors=(verdict,), **kw)

    def with_skipped(self, notes: Iterable[str]) -> "SubmissionResult":
        """This result with more sentences on what was not checked."""
        return replace(self, skipped=self.skipped + tuple(notes))

    # -- the JSON codec ---------------------------------------------------------
    def to_dict(self, *, images: bool = False) -> dict[str, Any]:
        """Strict-JSON-ready data (docs/result-schema.md).  Image paths point at
        temporary files, so they are left out unless ``images`` (the worker
        protocol and the class store keep them)."""
        return {
            "lab": self.lab,
            "passed": self.passed,
            "score": self.score,
            "max_score": self.max_score,
            "checks": [check_to_dict(c, images=images) for c in self.checks],
            "errors": [verdict_to_dict(v) for v in self.errors],
            "time_s": to_json_value(self.time_s),
            "renderer": self.renderer,
            "grader_version": self.grader_version,
            "skipped": list(self.skipped),
            "seed": self.seed,
            "files": dict(self.files),
            "timings": to_json_value(dict(self.timings)),
            "findings": [finding_to_dict(f) for f in self.findings],
            **({"skipped_text": [text_to_json(self.skipped_text.get(s)) for s in self.skipped]}
               if self.skipped_text else {}),
        }

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> "SubmissionResult":
        """The result ``to_dict`` wrote; ``passed`` and ``score`` are derived again, never read."""
        return cls(
            lab=d["lab"], max_score=d["max_score"],
            checks=[check_from_dict(c) for c in d.get("checks", [])],
            errors=[verdict_from_dict(v) for v in d.get("errors", [])],
            time_s=d.get("time_s", 0.0), renderer=d.get("renderer", ""), grader_version=d.get("grader_version", ""),
            skipped=d.get("skipped", []), seed=d.get("seed"), files=d.get("files", {}), timings=d.get("timings", {}),
            findings=[finding_from_dict(f) for f in d.get("findings", [])],
            skipped_text={s: text_from_json(t) for s, t in zip(d.get("skipped", []), d.get("skipped_text", []))
                          if t},
        )

    def to_json(self, *, images: bool = False, indent: Optional[int] = None) -> str:
        return dumps(self.to_dict(images=images), indent=indent)

    @classmethod
    def from_json(cls, text: str) -> "SubmissionResult":
        return cls.from_dict(json.loads(text))


def to_json_value(value: Any) -> Any:
    """A measured value in strict JSON: NaN as null, infinities as "inf"/"-inf"."""
    value = plain(value)
    if isinstance(value, dict):
        return {k: to_json_value(v) for k, v in value.items()}
    if isinstance(value, list):
        return [to_json_value(v) for v in value]
    if isinstance(value, float) and not math.isfinite(value):
        return None if math.isnan(value) else ("inf" if value > 0 else "-inf")
    return value


def dumps(data: Any, indent: Optional[int] = None) -> str:
    """Strict JSON: a NaN or infinity that escaped the codec is an error here, not a token."""
    return json.dumps(data, indent=indent, ensure_ascii=False, allow_nan=False)


def dumps_by_line(data: Mapping[str, Any]) -> str:
    """``dumps`` of a dict, one key to a line and each element of a list of objects (the checks)
    on a line of its own: readable and diffable line by line, and written by json's C encoder,
    which ``indent`` turns off (32 results of a class: 0.43 s indented, a tenth of it so)."""
    lines = []
    for key, value in data.items():
        if isinstance(value, list) and value and all(isinstance(v, dict) for v in value):
            items = ",\n".join("    " + dumps(v) for v in value)
            lines.append(f"  {dumps(key)}: [\n{items}\n  ]")
        else:
            lines.append(f"  {dumps(key)}: {dumps(value)}")
    return "{\n" + ",\n".join(lines) + "\n}" if lines else "{}"


def check_to_dict(c: CheckResult, *, images: bool = False) -> dict[str, Any]:
    out = {
        "id": c.id, "title": c.title, "passed": c.passed, "score": c.score, "max_score": c.max_score,
        "message": c.message, "metrics": to_json_value(dict(c.metrics)), "time_s": to_json_value(c.time_s),
        "diagnoses": [
            {"id": d.id, "message": d.message, "distance": to_json_value(d.distance),
             "reference_distance": to_json_value(d.reference_distance), "confidence": d.confidence,
             "severity": to_json_value(d.severity), **_text(d.text)}
            for d in c.diagnoses
        ],
        "findings": [finding_to_dict(f) for f in c.findings],
        "repairs": [repair_to_dict(r) for r in c.repairs],
        "hidden": c.hidden, "scene": c.scene, "term": c.term, **_text(c.text),
    }
    if images:
        out["images"] = dict(c.images)
    return out


def check_from_dict(d: Mapping[str, Any]) -> CheckResult:
    # plain() reads null back as NaN and "inf"/"-inf" as infinities: exactly what to_json_value wrote
    return CheckResult(
        id=d["id"], title=d.get("title", d["id"]), passed=d["passed"], max_score=d["max_score"],
        message=d.get("message", ""), metrics=d.get("metrics", {}), time_s=d.get("time_s", 0.0),
        diagnoses=[Diagnosis(x["id"], x.get("message", ""), x.get("distance"), x.get("reference_distance"),
                             x.get("confidence"), x.get("severity"), text_from_json(x.get("text")))
                   for x in d.get("diagnoses", [])],
        images=d.get("images") or {}, hidden=d.get("hidden", False), scene=d.get("scene"), term=d.get("term"),
        findings=[finding_from_dict(f) for f in d.get("findings", [])],
        repairs=[repair_from_dict(r) for r in d.get("repairs", [])],
        text=text_from_json(d.get("text")),
    )


def _text(m: Optional[Message], key: str = "text") -> dict[str, Any]:
    """The message form of a sentence, beside its English (left out when there is none)."""
    return {} if m is None else {key: m.to_dict()}


def repair_to_dict(r: Repair) -> dict[str, Any]:
    return {"file": r.file, "line": r.line, "column": r.column, "before": r.before, "after": r.after,
            "change": r.change, "fixes": list(r.fixes), "operator": r.operator, "source_line": r.source_line,
            "verified": r.verified, "excerpt": [[n, t] for n, t in r.excerpt], **_text(r.change_text, "change_text")}


def repair_from_dict(d: Mapping[str, Any]) -> Repair:
    return Repair(d["file"], d["line"], d["column"], d.get("before", ""), d.get("after"), d.get("change", ""),
                  d.get("fixes", ()), d.get("operator", ""), d.get("source_line", ""), d.get("verified", True),
                  [tuple(x) for x in d.get("excerpt", ())], text_from_json(d.get("change_text")))


def finding_to_dict(f: Finding) -> dict[str, Any]:
    return {"kind": f.kind, "message": f.message, "evidence": to_json_value(dict(f.evidence)), **_text(f.text)}


def finding_from_dict(d: Mapping[str, Any]) -> Finding:
    return Finding(str(d["kind"]), str(d["message"]), plain(d.get("evidence") or {}), text_from_json(d.get("text")))


_VERDICT_OPTIONAL = ("stage", "file", "line", "program")


def verdict_to_dict(v: Verdict) -> dict[str, Any]:
    """Optional keys are left out when unknown (never null)."""
    out: dict[str, Any] = {"id": v.id, "message": v.message}
    out.update({k: getattr(v, k) for k in _VERDICT_OPTIONAL if getattr(v, k) is not None})
    if v.source:
        out["source"] = [[n, text] for n, text in v.source]
    out.update(_text(v.text))
    return out


def verdict_from_dict(d: Mapping[str, Any]) -> Verdict:
    return Verdict(d["id"], d["message"], **{k: d.get(k) for k in _VERDICT_OPTIONAL},
                   source=tuple((int(n), str(text)) for n, text in d.get("source", ())),
                   text=text_from_json(d.get("text")))
