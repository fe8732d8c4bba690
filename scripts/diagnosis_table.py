"""The diagnosis's precision and recall on the student-style corpus (docs/diagnosis.md).

    .venv/bin/python scripts/diagnosis_table.py [--markdown] [--corpus tests/submissions/corpus]

Every case folder holds a submission and an ``expected.toml``: ``lab``, and
either ``passes = true`` or ``findings`` (the mistake ids that explain it;
``allowed``: other ids that are also true of it), or ``never_named = ["*"]``: a case
no evidence of the lab can tell, where nothing may be named.  Cases with neither are
about image-level findings only and are left out of the table.  Each case is graded with
hidden checks (seed 3) twice in one session: with behaviour (probing and
fitting) and with the catalogue alone, as grading was before.  Per failing
check the first named mistake is *right* (in findings or allowed), *wrong*
(any other id) or there is none (*not named*); a case is *recalled* when
one of its expected findings is named on some failing check.  The evidence
columns count, over the right names, which kinds of evidence stood behind
them (a name can have several).
"""
from __future__ import annotations

import argparse
import sys
import tomllib
import warnings
from collections import Counter
from pathlib import Path
from grader.model.request import GradingRequest

ROOT = Path(__file__).resolve().parents[1]
CORPUS = ROOT / "tests" / "submissions" / "corpus"


def load_cases(corpus: Path = CORPUS) -> list[tuple[str, dict, Path]]:
    out = []
    for folder in sorted(p for p in corpus.iterdir() if (p / "expected.toml").is_file()):
        out.append((folder.name, tomllib.loads((folder / "expected.toml").read_text()), folder))
    return out


def named_mistakes(result) -> list[tuple[str, list[str], dict]]:
    """(check id, named ids in order, evidence) for every failing check."""
    return [(c.id, [d.id for d in c.diagnoses], c.metrics.get("diagnosis_evidence", {}))
            for c in result.checks if not c.passed]


def score(cases, grade, verbose: bool = False) -> dict:
    tally = Counter()
    evidence = Counter()
    combos = Counter()
    per_case = []
    for name, spec, folder in cases:
        result = grade(spec["lab"], folder)
        if spec.get("passes"):
            ok = result.passed
            tally["correct_passed" if ok else "correct_failed"] += 1
            per_case.append((name, "passes" if ok else "FAILS", ""))
            continue
        if spec.get("never_named") == ["*"]:
            # A case no evidence can tell: right when nothing is named.
            silent = not any(ids for _c, ids, _e in named_mistakes(result))
            tally["silent_kept" if silent else "silent_broken"] += 1
            per_case.append((name, "nothing named (expected)" if silent else "NAMED", ""))
            continue
        if "findings" not in spec:
            continue  # a case about image-level findings only (tests/grading/test_corpus.py)
        good = set(spec["findings"]) | set(spec.get("allowed", ()))
        recalled = False
        for _check, ids, ev in named_mistakes(result):
            if not ids:
                tally["not_named"] += 1
                if verbose:
                    print(f"  not named: {name} {_check}", file=sys.stderr)
            elif ids[0] in good:
                tally["right"] += 1
                kinds = sorted(set(ev.get(ids[0], ["catalogue"])))
                evidence.update(kinds)
                combos[" + ".join(kinds)] += 1
            else:
                tally["wrong"] += 1
                if verbose:
                    print(f"  wrong: {name} {_check}: {ids} {ev}", file=sys.stderr)
            recalled |= any(i in spec.get("findings", ()) for i in ids)
        tally["cases"] += 1
        tally["recalled"] += recalled
        names = sorted({i for _c, ids, _e in named_mistakes(result) for i in ids[:1]})
        per_case.append((name, "recalled" if recalled else "missed", ", ".join(names)))
    return {"tally": tally, "evidence": evidence, "combos": combos, "cases": per_case}


def calibration_table(observations) -> str:
    """How the student's response compares with the reference's, over every probe drawn where
    the reference responds (the IGNORES_RATIO and ALIKE_RATIO of diagnose/probing.py), and how
    often a student responds where the reference cannot."""
    from grader.diagnose.probing import RESPONDS

    edges = [(0.0, 0.0, "exactly 0"), (0.0, 0.05, "(0, 5 %]"), (0.05, 0.25, "(5, 25 %]"), (0.25, 0.5, "(25, 50 %]"),
             (0.5, 1.5, "(50, 150 %]"), (1.5, float("inf"), "over 150 %")]
    rows = Counter()
    alike = Counter()
    zero_ref = Counter()
    for o in observations:
        if o.reference >= RESPONDS:
            r = o.student / o.reference
            label = next(lbl for lo, hi, lbl in edges if (r == 0.0 if hi == 0.0 else lo < r <= hi))
            rows[label] += 1
            alike[label] += o.alike
        elif o.reference <= 1e-6:
            zero_ref["responds" if o.student >= RESPONDS else "does not"] += 1
    out = ["| student response / reference response | probes | of them alike (changes within 25 %) |",
           "|---|---|---|"]
    out += [f"| {lbl} | {rows[lbl]} | {alike[lbl]} |" for _lo, _hi, lbl in edges]
    out.append(f"| reference cannot respond: student responds / does not | "
               f"{zero_ref['responds']} / {zero_ref['does not']} | |")
    return "\n".join(out)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--corpus", type=Path, default=CORPUS)
    ap.add_argument("--markdown", action="store_true", help="print the tables for docs/diagnosis.md")
    ap.add_argument("--verbose", action="store_true", help="list every wrong and unnamed check on stderr")
    ap.add_argument("--only", nargs="*", help="case names to run")
    args = ap.parse_args(argv)
    warnings.simplefilter("ignore")
    import grader.grading.behaviour as behaviour
    from grader.grading.session import GradingSession
    from grader.io.labs import find_lab

    session = GradingSession()
    with_behaviour = behaviour.with_behaviour  # the lighting grader imports it from here when it diagnoses
    cases = [c for c in load_cases(args.corpus) if not args.only or c[0] in args.only]

    def grade(lab, folder):
        return session.grade(GradingRequest.of(find_lab(lab), include_hidden=True, seed=3), folder)

    seen = []  # every observation made, for the calibration of the probing thresholds
    examine = behaviour.examine

    def recording(*a, **k):
        b = examine(*a, **k)
        seen.extend(b.observations)
        return b

    behaviour.examine = recording
    try:
        runs = {"behaviour": score(cases, grade, args.verbose)}
    finally:
        behaviour.examine = examine
    behaviour.with_behaviour = lambda *a: (a[-1], {"diagnosis_evidence": {d.id: ["catalogue"] for d in a[-1]}})
    try:
        runs["catalogue only"] = score(cases, grade)
    finally:
        behaviour.with_behaviour = with_behaviour
    print("| evidence used | failing checks | named right | named wrong | not named | precision | "
          "cases recalled | correct cases passing | cases nothing may name |")
    print("|---|---|---|---|---|---|---|---|---|")
    for label, run in runs.items():
        t = run["tally"]
        checks = t["right"] + t["wrong"] + t["not_named"]
        named = t["right"] + t["wrong"]
        precision = f"{t['right'] / named:.0%}" if named else "-"
        print(f"| {label} | {checks} | {t['right']} | {t['wrong']} | {t['not_named']} | {precision} | "
              f"{t['recalled']}/{t['cases']} | {t['correct_passed']}/{t['correct_passed'] + t['correct_failed']} | "
              f"{t['silent_kept']}/{t['silent_kept'] + t['silent_broken']} kept silent |")
    ev, combos = runs["behaviour"]["evidence"], runs["behaviour"]["combos"]
    print("\n| evidence behind a right name (with behaviour) | right names it stands behind | "
          "of them, with exactly this evidence |\n|---|---|---|")
    for kind in ("catalogue", "probing", "fitting"):
        print(f"| {kind} | {ev.get(kind, 0)} | {combos.get(kind, 0)} |")
    for combo, n in sorted(combos.items()):
        if " + " in combo:
            print(f"| {combo} | | {n} |")
    print("\n" + calibration_table(seen))
    print("\n| case | with behaviour | first names | catalogue only | first names |\n|---|---|---|---|---|")
    for (name, a, na), (_n, b, nb) in zip(runs["behaviour"]["cases"], runs["catalogue only"]["cases"]):
        print(f"| {name} | {a} | {na} | {b} | {nb} |")
    session.close()
    return 0


if __name__ == "__main__":
    sys.exit(main())
