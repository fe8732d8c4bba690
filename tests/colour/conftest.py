"""Helpers of the colour-lab tests.  The GL context is the suite's session
``ctx`` fixture (tests/conftest.py): one EGL context for the whole run."""
from __future__ import annotations

from pathlib import Path

import pytest

VARIANTS = Path(__file__).parent / "correct_variants"


@pytest.fixture(scope="session")
def colour_lab():
    from grader.io.labs import load_lab
    from grader.io.locations import labs_dir

    return load_lab(labs_dir() / "colour-models")


@pytest.fixture
def submit(tmp_path):
    """Write a colour.glsl into a fresh submission folder and return the folder."""
    counter = iter(range(10**6))

    def _submit(text: str) -> Path:
        folder = tmp_path / f"sub{next(counter)}"
        folder.mkdir()
        (folder / "colour.glsl").write_text(text, encoding="utf-8")
        return folder

    return _submit


@pytest.fixture(scope="session")
def checks_for(colour_lab):
    """The lab's checks of some functions, in the lab's order."""

    def _checks(functions):
        return [c for c in colour_lab.checks if c.function in set(functions)]

    return _checks
