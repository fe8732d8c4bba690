"""The result as JSON that strict parsers accept (no NaN, no Infinity).

Image paths are left out: they point at temporary files.  The keys are
documented, with a JSON Schema, in docs/result-schema.md.
"""
from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

from ..model.result import CheckResult, SubmissionResult, Verdict


def clean(value: Any) -> Any:
    """``value`` with NaN turned into None, infinities into "inf"/"-inf", NumPy scalars into Python ones."""
    if isinstance(value, dict):
        return {str(k): clean(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [clean(v) for v in value]
    if isinstance(value, (bool, str)) or value is None:
        return value
    if hasattr(value, "item") and not isinstance(value, (int, float)):  # NumPy scalar
        return clean(value.item())
    if isinstance(value, int):
        return value
    if isinstance(value, float):
        if math.isnan(value):
            return None
        if math.isinf(value):
            return "inf" if value > 0 else "-inf"
        return value
    return str(value)


def _check(c: CheckResult) -> dict[str, Any]:
    return {
        "id": c.id,
        "title": c.title,
        "passed": bool(c.passed),
        "score": c.score,
        "max_score": c.max_score,
        "message": c.message,
        "metrics": c.metrics,
        "time_s": c.time_s,
        "diagnoses": [
            {"id": d.id, "message": d.message, "distance": d.distance, "reference_distance": d.reference_distance,
             "confidence": d.confidence, "severity": d.severity}
            for d in c.diagnoses
        ],
        "findings": [f.to_dict() for f in c.findings],
        "hidden": bool(c.hidden),
        "scene": c.scene,
        "term": c.term,
    }


def _error(v: Verdict) -> dict[str, Any]:
    out: dict[str, Any] = {"id": v.id, "message": v.message}
    for key in ("stage", "file", "line", "program"):
        if getattr(v, key) is not None:
            out[key] = getattr(v, key)
    return out


def result_to_json(result: SubmissionResult) -> dict[str, Any]:
    """A JSON-ready dict; ``SubmissionResult.from_dict`` reads it back (without the images)."""
    return clean(
        {
            "lab": result.lab,
            "passed": bool(result.passed),
            "score": result.score,
            "max_score": result.max_score,
            "checks": [_check(c) for c in result.checks],
            "errors": [_error(v) for v in result.errors],
            "time_s": result.time_s,
            "renderer": result.renderer,
            "grader_version": result.grader_version,
            "skipped": list(result.skipped),
            "seed": result.seed,
            "files": dict(result.files),
            "timings": dict(result.timings),
            "findings": [f.to_dict() for f in result.findings],
        }
    )


def dumps(result: SubmissionResult) -> str:
    return json.dumps(result_to_json(result), indent=2, ensure_ascii=False, allow_nan=False)


def write_json(result: SubmissionResult, path: str | Path) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(dumps(result) + "\n", encoding="utf-8")
    return path
