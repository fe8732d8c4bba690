"""Shader text as data: one stage's source, and a textual patch of a reference file.

Both live in the model because io (reading files), gl (compiling) and the
mistake catalogue all speak of them, and none of those should import another
for a type.
"""
from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class ShaderSource:
    """One stage's GLSL text and the file name a student knows it by."""

    stage: str  # "vertex" or "fragment"
    text: str
    file: str
    # What the student is told about how the file was read (a comment that is not UTF-8).
    notes: tuple[str, ...] = ()


@dataclass(frozen=True)
class Patch:
    """Replace ``find`` by ``replace`` in one reference file (a catalogue mutation)."""

    file: str
    find: str
    replace: str
    count: int = 1  # how many occurrences must exist (and are all replaced)
