#!/usr/bin/env python3
"""The repair search measured on the fault-localisation corpus (tests/submissions/repairs/).

Each case is graded on its lab's visible checks, in this process, with a repair budget
(default: batch's 10 s); then, per case:

- **located**: a verified repair on a failing check is at a recorded fault line (for a
  compound case: every recorded slip is located);
- **elsewhere**: verified repairs exist but none at a fault line (a true fix, written another way);
- **not located**: no verified repair;
- **false causes**: failing checks that name a mistake (a diagnosis) which is not the case's
  slip (its `family`, or a name in ALIASES that says the same): the student would be told a
  mistake they did not make.

    .venv/bin/python scripts/repair_corpus_table.py [--budget S] [--corpus DIR] [CASE-SUBSTRING ...]

It prints one line per case and the table docs/diagnosis.md shows, with the search's cost
(median and 90th percentile per failing submission, how often the budget ran out).
"""
from __future__ import annotations

import argparse
import statistics
import sys
import time
import tomllib
from pathlib import Path
from grader.model.request import GradingRequest

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

# Names glgrade gives that say the same as a corpus family id (the corpus names slips outside
# the catalogue in its own words).
ALIASES = {
    "directional-as-point": {"directional-light-as-point"},
    "loop-reads-light-0": {"loop-reads-one-light"},
    "global-ambient-from-light-0": {"loop-reads-one-light"},
    "ambient-uses-diffuse-colour": {"ambient-uses-material-diffuse"},
    "diffuse-uses-light-specular": {"diffuse-uses-light-specular"},
    "normal-matrix-inverse-no-transpose": {"normal-matrix-not-inverse-transpose"},
    "ambient-missing": {"ambient-missing-global", "ambient-missing-light"},
}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--budget", type=float, default=10.0)
    ap.add_argument("--corpus", type=Path, default=ROOT / "tests" / "submissions" / "repairs")
    ap.add_argument("names", nargs="*")
    args = ap.parse_args(argv)

    # The worker's Mesa settings (isolation/spawn.py), so the search costs what it costs in `check`.
    import os

    from grader.isolation.spawn import SHADER_CACHE_OFF, WORKER_ENV

    os.environ.update({**WORKER_ENV, **SHADER_CACHE_OFF})
    from grader.grading.session import GradingSession
    from grader.io.labs import find_lab
    from grader.io.profiles import load_profile

    session = GradingSession()
    rows = []
    cases = sorted(p.parent for p in args.corpus.glob("*/fault.toml"))
    if args.names:
        cases = [c for c in cases if any(n in c.name for n in args.names)]
    for folder in cases:
        case = tomllib.loads((folder / "fault.toml").read_text(encoding="utf-8"))
        lab = find_lab(case["lab"])
        if case.get("interface"):
            lab = lab.with_interface(load_profile(case["interface"]), case["interface"])
        t0 = time.perf_counter()
        result = session.grade(GradingRequest.of(lab, repair_budget=args.budget, show_edits=True), folder)
        wall = time.perf_counter() - t0
        faults = {(f["file"], int(f["line"])) for f in case["fault"]}
        failing = [c for c in result.checks if not c.passed]
        at = {(r.file, r.line) for c in failing for r in c.repairs}
        located = faults <= at if case["kind"] == "compound" else bool(faults & at)
        true_names = set()
        for part in case["family"].split("+"):
            true_names |= {part} | ALIASES.get(part, set())
        false = sum(1 for c in failing if any(d.id not in true_names for d in c.diagnoses))
        search = [c.metrics for c in failing if "repair_s" in c.metrics]
        cost = max((m["repair_s"] for m in search), default=0.0)
        out_of_budget = any(m.get("repair_out_of_budget") for m in search)
        status = "located" if located else "elsewhere" if at else "not located"
        named = sorted({d.id for c in failing for d in c.diagnoses})
        rows.append(dict(name=folder.name, kind=case["kind"], lab=case["lab"], status=status, false=false,
                         cost=cost, out=out_of_budget, wall=wall, searched=bool(search)))
        print(f"{status:12s} false={false} {folder.name:55s} {cost:5.2f}s{' OUT' if out_of_budget else ''} "
              f"at={sorted(at)} faults={sorted(faults)} named={named}", flush=True)
    print()
    print("| cases | n | located at the fault's line | elsewhere | not located | false causes |")
    print("|---|---|---|---|---|---|")
    groups = [("single faults", lambda r: r["kind"] == "single"), ("compound faults", lambda r: r["kind"] == "compound"),
              ("outside the catalogue", lambda r: r["kind"] == "outside"),
              ("lighting labs", lambda r: r["lab"] != "colour-models"), ("colour-models", lambda r: r["lab"] == "colour-models"),
              ("all", lambda r: True)]
    for name, pick in groups:
        g = [r for r in rows if pick(r)]
        if not g:
            continue
        n = len(g)
        count = lambda s: sum(r["status"] == s for r in g)  # noqa: E731
        print(f"| {name} | {n} | {count('located')} ({100 * count('located') / n:.0f} %) | {count('elsewhere')} | "
              f"{count('not located')} | {sum(r['false'] for r in g)} |")
    costs = sorted(r["cost"] for r in rows if r["searched"])
    if costs:
        p90 = costs[min(len(costs) - 1, int(round(0.9 * (len(costs) - 1))))]
        print(f"\nsearch per failing submission: median {statistics.median(costs):.2f} s, 90th percentile {p90:.2f} s, "
              f"budget {args.budget:g} s ran out in {sum(r['out'] for r in rows)} of {len(costs)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
