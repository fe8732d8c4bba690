"""What is wrong with a picture, said before any known mistake is named.

A *finding* is one observation about a student's render or shaders that is
true whatever the cause: the picture is black, one flat colour, its alpha is
not the contract's, a fragment input is never written.  Findings come first
in every report, because they explain the picture; a catalogue mistake is
named only when its own render explains it too (see grader/diagnose/match.py).

The kinds are a closed set, like the verdicts: a reporter can rely on them,
and a new kind is added here, with the order in which reports show it.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Mapping, Optional

from .message import Message, split
from .values import frozen_map

# kind -> what it means, in the order reports show them (the likeliest true cause first).
FINDING_KINDS: dict[str, str] = {
    "unwritten-output": "the fragment shader never writes its colour output",
    "unprovided-uniform": "the shader reads a uniform that this lab does not provide (it stays zero)",
    "unwritten-input": "a fragment shader input that the vertex shader never writes (it reads as zero)",
    "draw-refused": "OpenGL refused to draw with the program (a GL error), so nothing was drawn",
    "geometry": "the drawn shape differs from the reference",
    "nan-output": "the shader writes NaN or Inf",
    "empty": "nothing was drawn where the reference draws",
    "black": "the render is black where the reference is lit",
    "constant": "the render is one flat colour (a colour function returns one value) where the reference's varies",
    "alpha": "the output alpha is not the one the contract asks for (graded on its own)",
    "few-pixels": "only a few pixels differ; where they are",
    # Behavioural evidence (grader/diagnose/probing.py, fitting.py):
    "input-sensitivity": "which uniforms a term responds to, against the reference's",
    "fitted-model": "the model the student's term was fitted to",
}

# Findings that explain the whole picture: with one of them no catalogue mistake is
# named, since a mistake's render that happens to be dark too would be a wrong name.
EXPLAINS_PICTURE = frozenset({"draw-refused", "unwritten-output", "unwritten-input", "unprovided-uniform", "empty", "black",
                              "constant"})


@dataclass(frozen=True)
class Finding:
    """One true observation: its kind, the sentence a student reads, and the figures behind it."""

    kind: str
    message: str
    evidence: Mapping[str, Any] = field(default_factory=dict)  # JSON-able figures (never mutated)
    text: Optional[Message] = None  # ``message`` as its id and parameters, for reports in other languages

    def __post_init__(self):
        english, text = split(self.message, self.text)
        object.__setattr__(self, "message", english)
        object.__setattr__(self, "text", text)
        if self.kind not in FINDING_KINDS:
            raise ValueError(f"unknown finding kind {self.kind!r}; expected one of {', '.join(FINDING_KINDS)}")
        # The results' canonical, frozen form (result.py's codec round-trips it exactly).
        object.__setattr__(self, "evidence", frozen_map(self.evidence))

    @property
    def rank(self) -> int:
        return list(FINDING_KINDS).index(self.kind)



def in_report_order(findings) -> tuple[Finding, ...]:
    """Findings sorted by kind as FINDING_KINDS lists them (stable within a kind)."""
    return tuple(sorted(findings, key=lambda f: f.rank))


def explains_picture(findings) -> bool:
    return any(f.kind in EXPLAINS_PICTURE for f in findings)
