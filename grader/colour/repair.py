"""The repair search of the colour-models lab: the same naming rule as the lighting labs'
(grader/grading/repair.py), on sample values instead of pictures.

An edit of the student's colour.glsl (diagnose/repairs.py's operators: constants such as the
luma weights, channel order, hue wrap, clamps, division guards, ...) is a cause only when the
failing function, re-evaluated on its grid, matches the expected values within the check's
tolerance, and every passing visible check still does.
"""
from __future__ import annotations

import time
from dataclasses import dataclass, replace

from ..diagnose.repairs import candidates, confirms, operators, reach, repair_message, verified
from ..gl.program import ProgramBuildError
from ..io.glsl_ast import parse
from . import grid as grid_mod
from .compare import compare_values, expected_on_grid, tolerance_for
from .evaluate import STUDENT_FILE
from ..model.message import say

MAX_TRIALS = 200


@dataclass
class _Trial:
    edits: tuple
    passes: frozenset


def verify_colour_causes(evaluator, checks, results: list, text: str, budget_s: float, show_edits: bool,
                         notes: list) -> list:
    """``results`` with each failing visible check's causes verified (see the module's doc)."""
    deadline = time.perf_counter() + budget_s
    by_id = {c.id: c for c in checks}
    failing = [r for r in results if not r.passed and not r.hidden and "missing_function" not in r.metrics]
    if not failing:
        return results
    passing = [r for r in results if r.passed and not r.hidden]
    tree = parse(text, STUDENT_FILE)
    if not tree.ok:
        notes.append(say("repair search: {where} could not be parsed, so the causes named are the catalogue's, not "
                         "verified by an edit", where=STUDENT_FILE + ":" + str(tree.error_line)))
        return results
    wanted = {by_id[r.id].function for r in failing}
    ops = operators()
    hints = {d.id for r in failing for d in r.diagnoses}
    # An edit outside what the failing functions read cannot change them: it is not tried.
    ranges = reach(tree, wanted)
    own = reach(tree, set(wanted))[:len(wanted)]

    def within(edit, spans) -> bool:
        return any(a <= edit.spans[0].start < b for a, b in spans)

    ranked = sorted((e for e in candidates(tree) if within(e, ranges)), key=lambda e: (
        -(1.0 * within(e, own) + ops[e.operator].prior
          + (3.0 if any(confirms(e, h, ops[e.operator].undoes) for h in hints) else 0.0)), e.line, e.column))
    data = text.encode("utf-8")

    def passes(new_text: str, r) -> bool:
        check = by_id[r.id]
        try:
            program = evaluator.build(new_text, check.function)
        except ProgramBuildError:
            return False
        try:
            inputs = grid_mod.grid_for(check.function)
            outputs = evaluator.run(program, check.function, inputs)
            expected, graded = expected_on_grid(check.function)
            return compare_values(check.function, inputs, outputs, expected, graded, tolerance_for(check)).passed
        finally:
            evaluator.discard(program)

    trials, tried, out_of_budget = [], 0, False
    t0 = time.perf_counter()
    open_ids = {r.id for r in failing}
    for edit in ranked:
        if tried >= MAX_TRIALS:
            break
        if time.perf_counter() > deadline:
            out_of_budget = True
            break
        if not open_ids:
            break
        new_text = edit.apply(data).decode("utf-8")
        tried += 1
        fixed = frozenset(r.id for r in failing if r.id in open_ids and passes(new_text, r))
        if fixed and all(passes(new_text, p) for p in passing):
            trials.append(_Trial((edit,), fixed))
            open_ids -= fixed
    seconds = time.perf_counter() - t0
    out = []
    for r in results:
        if r not in failing:
            out.append(r)
            continue
        metrics = {**r.metrics, "repair_tried": tried, "repair_candidates": len(ranked),
                   "repair_s": round(seconds, 4), "repair_out_of_budget": out_of_budget, "repair_parsed": True}
        mine = [t for t in trials if r.id in t.passes]
        if not mine:
            metrics["unverified_causes"] = ",".join(d.id for d in r.diagnoses)
            out.append(replace(r, diagnoses=(), metrics=metrics))
            continue
        repairs, diagnoses = verified(mine[:1], r.diagnoses, {STUDENT_FILE: text}, show_edits)
        metrics["unverified_causes"] = ",".join(d.id for d in r.diagnoses if d not in diagnoses)
        out.append(replace(r, repairs=tuple(repairs), diagnoses=diagnoses, metrics=metrics,
                           message=repair_message(repairs, diagnoses)))
    return out
