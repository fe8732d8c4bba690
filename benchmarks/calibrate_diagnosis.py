"""Measure what the naming rule must separate (docs/thresholds.md, "Diagnosis"): for each
independently written mistake (tests/submissions/independent) and each corpus case
(tests/submissions/corpus), the severity of the student's image against every mutant of
the lab on every failing check, the check's own severity, and what the grader names.

    .venv/bin/python benchmarks/calibrate_diagnosis.py > diagnosis.jsonl
"""
from __future__ import annotations

import json
import tomllib
from pathlib import Path

from grader.compare.metrics import compare_images
from grader.grading.session import GradingSession
from grader.io.labs import find_lab
from grader.model.request import GradingRequest

ROOT = Path(__file__).resolve().parents[1]
SEED = 3


def cases():
    independent = ROOT / "tests" / "submissions" / "independent"
    for name, spec in sorted(tomllib.loads((independent / "expected.toml").read_text()).items()):
        yield name, spec["lab"], independent / name, spec["diagnosis"]
    for exp in sorted((ROOT / "tests" / "submissions" / "corpus").glob("*/expected.toml")):
        yield exp.parent.name, tomllib.loads(exp.read_text())["lab"], exp.parent, None


def main() -> None:
    session = GradingSession()
    for name, lab_id, folder, truth in cases():
        lab = find_lab(lab_id)
        result = session.grade(GradingRequest.of(lab, include_hidden=True, seed=SEED), folder)
        programs = session._compile_student(lab, folder)[0]
        own, others = [], []
        for c in result.checks:
            if c.passed or "compared_pixels" not in c.metrics:
                continue
            check = next(x for x in lab.checks if x.id == c.id)
            spec = lab.program(check.program)
            state = session.scene_state(check.scene, check.vary, SEED)
            masks = state.mask(spec.reference, check.term)
            student = state.renderer.render(programs[check.program], materials=state.materials(check.term),
                                            provide_nmatrix=lab.provides_nmatrix)
            for mid in lab.mutants:
                if not session.catalogue[mid].applies_to(spec.reference):
                    continue
                image = session.mutant_render(state, mid, spec.reference, check.term)
                sev = compare_images(student.colour, student.coverage, image.colour, masks, check.tolerance).severity
                row = (round(sev, 3), round(c.metrics["severity"], 2), mid, c.id)
                (own if mid == truth else others).append(row)
        print(json.dumps({
            "case": name, "truth": truth,
            "own_mutant_worst": max(own, default=None),
            "other_mutants_within_5": sorted(r for r in others if r[0] <= 5.0),
            "named": sorted({(d.id, d.confidence) for c in result.checks for d in c.diagnoses}),
        }), flush=True)


if __name__ == "__main__":
    main()
