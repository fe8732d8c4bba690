"""Where glgrade's data lives: scenes/, labs/ and reference_shaders/.

The data folders sit beside the package in the repository (glgrade is
installed editable, see README).  ``GLGRADE_ROOT`` points elsewhere, for
instance at a course's own copy with extra labs.
"""
from __future__ import annotations

import os
from pathlib import Path


def project_root() -> Path:
    env = os.environ.get("GLGRADE_ROOT")
    if env:
        return Path(env).resolve()
    return Path(__file__).resolve().parents[2]


def scenes_dir() -> Path:
    return project_root() / "scenes"


def labs_dir() -> Path:
    return project_root() / "labs"


def reference_dir() -> Path:
    return project_root() / "reference_shaders"
