"""The lab's own reference solution written as a student would submit it, per kind of lab.

Used where a submission known to be correct is needed: ``glgrade validate`` proves a lab
with it, and isolation/sandbox.py grades it under a failing submission's limits to tell
whether the limits, not the submission, are what failed (a memory limit too low for the
grader itself fails the reference too).  A kind of lab registers its writer in io/lab_kinds.py.
"""
from __future__ import annotations

from pathlib import Path
from typing import Optional

from ..model.lab import LabSpec


def write_submission(lab: LabSpec, folder: Path, mutant: Optional[str] = None) -> Path:
    """Write ``lab``'s files into ``folder``: its references (``mutant`` applied where given),
    by the writer its kind registers (io/lab_kinds.py)."""
    from ..io.lab_kinds import KINDS

    return KINDS[lab.kind].load("reference_submission")(lab, Path(folder), mutant)
