"""The fault-localisation corpus's data (tests/submissions/repairs/, issue 19), checked offline.

No GL here: that each case really fails its `failing` checks and passes once fixed is what
scripts/verify_repair_corpus.py proves by grading.  This keeps the data honest between
runs of it: known keys, real files, recorded lines that exist and hold code, checks that
are the lab's visible ones, and the corpus's promised size and spread.
"""
from __future__ import annotations

import tomllib
from collections import Counter
from pathlib import Path

import pytest

from grader.io.labs import find_lab

REPAIRS = Path(__file__).resolve().parents[1] / "submissions" / "repairs"
INTERFACES = Path(__file__).resolve().parents[2] / "labs" / "interfaces"
KEYS = {"lab", "interface", "style", "kind", "family", "base", "description", "context", "failing", "fault"}
REQUIRED = {"lab", "style", "kind", "family", "description", "failing", "fault"}
FAULT_KEYS = {"file", "line", "fix"}
KINDS = {"single", "compound", "outside"}
STYLES = {"a", "b", "c"}


def _cases():
    return sorted(p.parent for p in REPAIRS.glob("*/fault.toml"))


def _load(folder: Path) -> dict:
    return tomllib.loads((folder / "fault.toml").read_text(encoding="utf-8"))


@pytest.mark.parametrize("folder", _cases(), ids=lambda p: p.name)
def test_case_data(folder):
    case = _load(folder)
    assert not set(case) - KEYS, f"unknown keys {sorted(set(case) - KEYS)}"
    assert not REQUIRED - set(case), f"missing keys {sorted(REQUIRED - set(case))}"
    assert case["kind"] in KINDS and case["style"] in STYLES, (case["kind"], case["style"])
    lab = find_lab(case["lab"])
    if "interface" in case:
        assert (INTERFACES / f"{case['interface']}.toml").is_file(), f"no built-in profile {case['interface']!r}"
        assert case["interface"] != "glgrade", "glgrade's own interface is written by leaving `interface` out"
    if "base" in case:
        assert (REPAIRS / "bases" / case["base"] / "base.toml").is_file(), f"no base {case['base']!r}"
    for name in lab.files:
        assert (folder / name).is_file(), f"{name} missing: the lab grades {lab.files}"

    visible = {c.id for c in lab.visible_checks()}
    failing = case["failing"]
    assert failing and failing == sorted(set(failing)), f"failing must be a sorted, non-empty set: {failing}"
    assert set(failing) <= visible, f"not visible checks of {lab.id}: {sorted(set(failing) - visible)}"

    faults = case["fault"]
    assert len(faults) >= (2 if case["kind"] == "compound" else 1), f"{case['kind']} with {len(faults)} fault(s)"
    places = [(f["file"], f["line"]) for f in faults]
    assert len(set(places)) == len(places), f"two faults on one line: {places}"
    for fault in faults:
        assert set(fault) == FAULT_KEYS, f"fault keys {sorted(fault)}"
        assert fault["file"] in lab.files, f"{fault['file']} is not a file the lab grades"
        lines = (folder / fault["file"]).read_text(encoding="utf-8").split("\n")
        assert isinstance(fault["line"], int) and 1 <= fault["line"] <= len(lines), (fault["file"], fault["line"])
        text = lines[fault["line"] - 1].strip()
        assert text, f"{fault['file']}:{fault['line']} is blank"
        fix = fault["fix"]
        assert fix.strip() and fix == fix.strip() and "\n" not in fix, f"fix must be one trimmed line: {fix!r}"
        assert fix != text, f"{fault['file']}:{fault['line']}: the fix is the line as it stands"

    if "base" in case:
        _assert_only_recorded_lines_differ(folder, case, lab.files)


def _assert_only_recorded_lines_differ(folder: Path, case: dict, files) -> None:
    """With its fixes applied, the case is its base except on the lines listed in `context`:
    nothing outside the recorded lines is a second, unrecorded slip."""
    base = REPAIRS / "bases" / case["base"]
    context = set(case.get("context", []))
    differ = set()
    for name in files:
        lines = (folder / name).read_text(encoding="utf-8").split("\n")
        for fault in case["fault"]:
            if fault["file"] == name:
                old = lines[fault["line"] - 1]
                lines[fault["line"] - 1] = old[: len(old) - len(old.lstrip())] + fault["fix"]
        original = (base / name).read_text(encoding="utf-8").split("\n")
        assert len(lines) == len(original), f"{name}: {len(lines)} lines, its base {len(original)}"
        differ |= {f"{name}:{i}" for i, (a, b) in enumerate(zip(lines, original), 1) if a != b}
    assert differ == context, f"fixed, it differs from bases/{case['base']} at {sorted(differ)}; context lists {sorted(context)}"


def test_bases_are_described():
    for folder in sorted((REPAIRS / "bases").iterdir()):
        base = tomllib.loads((folder / "base.toml").read_text(encoding="utf-8"))
        assert set(base) <= {"style", "labs", "interface", "description"} and base["style"] in STYLES, folder.name
        for lab_id in base["labs"]:
            for name in find_lab(lab_id).files:
                assert (folder / name).is_file(), f"bases/{folder.name}: {name} missing for {lab_id}"


def test_corpus_size_and_spread():
    cases = [_load(folder) for folder in _cases()]
    kinds = Counter(c["kind"] for c in cases)
    assert len(cases) >= 60, len(cases)
    assert kinds["compound"] >= 15, kinds
    assert kinds["outside"] >= 10, kinds
    assert len({c["style"] for c in cases}) >= 3
    assert len({c["interface"] for c in cases if "interface" in c}) >= 2, "two course profiles besides glgrade's"
    assert len({c["lab"] for c in cases}) == 5, "every lab"
