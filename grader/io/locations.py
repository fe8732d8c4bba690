"""Where glgrade's data lives: labs/, scenes/ and reference_shaders/.

Two places, searched in this order:

1. **the course**, a teacher's own folder (``glgrade init`` writes one), named
   by ``glgrade --course DIR`` or the ``GLGRADE_ROOT`` environment variable.
   It may hold any of labs/, scenes/ and reference_shaders/; what it holds
   comes first (a course lab, scene or reference file of the same name
   replaces the built-in one).
2. **the built-in data**: in an installed glgrade, ``grader/_data/`` (setup.py
   copies the repository's top-level folders there when the wheel is built);
   in a source checkout or an editable install, the top-level folders
   themselves.

The course reaches grading child processes through the environment
(``--course`` sets ``GLGRADE_ROOT``), so a course is one setting, not a
parameter threaded through every call.
"""
from __future__ import annotations

import os
from pathlib import Path
from typing import Optional

from ..model.errors import GraderError

DATA_FOLDERS = ("labs", "scenes", "reference_shaders")
COURSE_ENV = "GLGRADE_ROOT"

_PACKAGE = Path(__file__).resolve().parents[1]  # .../grader


def builtin_root() -> Path:
    """The folder holding the built-in labs/, scenes/ and reference_shaders/."""
    packaged = _PACKAGE / "_data"
    if (packaged / "labs").is_dir():
        return packaged
    return _PACKAGE.parent  # a checkout: the data folders sit beside grader/


def in_checkout() -> bool:
    """True when glgrade runs from a source tree (editable install or PYTHONPATH)."""
    return (_PACKAGE.parent / "pyproject.toml").is_file() and (_PACKAGE.parent / "labs").is_dir()


def checkout_root() -> Optional[Path]:
    return _PACKAGE.parent if in_checkout() else None


def course_root() -> Optional[Path]:
    """The course folder named by ``GLGRADE_ROOT``, checked; None when unset."""
    value = os.environ.get(COURSE_ENV)
    if not value:
        return None
    root = Path(value).expanduser().resolve()
    check_course_folder(root)
    return root


def check_course_folder(root: Path) -> None:
    if not root.is_dir():
        raise GraderError(f"{root}: the course folder does not exist ({COURSE_ENV} or --course)")
    if not any((root / name).is_dir() for name in DATA_FOLDERS):
        raise GraderError(f"{root}: not a course folder: it has none of {', '.join(n + '/' for n in DATA_FOLDERS)}"
                          " (glgrade init writes one)")


def data_roots() -> tuple[Path, ...]:
    """The course (if any) first, then the built-in data; never the same folder twice."""
    roots = [r for r in (course_root(), builtin_root()) if r is not None]
    return tuple(dict.fromkeys(roots))


def _dirs(name: str) -> tuple[Path, ...]:
    return tuple(r / name for r in data_roots() if (r / name).is_dir())


def labs_dirs() -> tuple[Path, ...]:
    return _dirs("labs")


def scenes_dirs() -> tuple[Path, ...]:
    return _dirs("scenes")


def reference_dirs() -> tuple[Path, ...]:
    return _dirs("reference_shaders")


def project_root() -> Path:
    """The built-in data's root (kept for tools that read the checkout's examples)."""
    return builtin_root()


def scenes_dir() -> Path:
    """The built-in scenes (the material presets' home)."""
    return builtin_root() / "scenes"


def labs_dir() -> Path:
    return builtin_root() / "labs"


def reference_dir() -> Path:
    """The built-in reference shaders (internal probes, the colour reference)."""
    return builtin_root() / "reference_shaders"
