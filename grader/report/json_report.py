"""The result as JSON that strict parsers accept (no NaN, no Infinity).

The encoding itself is the model's (``SubmissionResult.to_dict``), the one
codec every process and file shares; this sink only writes it.  Image paths
are left out: they point at temporary files.  The keys are documented, with a
JSON Schema, in docs/result-schema.md.
"""
from __future__ import annotations

from pathlib import Path
from typing import Any

from ..model.result import SubmissionResult, to_json_value

clean = to_json_value  # a value as strict JSON: NaN -> null, infinities -> "inf"/"-inf"


def result_to_json(result: SubmissionResult) -> dict[str, Any]:
    """A JSON-ready dict; ``SubmissionResult.from_dict`` reads it back (without the images)."""
    return result.to_dict()


def write_json(result: SubmissionResult, path: str | Path) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(result.to_json(indent=2) + "\n", encoding="utf-8")
    return path


def write_result(result: SubmissionResult, path: str | Path, *, show_hidden: bool = False) -> None:
    """The JSON sink (report/sinks.py): everything graded, hidden checks included when they were
    graded (the JSON is the record; ``show_hidden`` is for the reports a student reads)."""
    write_json(result, path)
