"""A submission folder: the folder a student points glgrade at, holding the lab's files."""
from __future__ import annotations

from pathlib import Path

from ..model.errors import GraderError
from ..model.lab import LabSpec


def require_submission_folder(lab: LabSpec, folder: str | Path) -> Path:
    """``folder`` as a Path when it is a folder holding every file of ``lab``; else a
    GraderError that says what is missing (a usage problem: nothing is graded)."""
    folder = Path(folder)
    if not folder.is_dir():
        raise GraderError(f"{folder}: not a folder (a submission is a folder holding {', '.join(lab.files)})")
    missing = [f for f in lab.files if not (folder / f).is_file()]
    if missing:
        raise GraderError(f"{folder}: missing {', '.join(missing)} (lab {lab.id} needs {', '.join(lab.files)})")
    return folder
