"""The closed set of verdict kinds, each with whose fault it is.

A verdict is what ended or marred the grading of a submission as a whole
(it did not compile, it hung, the grader failed), as opposed to a check's
own pass or fail.  Like piglit's statuses, the kinds are one closed set:
every place that makes or reads a verdict names a ``VerdictKind`` member,
never a bare string, so a new kind is added here once, with its text and
its fault; ``kind_of`` refuses an id this version does not know.

The members are strings (``VerdictKind.TIMEOUT == "timeout"``), so results
keep their JSON ids, stable across versions: never rename a value.

Whose fault it is decides what happens next:

* ``student``: the submission's own doing; graded as it is, final.
* ``teacher``: the lab's files are wrong (a missing scene, a bad reference);
  not graded yet, regraded once the lab is fixed.
* ``grader``: glgrade or its machine failed; retried, and reported as
  ``grader-failed`` (not the student's fault) when it keeps failing.
"""
from __future__ import annotations

from dataclasses import dataclass
from enum import Enum

from .message import N_


class Fault(str, Enum):
    STUDENT = "student"
    TEACHER = "teacher"
    GRADER = "grader"

    __str__ = str.__str__
    __format__ = str.__format__


class Phase(str, Enum):
    """When the verdict arises, which says what of the submission was graded."""

    FILES = "files"  # reading the files: nothing was compiled
    BUILD = "build"  # compiling and linking: nothing was drawn
    RUN = "run"  # drawing: grading stopped part way, finished checks kept
    CHECK = "check"  # a finding of one or more graded checks, reported with them

    __str__ = str.__str__
    __format__ = str.__format__


@dataclass(frozen=True)
class KindInfo:
    title: str  # a short noun phrase for tables and headings (a message template: N_)
    fault: Fault
    phase: Phase


class VerdictKind(str, Enum):
    MISSING_FILE = "missing-file"
    FILE_TOO_LARGE = "file-too-large"
    BAD_ENCODING = "bad-encoding"
    BAD_ARCHIVE = "bad-archive"
    BAD_SUBMISSION = "bad-submission"
    COMPILE_ERROR = "compile-error"
    LINK_ERROR = "link-error"
    INTERFACE_MISMATCH = "interface-mismatch"
    GEOMETRY_MISMATCH = "geometry-mismatch"
    DRAW_REFUSED = "draw-refused"
    NAN_OUTPUT = "nan-output"
    TIMEOUT = "timeout"
    TOO_SLOW = "too-slow"
    CRASH = "crash"
    LAB_ERROR = "lab-error"
    GRADER_FAILED = "grader-failed"

    # The value in f-strings and str(), as the JSON id (a plain (str, Enum) would
    # print "VerdictKind.TIMEOUT" on Python 3.11).
    __str__ = str.__str__
    __format__ = str.__format__

    @property
    def info(self) -> KindInfo:
        return KINDS[self]

    @property
    def fault(self) -> Fault:
        return KINDS[self].fault

    @property
    def phase(self) -> Phase:
        return KINDS[self].phase

    @property
    def title(self) -> str:
        return KINDS[self].title


S, T, G = Fault.STUDENT, Fault.TEACHER, Fault.GRADER
KINDS: dict[VerdictKind, KindInfo] = {
    VerdictKind.MISSING_FILE: KindInfo(N_("a file the lab needs is missing"), S, Phase.FILES),
    VerdictKind.FILE_TOO_LARGE: KindInfo(N_("a file is too large to be a shader"), S, Phase.FILES),
    VerdictKind.BAD_ENCODING: KindInfo(N_("a file is not UTF-8 text"), S, Phase.FILES),
    VerdictKind.BAD_ARCHIVE: KindInfo(N_("the submitted archive cannot be unpacked safely"), S, Phase.FILES),
    VerdictKind.BAD_SUBMISSION: KindInfo(N_("the submission cannot be graded"), S, Phase.FILES),
    VerdictKind.COMPILE_ERROR: KindInfo(N_("a shader does not compile"), S, Phase.BUILD),
    VerdictKind.LINK_ERROR: KindInfo(N_("the shaders do not link"), S, Phase.BUILD),
    VerdictKind.INTERFACE_MISMATCH: KindInfo(N_("a uniform or input differs from the lab's interface"), S, Phase.BUILD),
    VerdictKind.GEOMETRY_MISMATCH: KindInfo(N_("the drawn shape differs from the reference"), S, Phase.CHECK),
    VerdictKind.DRAW_REFUSED: KindInfo(N_("OpenGL refused to draw with the program"), S, Phase.CHECK),
    VerdictKind.NAN_OUTPUT: KindInfo(N_("the shader writes NaN or Inf"), S, Phase.CHECK),
    VerdictKind.TIMEOUT: KindInfo(N_("grading ran past its time limit"), S, Phase.RUN),
    VerdictKind.TOO_SLOW: KindInfo(N_("a draw was far slower than the reference's"), S, Phase.RUN),
    VerdictKind.CRASH: KindInfo(N_("the shader crashed the grading process"), S, Phase.RUN),
    VerdictKind.LAB_ERROR: KindInfo(N_("the lab's own files are invalid"), T, Phase.FILES),
    VerdictKind.GRADER_FAILED: KindInfo(N_("the grader failed"), G, Phase.RUN),
}
del S, T, G
assert set(KINDS) == set(VerdictKind), "every verdict kind needs its KindInfo"

# Verdicts that mean the submission's files could not be built into programs:
# nothing was drawn, so no check could have passed.
NOT_BUILT = frozenset(k for k in VerdictKind if k.phase in (Phase.FILES, Phase.BUILD) and k.fault is Fault.STUDENT)


def kind_of(verdict_id: str) -> VerdictKind:
    """The kind of a stored verdict id; ValueError for an id this version does not know."""
    return VerdictKind(verdict_id)


def fault_of(verdict_id: str) -> Fault:
    return kind_of(verdict_id).fault
