"""Verdict kinds are one closed set, with stable JSON ids and whose fault each is."""
from __future__ import annotations

import ast
import json
from dataclasses import asdict
from pathlib import Path

import pytest

from grader.model.result import SubmissionResult, Verdict
from grader.model.verdicts import KINDS, NOT_BUILT, Fault, Phase, VerdictKind, fault_of, kind_of

PACKAGE = Path(__file__).resolve().parents[2] / "grader"

# Ids results already carry (stores, platform files, CI logs): they never change.
STABLE_IDS = {"compile-error", "link-error", "missing-file", "file-too-large", "bad-archive", "bad-submission",
              "geometry-mismatch", "nan-output", "timeout", "crash", "grader-failed"}


def test_existing_ids_are_unchanged_and_every_kind_has_its_text_and_fault():
    assert STABLE_IDS <= {k.value for k in VerdictKind}
    assert set(KINDS) == set(VerdictKind)
    for k in VerdictKind:
        assert k.title and isinstance(k.fault, Fault) and isinstance(k.phase, Phase)


def test_a_kind_is_its_id_in_json_text_and_comparisons():
    v = Verdict(VerdictKind.TOO_SLOW, "slow")
    assert f"{v.id}" == str(v.id) == "too-slow" == v.id
    d = json.loads(json.dumps(asdict(v)))
    assert d["id"] == "too-slow"
    back = SubmissionResult.from_dict({"lab": "x", "passed": False, "score": 0, "max_score": 1, "errors": [d]})
    assert kind_of(back.errors[0].id) is VerdictKind.TOO_SLOW


def test_whose_fault():
    assert fault_of("compile-error") is Fault.STUDENT and fault_of("crash") is Fault.STUDENT
    assert fault_of("grader-failed") is Fault.GRADER and fault_of("lab-error") is Fault.TEACHER
    assert VerdictKind.GEOMETRY_MISMATCH not in NOT_BUILT and VerdictKind.INTERFACE_MISMATCH in NOT_BUILT
    with pytest.raises(ValueError):
        kind_of("no-such-verdict")


def _verdict_literals(tree: ast.AST):
    ids = {k.value for k in VerdictKind}
    for node in ast.walk(tree):
        if isinstance(node, ast.Call) and getattr(node.func, "id", getattr(node.func, "attr", None)) == "Verdict":
            args = node.args[:1] + [kw.value for kw in node.keywords if kw.arg == "id"]
            yield from (a for a in args if isinstance(a, ast.Constant) and isinstance(a.value, str))
        elif isinstance(node, ast.Compare):
            sides = [node.left, *node.comparators]
            if any(isinstance(s, ast.Attribute) and s.attr == "id" for s in sides):
                yield from (s for s in sides if isinstance(s, ast.Constant) and s.value in ids)


def test_no_module_makes_or_compares_a_verdict_with_a_bare_string():
    found = []
    for path in PACKAGE.rglob("*.py"):
        for node in _verdict_literals(ast.parse(path.read_text(), str(path))):
            found.append(f"{path.relative_to(PACKAGE)}:{node.lineno}: {node.value!r}")
    assert found == []
