#!/usr/bin/env python3
"""Prove every case of the fault-localisation corpus (tests/submissions/repairs/) true.

For each case folder with a fault.toml this grades, in this process and in one GL context:

1. the faulty submission on its lab's visible checks (through the case's interface profile):
   it must be graded without a verdict, and exactly the checks in ``failing`` must fail;
2. for a compound case, each slip on its own (every other line fixed) still fails a
   visible check: both slips are real;
3. a copy with every recorded line replaced by its ``fix`` (the line's indentation kept), on
   every check, hidden ones included: it must pass, so the recorded lines are the whole fault;
4. with ``--bases``, the correct submissions the cases were written from (bases/*/base.toml)
   must pass too.

The data checks that need no GL (keys, files, line numbers) are the test
tests/grading/test_repair_corpus_data.py; this script is the slow half, run by hand after
adding or changing a case:

    .venv/bin/python scripts/verify_repair_corpus.py [--bases] [CASE ...]

Exit status 0 when every case holds, 1 when one does not (each says why).
"""
from __future__ import annotations

import argparse
import shutil
import sys
import tempfile
import time
import tomllib
from pathlib import Path
from grader.model.request import GradingRequest

ROOT = Path(__file__).resolve().parents[1]
CORPUS = ROOT / "tests" / "submissions" / "repairs"
sys.path.insert(0, str(ROOT))

SEED = 3  # the hidden checks' varied lights and materials: fixed, so a run is repeatable


def load_case(folder: Path) -> dict:
    return tomllib.loads((folder / "fault.toml").read_text(encoding="utf-8"))


def lab_of(lab_id: str, interface):
    from grader.io.labs import find_lab
    from grader.io.profiles import with_interface

    return with_interface(find_lab(lab_id), interface)


def copy_submission(src: Path, dest: Path, files) -> Path:
    """The lab's shader files of ``src`` in ``dest`` (fault.toml and notes stay behind)."""
    dest.mkdir(parents=True, exist_ok=True)
    for name in files:
        if (src / name).is_file():
            shutil.copyfile(src / name, dest / name)
    return dest


def apply_fixes(folder: Path, faults) -> None:
    """Replace each recorded line of ``folder``'s files by its ``fix``, keeping the line's indentation.

    Line numbers are those of the faulty file, so a fault's edit never shifts another's line:
    every fix replaces exactly one line by one line."""
    by_file: dict[str, list] = {}
    for fault in faults:
        by_file.setdefault(fault["file"], []).append(fault)
    for name, edits in by_file.items():
        path = folder / name
        lines = path.read_text(encoding="utf-8").split("\n")
        for fault in edits:
            old = lines[fault["line"] - 1]
            indent = old[: len(old) - len(old.lstrip())]
            lines[fault["line"] - 1] = indent + fault["fix"]
        path.write_text("\n".join(lines), encoding="utf-8")


def grade(session, lab, folder: Path, *, hidden: bool):
    result = session.grade(GradingRequest.of(lab, include_hidden=hidden, seed=SEED, diagnose=False), folder)
    failing = sorted(c.id for c in result.checks if not c.passed and not c.hidden)
    failing_hidden = sorted(c.id for c in result.checks if not c.passed and c.hidden)
    verdicts = sorted({v.id for v in result.errors})
    return result, failing, failing_hidden, verdicts


def verify_case(session, folder: Path) -> list[str]:
    """What is wrong with one case (empty: it holds)."""
    case = load_case(folder)
    lab = lab_of(case["lab"], case.get("interface"))
    problems = []
    with tempfile.TemporaryDirectory(prefix="glgrade-repair-") as tmp:
        faulty = copy_submission(folder, Path(tmp) / "faulty", lab.files)
        _, failing, _, verdicts = grade(session, lab, faulty, hidden=False)
        if verdicts:
            problems.append(f"the faulty submission gets verdicts {verdicts}: it must be graded, check by check")
        if not failing:
            problems.append("the faulty submission fails no visible check")
        if failing != sorted(case.get("failing", [])):
            problems.append(f"failing visible checks are {failing}, fault.toml says {sorted(case.get('failing', []))}")
        if len(case["fault"]) > 1 and case["kind"] == "compound":
            # Each slip of a compound fault must show on its own: with every other line fixed,
            # the submission still fails a visible check.
            for k, fault in enumerate(case["fault"]):
                part = copy_submission(folder, Path(tmp) / f"part{k}", lab.files)
                apply_fixes(part, [f for f in case["fault"] if f is not fault])
                if not grade(session, lab, part, hidden=False)[1]:
                    problems.append(f"{fault['file']}:{fault['line']} alone fails no visible check: not a slip of its own")
        fixed = copy_submission(folder, Path(tmp) / "fixed", lab.files)
        apply_fixes(fixed, case["fault"])
        result, still, still_hidden, verdicts = grade(session, lab, fixed, hidden=True)
        if verdicts or still or still_hidden or not result.passed:
            problems.append(f"with the fixes applied it does not pass: verdicts {verdicts}, failing {still + still_hidden}")
    return problems


def verify_base(session, folder: Path) -> list[str]:
    base = tomllib.loads((folder / "base.toml").read_text(encoding="utf-8"))
    problems = []
    for lab_id in base["labs"]:
        lab = lab_of(lab_id, base.get("interface"))
        result, failing, failing_hidden, verdicts = grade(session, lab, folder, hidden=True)
        if verdicts or failing or failing_hidden or not result.passed:
            problems.append(f"{lab_id}: does not pass: verdicts {verdicts}, failing {failing + failing_hidden}")
    return problems


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("cases", nargs="*", help="case folder names (default: every case)")
    parser.add_argument("--bases", action="store_true", help="also grade the correct base submissions")
    args = parser.parse_args(argv)

    from grader.grading.session import GradingSession

    session = GradingSession()  # its own context, so that gl-compat cases may move it to a compatibility one
    folders = [CORPUS / name for name in args.cases] if args.cases else sorted(
        p.parent for p in CORPUS.glob("*/fault.toml"))
    bad = 0
    start = time.perf_counter()
    if args.bases:
        for folder in sorted(p.parent for p in (CORPUS / "bases").glob("*/base.toml")):
            problems = verify_base(session, folder)
            bad += bool(problems)
            print(f"{'FAIL' if problems else 'ok  '} bases/{folder.name}" + "".join(f"\n     {p}" for p in problems))
    for folder in folders:
        problems = verify_case(session, folder)
        bad += bool(problems)
        print(f"{'FAIL' if problems else 'ok  '} {folder.name}" + "".join(f"\n     {p}" for p in problems))
    total = len(folders) + (len(list((CORPUS / "bases").glob("*/base.toml"))) if args.bases else 0)
    print(f"{total - bad}/{total} hold ({time.perf_counter() - start:.0f} s)")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
