"""Two submissions of a class whose code is alike: what the class report shows of them.

Similar is what it says: the same token fingerprints after comments, layout, the
names of the student's own identifiers and the spelling of literals are set aside
(grader/classroom/similarity.py).  It is a reason for a teacher to look at both, never
a finding of copying: two students can reach the same code from the same lecture.
"""
from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class SharedRegion:
    """Character ranges [start, end) of one file that the other submission shares."""
    file: str
    start: int
    end: int


@dataclass(frozen=True)
class SimilarSide:
    student: str
    shared: float  # the share of this submission's fingerprinted tokens that the other has too
    files: tuple[tuple[str, str], ...]  # (file name, its text) as submitted
    regions: tuple[SharedRegion, ...]


@dataclass(frozen=True)
class SimilarPair:
    a: SimilarSide
    b: SimilarSide

    @property
    def shared(self) -> float:
        """The two shares' mean, by which pairs are ordered."""
        return (self.a.shared + self.b.shared) / 2
