"""The platforms' results.json formats as JSON Schemas, written from their documentation.

Gradescope: "Autograder Specifications", the results.json section (top-level score,
execution_time, output, visibility, stdout_visibility, extra_data, tests[] with score,
max_score, status, name, number, output, tags, visibility, extra_data).
PrairieLearn: "External Grading", the grading-results section (gradable, score in
0..1, message, output, format_errors, tests[] with name, description, points,
max_points, message, output, images[]; images[] of {label, url}).  Both reject keys
outside the documented ones here, so a typo in a sink fails.
"""
from __future__ import annotations

import jsonschema

VISIBILITY = {"enum": ["hidden", "after_due_date", "after_published", "visible"]}
FORMAT = {"enum": ["text", "html", "simple_format", "md", "ansi"]}
NUMBER = {"type": "number"}

GRADESCOPE = {
    "type": "object",
    "additionalProperties": False,
    "required": ["tests"],
    "properties": {
        "score": NUMBER, "max_score": NUMBER, "execution_time": NUMBER,
        "output": {"type": "string"}, "output_format": FORMAT, "test_output_format": FORMAT,
        "test_name_format": FORMAT, "visibility": VISIBILITY, "stdout_visibility": VISIBILITY,
        "extra_data": {"type": "object"},
        "leaderboard": {"type": "array"},
        "tests": {
            "type": "array",
            "items": {
                "type": "object",
                "additionalProperties": False,
                "required": ["name"],
                "properties": {
                    "score": NUMBER, "max_score": NUMBER, "status": {"enum": ["passed", "failed"]},
                    "name": {"type": "string", "minLength": 1}, "name_format": FORMAT,
                    "number": {"type": "string"}, "output": {"type": "string"}, "output_format": FORMAT,
                    "tags": {"type": "array", "items": {"type": "string"}}, "visibility": VISIBILITY,
                    "extra_data": {"type": "object"},
                },
            },
        },
    },
}

_IMAGE = {"type": "object", "required": ["url"], "additionalProperties": False,
          "properties": {"label": {"type": "string"}, "url": {"type": "string"}}}

PRAIRIELEARN = {
    "type": "object",
    "additionalProperties": False,
    "required": ["gradable"],
    "properties": {
        "gradable": {"type": "boolean"},
        "score": {"type": "number", "minimum": 0, "maximum": 1},
        "message": {"type": "string"}, "output": {"type": "string"},
        "format_errors": {"oneOf": [{"type": "string"}, {"type": "array", "items": {"type": "string"}}]},
        "images": {"type": "array", "items": _IMAGE},
        "tests": {
            "type": "array",
            "items": {
                "type": "object",
                "additionalProperties": False,
                "required": ["name"],
                "properties": {
                    "name": {"type": "string"}, "description": {"type": "string"},
                    "points": NUMBER, "max_points": NUMBER, "message": {"type": "string"},
                    "output": {"type": "string"}, "images": {"type": "array", "items": _IMAGE},
                },
            },
        },
    },
}


def validate_gradescope(d: dict) -> None:
    jsonschema.validate(d, GRADESCOPE)
    for t in d["tests"]:
        if "score" in t and "max_score" in t and t["max_score"] > 0:
            assert 0 <= t["score"] <= t["max_score"], t
    if "score" not in d:
        assert all("score" in t for t in d["tests"]), "without a top-level score every test needs one"


def validate_prairielearn(d: dict) -> None:
    jsonschema.validate(d, PRAIRIELEARN)
    if d["gradable"]:
        assert "score" in d
