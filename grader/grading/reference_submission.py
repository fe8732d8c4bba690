"""The lab's own reference solution written as a student would submit it, per kind of lab.

Used where a submission known to be correct is needed: ``glgrade validate`` proves a lab
with it, and isolation/sandbox.py grades it under a failing submission's limits to tell
whether the limits, not the submission, are what failed (a memory limit too low for the
grader itself fails the reference too).  A kind of lab registers its writer here.
"""
from __future__ import annotations

from pathlib import Path
from typing import Callable, Optional

from ..model.lab import LabSpec


def _colour(lab: LabSpec, folder: Path, mutant: Optional[str] = None) -> Path:
    from ..colour.diagnosis import load_catalogue, mutant_text, reference_text

    folder.mkdir(parents=True, exist_ok=True)
    text = mutant_text(load_catalogue()[mutant]) if mutant else reference_text()
    (folder / lab.files[0]).write_text(text, encoding="utf-8")
    return folder


def _lighting(lab: LabSpec, folder: Path, mutant: Optional[str] = None) -> Path:
    from ..diagnose.submission import write_reference_submission

    return write_reference_submission(lab, folder, mutant)


# lab.toml's kind -> the writer of its reference (or a catalogue mistake's) submission
WRITERS: dict[str, Callable[..., Path]] = {"lighting": _lighting, "colour": _colour}


def write_submission(lab: LabSpec, folder: Path, mutant: Optional[str] = None) -> Path:
    """Write ``lab``'s files into ``folder``: its references (``mutant`` applied where given)."""
    return WRITERS[lab.kind](lab, Path(folder), mutant)
