"""The student-style corpus (tests/submissions/corpus/*/expected.toml): each submission
gets its true findings and no wrong mistake name; correct rewrites pass.

One runner for every case folder (the keys are in tests/submissions/corpus/README.md):
image-level finding kinds and naming rules (issue 10's findings half), and the mistake
ids behaviour must name first (its diagnosis half, docs/diagnosis.md).
"""
from __future__ import annotations

import tomllib
from pathlib import Path

import pytest

from grader.io.labs import find_lab
from grader.report import wording
from grader.model.request import GradingRequest

CORPUS = Path(__file__).resolve().parents[1] / "submissions" / "corpus"
KEYS = {"lab", "passes", "verdicts", "findings", "allowed", "finding_kinds", "no_findings", "named", "never_named",
        "message_contains", "leads_with", "checks", "description"}
CHECK_KEYS = {"passed", "finding_kinds", "named"}


def _cases():
    return sorted(p.parent for p in CORPUS.glob("*/expected.toml"))


def _expected(folder: Path) -> dict:
    data = tomllib.loads((folder / "expected.toml").read_text(encoding="utf-8"))
    unknown = set(data) - KEYS
    assert not unknown, f"{folder.name}/expected.toml: unknown keys {sorted(unknown)}"
    for cid, spec in data.get("checks", {}).items():
        assert not set(spec) - CHECK_KEYS, f"{folder.name}: checks.{cid}: unknown keys {sorted(set(spec) - CHECK_KEYS)}"
    return data


@pytest.mark.parametrize("folder", _cases(), ids=lambda p: p.name)
def test_corpus_case(grading, folder):
    exp = _expected(folder)
    result = grading.grade(GradingRequest.of(find_lab(exp["lab"]), include_hidden=True, seed=3), folder)
    checks = {c.id: c for c in result.checks}
    failed = [c for c in result.checks if not c.passed]
    all_findings = list(result.findings) + [f for c in result.checks for f in c.findings]
    kinds = {f.kind for f in all_findings}
    named = {d.id for c in result.checks for d in c.diagnoses}
    summary = [(c.id, c.passed, [f.kind for f in c.findings], [d.id for d in c.diagnoses]) for c in result.checks]

    assert sorted({v.id for v in result.errors}) == sorted(exp.get("verdicts", [])), result.errors
    if "passes" in exp:
        assert result.passed == exp["passes"], (result.errors, summary)
    if "findings" in exp:
        # The mistake ids that explain it: one of them is named first on some failing check, and
        # no failing check names anything else first (later names are alternatives, e.g. two
        # mutants whose pictures are both within tolerance of the student's).
        good = set(exp["findings"]) | set(exp.get("allowed", ()))
        first = {c.diagnoses[0].id for c in failed if c.diagnoses}
        assert first <= good, f"wrong names first: {sorted(first - good)}; {summary}"
        if exp["findings"]:  # [] with `allowed`: nothing need be named, only nothing else first
            assert first & set(exp["findings"]), f"the expected mistake was never named first; {summary}"
    for kind in exp.get("finding_kinds", []):
        assert kind in kinds, f"no {kind!r} finding; got {summary} and {[f.kind for f in result.findings]}"
    if exp.get("no_findings"):
        assert not all_findings, [f.message for f in all_findings]
    for mid in exp.get("named", []):
        assert mid in named, f"{mid} not named; got {summary}"
    never = exp.get("never_named", [])
    if "*" in never:
        assert not named, f"named {sorted(named)} where no mistake explains the picture"
    else:
        assert not named & set(never), f"wrongly named {sorted(named & set(never))}"
    texts = [f.message for f in all_findings] + [c.message for c in failed]
    for phrase in exp.get("message_contains", []):
        assert any(phrase in t for t in texts), f"{phrase!r} said nowhere; messages: {texts}"
    if "leads_with" in exp:
        for c in failed:
            lead = [f for f in c.findings if f.kind == exp["leads_with"]]
            assert lead and wording.diagnosis(c) == lead[0].message, (c.id, wording.diagnosis(c))
    for cid, spec in exp.get("checks", {}).items():
        c = checks[cid]
        if "passed" in spec:
            assert c.passed == spec["passed"], (cid, c.message)
        for kind in spec.get("finding_kinds", []):
            assert kind in {f.kind for f in c.findings}, (cid, [f.kind for f in c.findings], c.message)
        if "named" in spec:
            ids = [d.id for d in c.diagnoses]
            if spec["named"] == []:
                assert ids == [], (cid, ids)
            for mid in spec["named"]:
                assert mid in ids, (cid, ids, c.message)
