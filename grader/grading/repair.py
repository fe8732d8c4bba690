"""The repair search: a cause is named only when fixing it in the student's own code makes
the check pass.

For one program of a submission with failing visible checks, the student's files are
parsed (io/glsl_ast.py), the repair operators (diagnose/repairs.py) propose edits, and the
edits are tried in order of relevance: each edited program is compiled and drawn on every
failing visible check, and one that makes failing checks pass is drawn on the passing
visible checks too (it must break none).  Where no single edit passes, pairs of the edits
that came closest are tried (two slips in one program).  What comes back is what was
verified, nothing else: the edits, the checks each makes pass, and how far the search got.

Hidden checks are never drawn here: a repair says nothing about them.
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field, replace
from typing import Optional, Sequence

from ..compare.metrics import compare_images
from ..diagnose.repairs import (Edit, Operator, TERM_WORDS, candidates, confirms, operators, repair_message,
                                term_slice, verified)
from ..gl.program import ProgramBuildError, build_program
from ..io.glsl_ast import GlslTree, parse
from ..model.interface import prepare_sources
from ..model.message import say

from ..model.lab import BATCH_REPAIR_BUDGET_S as BATCH_BUDGET_S, CHECK_REPAIR_BUDGET_S as CHECK_BUDGET_S  # noqa: F401
# Pairs are made of the single edits that brought a failing check closest to the reference,
# tried after these many single edits (and after all of them), at most MAX_PAIRS in all.
PAIR_POOL = 6
PAIR_ROUNDS = (40, 100)
MAX_PAIRS = 40
# However long the budget, the search stops after this many compiled programs: what it finds
# then depends on the code alone, never on the machine's speed (tests give a long budget).
MAX_TRIALS = 160
# However short the budget (a loaded machine), the first edits in the ranking are always tried:
# where the evidence names a mistake, its undoing edit is among them, on any machine.
MIN_TRIALS = 12
# An edit the evidence points to that leaves at most this share of a failing check's error (any
# edit: half of it) is kept as the first of two slips (see RepairSearch.run).
NEAR_CLOSENESS = 0.8


@dataclass
class Target:
    """A visible check of the program under repair, as it was graded."""

    check: object  # LightingCheck
    state: object  # SceneState
    reference: object  # RenderedImage
    masks: object
    materials: list
    passed: bool
    mean_error: float
    provide_nmatrix: bool
    diagnoses: tuple = ()  # what the catalogue and behaviour named, unverified
    verdict: str = "pass"  # the comparison's verdict ("lighting", "geometry", ...)
    findings: tuple = ()
    reword: object = None  # diagnoses -> the check's message (grading/wording.py check_message)


@dataclass
class Trial:
    edits: tuple[Edit, ...]
    passes: frozenset = frozenset()  # failing check ids it makes pass
    errors: dict = field(default_factory=dict)  # check id -> mean error after the edit
    breaks: Optional[bool] = None  # whether it fails a passing check (None: not drawn)
    built: bool = True
    program: object = None  # kept, compiled, from a trial that fixed a check until its guard is drawn


@dataclass
class SearchOutcome:
    program: str
    parsed: bool
    solution: tuple[Trial, ...] = ()  # the verified repairs chosen, each with the checks it fixes
    tried: int = 0
    candidates: int = 0
    out_of_budget: bool = False
    seconds: float = 0.0
    parse_error: Optional[str] = None


class RepairSearch:
    def __init__(self, ctx, profile, sources: dict[str, tuple[str, str]], budget_s: float):
        """``sources``: the program's (vertex, fragment) as (file name, text), as the student wrote them."""
        self.ctx = ctx
        self.profile = profile
        self.sources = sources
        self.deadline = time.perf_counter() + budget_s

    def _left(self) -> float:
        return self.deadline - time.perf_counter()

    def run(self, program: str, targets: Sequence[Target], hints: set[str]) -> SearchOutcome:
        t0 = time.perf_counter()
        failing = [t for t in targets if not t.passed]
        passing = [t for t in targets if t.passed]
        trees = {}
        for stage, (file, text) in self.sources.items():
            tree = parse(text, file)
            if not tree.ok:
                return SearchOutcome(program, False, parse_error=f"{file}:{tree.error_line}",
                                     seconds=time.perf_counter() - t0)
            trees[stage] = tree
        ops = operators()
        ranked = self._rank(trees, failing, passing, hints, ops)

        def named(edit: Edit) -> bool:
            """Whether the edit undoes a mistake the catalogue or behaviour named."""
            return any(_points_to(edit, h, ops[edit.operator]) for h in hints)

        out = SearchOutcome(program, True, candidates=len(ranked))
        everything = frozenset(t.check.id for t in failing)
        singles: list[Trial] = []
        covered: set = set()
        self._paired: set = set()
        solution: list[Trial] = []
        base: Optional[Trial] = None  # a verified edit that fixes some checks: later edits are tried on top of it
        # Before any edit fixes a check: an edit that undoes what the evidence named and brings the
        # failing checks much closer (two slips on one check: the named one, and another), with
        # later edits tried on top of it.  Nothing is named from it unless a pair then passes.
        near: Optional[Trial] = None
        queue = list(ranked)
        retried: set = set()
        k = -1
        while queue:
            edit = queue.pop(0)
            k += 1
            if out.tried >= MAX_TRIALS:
                break
            if self._left() <= 0 and out.tried >= MIN_TRIALS:
                out.out_of_budget = True
                break
            # The checks no verified edit fixes yet are drawn first: an edit is screened on one of them.
            order = sorted(failing, key=lambda t: t.check.id in covered)
            first = base if base is not None else near  # the first slip's fix (or its likeliest edit)
            if first is not None and not any(edit.overlaps(e) or edit == e for e in first.edits):
                # A second slip: the edit on top of the first one's, screened against it.
                trial = self._try(first.edits + (edit,), order, first.errors)
                out.tried += 1
                if trial.passes == everything and self._guard(trial, passing):
                    solution = [trial]
                    break
                if first is base and trial.built:
                    if trial.passes > base.passes and self._guard(trial, passing):
                        base = trial  # a third slip: the two fixes so far are the base now
                        covered |= trial.passes
                        continue
                    if not named(edit):
                        # Once one slip is fixed, an edit is tried on top of that fix only: alone
                        # it could fix no check that it does not fix on top (unless it undoes what
                        # the evidence named: then it may be another fix of the same slip).
                        continue
            if edit in retried:
                continue  # tried alone before the first fix was found
            trial = self._try((edit,), order)
            out.tried += 1
            if trial.built:
                singles.append(trial)
            if near is None and base is None and trial.built and not trial.passes:
                closeness = self._closeness(trial, failing)
                if closeness <= NEAR_CLOSENESS / 2 or (closeness <= NEAR_CLOSENESS and named(edit)):
                    near = trial
            if trial.passes and self._guard(trial, passing):
                if trial.passes == everything:
                    solution = [trial]  # one edit makes every failing check pass: the search is done
                    break
                if base is None:
                    base = trial
                    # the edits tried before it, each again on top of it (the best-ranked first)
                    earlier = [t.edits[0] for t in singles if t is not trial and t.built]
                    retried.update(earlier)
                    queue[:0] = earlier
                covered |= trial.passes
                if covered == everything:
                    break  # edits that together fix every check: their pairs are tried next
            if k + 1 in PAIR_ROUNDS:  # two slips on one check: the closest edits paired, now and then
                pair = self._pairs(singles, failing, passing, out)
                if pair is not None:
                    solution = [pair]
                    break
        if not solution:
            solution = self._choose(singles, failing, passing, out)
        out.solution = tuple(solution)
        out.seconds = time.perf_counter() - t0
        return out

    # -- ranking -------------------------------------------------------------------------
    def _rank(self, trees: dict[str, GlslTree], failing, passing, hints, ops: dict[str, Operator]) -> list[Edit]:
        """Edits in the order they are tried: those an earlier diagnosis points to (an operator that
        undoes a named family), those on statements about the failing terms and not about the
        passing ones, then by how often the operator's kind is the fix."""
        fail_terms = sorted({t.check.term for t in failing})
        pass_terms = sorted({t.check.term for t in passing if t.check.term in TERM_WORDS} - set(fail_terms))
        scored = []
        for stage, tree in trees.items():
            statements = tree.statements()
            back = {term: term_slice(statements, term, forward=False) for term in fail_terms + pass_terms}
            defined = {d for st in statements for d in st.defs}
            scores: dict[Edit, float] = {}
            for edit in candidates(tree):
                op = ops[edit.operator]
                i = edit.statement
                text = statements[i].node.text.lower() if i >= 0 else ""
                about = lambda term: term not in TERM_WORDS or any(w in text for w in TERM_WORDS[term])  # noqa: E731
                fail = sum(about(term) for term in fail_terms) / max(1, len(fail_terms))
                fail_back = sum(i in back[term] for term in fail_terms) / max(1, len(fail_terms))
                clear = sum(any(w in text for w in TERM_WORDS[term]) for term in pass_terms) / max(1, len(pass_terms))
                clear_back = sum(i in back[term] for term in pass_terms) / max(1, len(pass_terms))
                hinted = any(_points_to(edit, h, op) for h in hints)
                # An edit that brings in a failing term's own input (material.diffuse for a failing diffuse)
                towards = any(w in edit.after.lower() and w not in edit.before.lower()
                              for term in fail_terms for w in TERM_WORDS.get(term, ()))
                score = (op.prior + (3.0 if hinted else 0.0) + 1.5 * fail + 0.5 * fail_back
                         - 1.0 * clear - 0.3 * clear_back + (1.0 if towards else 0.0))
                if edit.operator in ("add-term", "unused-value") and i >= 0 \
                        and statements[i].node.type == "declaration":
                    score += 0.2  # a missing term belongs where the sum is begun, before it is used
                if edit.operator == "wrap" and edit.after.startswith("max(") and edit.before in defined:
                    score += 0.1  # a cosine clamped where its term reads it, before where it is made
                if "gl_Position" in tree.line_text(edit.line):
                    score -= 2.0  # the transform: a geometry fault would fail as geometry, not lighting
                scores[edit] = score
            # A vector is better normalised where it is made than where it is read (every use
            # needs it unit length): the normalize() of its definition goes just before the best
            # one of a use.  A clamp is not moved so: it belongs to the term that reads the value
            # (a facing test reads the same dot product unclamped).
            best: dict[tuple, float] = {}  # (variable, wrapper) -> the best score of a wrap of a use
            for e, score in scores.items():
                if e.operator == "wrap" and e.before in defined and e.after.startswith("normalize("):
                    key = (e.before, e.after.split("(")[0])
                    best[key] = max(best.get(key, score), score)
            for e in scores:
                if e.operator == "wrap" and e.statement >= 0:
                    for (name, head), value in best.items():
                        if name in statements[e.statement].defs and e.after.startswith(head + "(") \
                                and e.before != name:
                            scores[e] = max(scores[e], value + 0.1)
            scored += [(-score, stage != "fragment", e.line, e.column, len(scored) + k, e)
                       for k, (e, score) in enumerate(scores.items())]
        scored.sort(key=lambda x: x[:5])
        return [e for *_, e in scored]

    # -- trying edits ----------------------------------------------------------------------
    def _program(self, edits: tuple[Edit, ...]):
        texts = {}
        for stage, (file, text) in self.sources.items():
            data = text.encode("utf-8")
            for e in sorted((e for e in edits if e.file == file), key=lambda e: e.spans[0].start, reverse=True):
                data = e.apply(data)
            texts[stage] = (file, data.decode("utf-8"))
        (vfile, vtext), (ffile, ftext) = texts["vertex"], texts["fragment"]
        vtext, ftext = prepare_sources((vtext, ftext), self.profile)
        from ..model.shader import ShaderSource

        return build_program(self.ctx, ShaderSource("vertex", vtext, vfile), ShaderSource("fragment", ftext, ffile),
                             program="repair")

    def _draw(self, program, t: Target):
        image = t.state.renderer.render(program, materials=t.materials, provide_nmatrix=t.provide_nmatrix,
                                        profile=self.profile)
        return compare_images(image.colour, image.coverage, t.reference.colour, t.masks, t.check.tolerance)

    def _try(self, edits: tuple[Edit, ...], failing, baseline: Optional[dict] = None) -> Trial:
        """``edits`` compiled and drawn on the failing checks; screened on the first one against
        its error in ``baseline`` (default: the student's own)."""
        try:
            program = self._program(edits)
        except ProgramBuildError:
            return Trial(edits, built=False)
        passes, errors = set(), {}
        try:
            for k, t in enumerate(failing):
                cmp = self._draw(program, t)
                errors[t.check.id] = float(cmp.metrics.get("mean_error", float("inf")))
                if cmp.passed:
                    passes.add(t.check.id)
                elif k == 0 and errors[t.check.id] >= 0.9 * (baseline or {}).get(t.check.id, t.mean_error) \
                        and (len(edits) == 1 or baseline is not None):
                    # Screening: an edit that does not bring the first failing check closer is
                    # not drawn on the others (it fixes no check the first one shares a cause with).
                    break
            trial = Trial(edits, frozenset(passes), errors)
            trial.program = program if passes else None
            return trial
        finally:
            if not passes:
                self._release(program, failing)

    def _release(self, program, targets) -> None:
        for t in targets:
            t.state.renderer.forget(program)
        program.release()

    def _guard(self, trial: Trial, passing) -> bool:
        """Whether the trial's edit keeps every passing visible check passing (drawn once)."""
        if trial.breaks is None:
            program = getattr(trial, "program", None)
            if program is None:
                try:
                    program = self._program(trial.edits)
                except ProgramBuildError:
                    trial.breaks = True
                    return False
            trial.breaks = any(not self._draw(program, t).passed for t in passing)
            self._release(program, passing)
            trial.program = None
        return not trial.breaks

    def _closeness(self, trial: Trial, failing) -> float:
        """How close the edit brought the failing check it came closest on (its error over the
        student's own, 0 for a pass)."""
        return min((trial.errors.get(t.check.id, t.mean_error) / max(t.mean_error, 1e-9) for t in failing),
                   default=1.0)

    def _pairs(self, singles: list[Trial], failing, passing, out: SearchOutcome) -> Optional[Trial]:
        """Pairs of the edits that came closest (and of those that fix some checks), the closest
        first: the first pair that makes every failing check pass and breaks no passing one."""
        everything = {t.check.id for t in failing}
        pool = [t for t in sorted(singles, key=lambda t: self._closeness(t, failing))
                if self._closeness(t, failing) < 0.9][:PAIR_POOL]
        for t in singles:
            if t.passes and t not in pool:
                pool.append(t)  # edits that fix different checks are pairs too
        pairs = []
        for i, a in enumerate(pool):
            for b in pool[i + 1:]:
                key = frozenset((a.edits, b.edits))
                if key not in self._paired and not a.edits[0].overlaps(b.edits[0]) and a.edits[0] != b.edits[0]:
                    pairs.append((self._closeness(a, failing) + self._closeness(b, failing), key, a, b))
        pairs.sort(key=lambda p: p[0])
        for _, key, a, b in pairs:
            if out.tried >= MAX_TRIALS + MAX_PAIRS:
                break
            if self._left() <= 0:
                out.out_of_budget = True
                break
            self._paired.add(key)
            trial = self._try(a.edits + b.edits, failing)
            out.tried += 1
            if trial.passes == everything and self._needed(trial, a, b, everything) and self._guard(trial, passing):
                return trial
        return None

    def _choose(self, singles: list[Trial], failing, passing, out: SearchOutcome) -> list[Trial]:
        """The fewest verified repairs that make the most failing checks pass: a pair of edits;
        else the single edits that fix some and make no other failing check of the same term
        worse (no compensation)."""
        everything = {t.check.id for t in failing}
        pair = self._pairs(singles, failing, passing, out)
        if pair is not None:
            return [pair]
        by_id = {t.check.id: t for t in failing}
        start = {t.check.id: t.mean_error for t in failing}
        partial = [t for t in singles if t.passes]
        chosen, covered = [], set()
        for t in sorted(partial, key=lambda t: -len(t.passes)):
            if t.passes <= covered:
                continue
            same_term = {c for c in everything if by_id[c].check.term in {by_id[p].check.term for p in t.passes}}
            if any(t.errors.get(c, start[c]) >= start[c] for c in same_term - t.passes):
                continue  # fixes one scene of a term and not another: a compensation, not a fix
            if self._guard(t, passing):
                chosen.append(t)
                covered |= t.passes
        return chosen

    @staticmethod
    def _needed(pair: Trial, a: Trial, b: Trial, everything) -> bool:
        """A pair is reported only if neither of its edits alone already passes everything."""
        return a.passes != everything and b.passes != everything


def _points_to(edit: Edit, hint: str, op) -> bool:
    """Whether an edit undoes a mistake the evidence points to (its family, or the mistake an
    operator with no catalogue entry names)."""
    return confirms(edit, hint, op.undoes) or (op.names is not None and op.names[0] == hint)


def scene_hints(group: Sequence[Target]) -> set[str]:
    """Mistakes the scenes alone point to, used to order the search and nothing else (a name is
    said only when its edit is verified): every failing check lit by a directional light while a
    check lit by positional lights only passes reads as a directional light taken for a point."""
    def directional(t: Target) -> set[bool]:
        return {light.position[3] == 0.0 for light in t.state.scene.lighting.lights}

    failing = [t for t in group if not t.passed]
    if failing and all(True in directional(t) for t in failing) \
            and any(directional(t) == {False} for t in group if t.passed):
        return {"directional-light-as-point"}
    return set()


# -- what the student reads ------------------------------------------------------------------

SEARCHED = ("lighting", "geometry", "nan-output")


def verify_causes(session, lab, profile, results: list, targets: dict, originals: dict, budget_s: float,
                  show_edits: bool, notes: list) -> list:
    """The failing visible checks' results with their causes verified: a verified repair is
    shown (and the catalogue or family names it confirms); a name no repair confirms is not
    said.  Where a file does not parse, the names stand as before and a note says so."""
    failing = {cid for cid, t in targets.items() if not t.passed and t.verdict in SEARCHED and not t.check.hidden}
    # A hidden check is never drawn by the search (nothing about it may leak), but its names
    # follow the same rule: only those a repair verified on the visible checks confirms.
    hidden = {cid for cid, t in targets.items() if not t.passed and t.verdict in SEARCHED and t.check.hidden}
    if not failing and not hidden:
        return results
    deadline = time.perf_counter() + budget_s
    ops = operators()
    solved: dict[str, list] = {}  # check id -> [(Trial, outcome)]
    searched: dict[str, SearchOutcome] = {}
    confirmed: dict[str, list] = {}  # program -> its verified edits
    for program in dict.fromkeys(targets[c].check.program for c in failing):
        group = [t for t in targets.values() if t.check.program == program and not t.check.hidden
                 and (t.passed or t.check.id in failing)]
        hints = {d.id for t in group for d in t.diagnoses} | scene_hints(group)
        own = profile.for_program(program)
        search = RepairSearch(session.ctx, own, originals[program], max(0.0, deadline - time.perf_counter()))
        outcome = search.run(program, group, hints)
        for t in group:
            searched[t.check.id] = outcome
        for trial in outcome.solution:
            for cid in trial.passes:
                solved.setdefault(cid, []).append(trial)
            confirmed.setdefault(program, []).extend(trial.edits)
        if not outcome.parsed:
            notes.append(say("repair search: {file} could not be parsed, so the causes named for {program} are the "
                             "catalogue's and behaviour's, not verified by an edit", file=outcome.parse_error,
                             program=program))
        unsolved = [t.check.id for t in group if t.check.id in failing
                    and not any(t.check.id in trial.passes for trial in outcome.solution)]
        if outcome.parsed and outcome.out_of_budget and unsolved:
            # Silence about the cause is then the clock's, not a finding: say so, and how to look further.
            notes.append(say("repair search: its {budget:g} s ran out after {tried} of {candidates} edits of {program}, "
                             "before one made {checks} pass, so no cause is named there; a longer --repair-budget "
                             "looks further", budget=budget_s, tried=outcome.tried,
                             candidates=outcome.candidates, program=program, checks=", ".join(unsolved)))
    out = []
    for r in results:
        if r.id in hidden:
            t = targets[r.id]
            keep = tuple(d for d in r.diagnoses
                         if any(confirms(e, d.id, ops[e.operator].undoes) for e in confirmed.get(t.check.program, ())))
            if keep != r.diagnoses:
                r = replace(r, diagnoses=keep, message=t.reword(list(keep)),
                            metrics={**r.metrics, "unverified_causes": ",".join(d.id for d in r.diagnoses
                                                                                if d not in keep)})
            out.append(r)
            continue
        if r.id not in failing:
            out.append(r)
            continue
        t, outcome = targets[r.id], searched[r.id]
        metrics = {**r.metrics, "repair_tried": outcome.tried, "repair_candidates": outcome.candidates,
                   "repair_s": round(outcome.seconds, 4), "repair_out_of_budget": outcome.out_of_budget,
                   "repair_parsed": outcome.parsed}
        if not outcome.parsed:
            out.append(replace(r, metrics=metrics))
            continue
        trials = solved.get(r.id, [])
        unverified = [d.id for d in r.diagnoses]
        if not trials:
            metrics["unverified_causes"] = ",".join(unverified)
            out.append(replace(r, diagnoses=(), message=t.reword([]), metrics=metrics))
            continue
        repairs, diagnoses = verified(trials, r.diagnoses, dict(originals[t.check.program].values()), show_edits)
        metrics["unverified_causes"] = ",".join(d for d in unverified if d not in {k.id for k in diagnoses})
        message = repair_message(repairs, diagnoses)
        out.append(replace(r, diagnoses=diagnoses, repairs=tuple(repairs), message=message, metrics=metrics))
    return out
