"""Measure what the thresholds must separate: equivalent correct formulations
(the references, examples/submissions and tests/submissions/correct) against
every catalogue mistake of each lab.  Prints the figures docs/thresholds.md
records.  Run: .venv/bin/python benchmarks/calibrate_thresholds.py
"""
from __future__ import annotations

import tempfile
from pathlib import Path

from grader.diagnose.submission import write_reference_submission
from grader.io.labs import list_labs
from grader.grading.session import GradingSession
from grader.model.request import GradingRequest

ROOT = Path(__file__).resolve().parents[1]
CORRECT = {
    "lighting-terms": ["examples/submissions/phong-correct", "tests/submissions/correct/phong-split-nmatrix",
                       "tests/submissions/correct/phong-cofactor-loop", "tests/submissions/corpus/correct-webgl-style",
                       "tests/submissions/corpus/correct-learnopengl-style"],
    "light-sources": ["examples/submissions/phong-correct", "tests/submissions/correct/phong-split-nmatrix",
                      "tests/submissions/correct/phong-cofactor-loop", "tests/submissions/corpus/correct-webgl-style",
                      "tests/submissions/corpus/correct-learnopengl-style"],
    "normals": ["examples/submissions/phong-correct", "tests/submissions/correct/phong-cofactor-loop"],
    "shading-modes": ["tests/submissions/correct/shading-modes-rewrite"],
}


def main() -> None:
    session = GradingSession()
    print(f"{'lab':15} {'submission':28} {'max err':>10} {'mean err':>10} {'bad frac':>9} {'severity':>9}")
    for lab in (x for x in list_labs() if x.kind == "lighting"):
        with tempfile.TemporaryDirectory() as tmp:
            folders = [("reference", write_reference_submission(lab, Path(tmp) / "ref"))]
            folders += [(Path(f).name, ROOT / f) for f in CORRECT.get(lab.id, [])]
            for name, folder in folders:
                r = session.grade(GradingRequest.of(lab, include_hidden=True, seed=11), folder)
                m = [c.metrics for c in r.checks]
                print(f"{lab.id:15} {name:28} {max(x['max_error'] for x in m):10.2e} "
                      f"{max(x['mean_error'] for x in m):10.2e} {max(x['bad_fraction'] for x in m):9.2e} "
                      f"{max(x['severity'] for x in m):9.2e}")
            print(f"{'':15} {'mutant (best check)':28}")
            for mid in lab.mutants:
                folder = write_reference_submission(lab, Path(tmp) / mid, mid)
                r = session.grade(GradingRequest.of(lab, include_hidden=True, seed=11), folder)
                best = max(r.checks, key=lambda c: c.metrics.get("severity", 0))
                m = best.metrics
                print(f"{'':15} {mid[:28]:28} {m['max_error']:10.2e} {m['mean_error']:10.2e} "
                      f"{m['bad_fraction']:9.2e} {m['severity']:9.1f}  ({best.id})")


if __name__ == "__main__":
    main()
