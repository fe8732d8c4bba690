"""Every lab has a passing example in examples/submissions/ (its README's table), graded here with the hidden checks."""
from __future__ import annotations

import re
from pathlib import Path

import pytest

from grader.io.labs import list_labs
from grader.model.request import GradingRequest

EXAMPLES = Path(__file__).resolve().parents[1] / "examples" / "submissions"


def _table() -> dict[str, Path]:
    rows = re.findall(r"^\| `([\w-]+)` \| `([\w-]+)/`", (EXAMPLES / "README.md").read_text(), re.M)
    return {lab: EXAMPLES / folder for lab, folder in rows}


def test_every_lab_has_an_example():
    assert {lab.id for lab in list_labs()} <= set(_table())


@pytest.mark.parametrize("lab", list_labs(), ids=lambda lab: lab.id)
def test_the_example_passes_every_check(grading, lab):
    result = grading.grade(GradingRequest.of(lab, include_hidden=True, seed=3), _table()[lab.id])
    assert not result.errors and result.passed and result.score == lab.max_score, \
        [(c.id, c.message) for c in result.checks if not c.passed]
