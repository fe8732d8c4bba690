"""Grading a lighting lab's checks: compile, render each check's scene, compare, diagnose.

The warm state (GL programs, scene renders, masks) is the GradingSession's, so
that a worker grading a class pays for it once; this grader holds only the
procedure, and what it says about a submission (compile errors, one verdict
per kind of incident: a wrong shape, NaN output).
"""
from __future__ import annotations

import time
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Optional, Sequence

from ..compare.metrics import Comparison, compare_images
from ..diagnose.match import rank_mutants
from ..gl.contract import Contract, interface_mismatches
from ..gl.program import ProgramBuildError, build_program
from ..gl.render import RenderedImage
from ..io.shaders import student_sources
from ..model.errors import SubmissionFileError
from ..model.lab import LabSpec, LightingCheck
from ..model.result import CheckResult, Verdict
from ..model.text import printable
from ..model.verdicts import VerdictKind
from .artifacts import HEATMAP_MAX, write_check_images
from .behaviour import with_behaviour
from .lab_grader import LabOutcome, OnCheck
from .pace import PaceMeter, TooSlow
from .scene_state import likely_nan_cause
from .wording import GEOMETRY_HINT, NAN_HINT, check_message


class LightingGrader:
    """The grader of ``kind = "lighting"`` labs, over a GradingSession's warm state."""

    check_type = LightingCheck

    def __init__(self, session):
        self.session = session
        self._contracts: dict[tuple, Contract] = {}
        self.pace = PaceMeter()

    def grade(self, lab: LabSpec, folder: Path, checks: Sequence[LightingCheck], *, seed: Optional[int],
              artifacts: Optional[Path], diagnose: bool, on_check: Optional[OnCheck],
              passed_images: bool = True) -> LabOutcome:
        programs, verdicts, t_compile = self._compile_student(lab, folder)
        student_renders: dict[tuple, tuple[str, RenderedImage]] = {}
        results, notes, incidents = [], [], []
        stopped: Optional[str] = None  # why the remaining checks are not graded
        for check in checks:
            if stopped is not None:
                c = CheckResult.of(check, passed=False, message=stopped)
            elif check.program not in programs:
                c = CheckResult.of(check, passed=False, message=_not_built_message(verdicts))
            else:
                try:
                    graded = self._grade_check(lab, check, programs[check.program], student_renders,
                                               seed=seed, artifacts=artifacts, diagnose=diagnose,
                                               passed_images=passed_images)
                except TooSlow as slow:  # the same answer under any load, in seconds, not at the time limit
                    stage = slow.pace.stage
                    verdicts.append(Verdict(VerdictKind.TOO_SLOW, slow.message, stage=stage,
                                            file=_stage_file(lab.program(check.program), stage),
                                            program=check.program))
                    stopped = f"not graded: the shaders are far slower than the reference (stopped at {check.id})"
                    c = CheckResult.of(check, passed=False, message=stopped)
                else:
                    c = graded.result
                    notes.extend(graded.notes)
                    incidents.extend(graded.incidents)
            results.append(c)
            if on_check:
                on_check(c)
        return LabOutcome(tuple(results), (*verdicts, *incident_verdicts(incidents)), tuple(notes),
                          {"compile": t_compile})

    def _compile_student(self, lab: LabSpec, folder: Path):
        programs, verdicts = {}, []
        t0 = time.perf_counter()
        for spec in lab.programs:
            try:
                vs, fs = student_sources(folder, spec.vertex, spec.fragment)
            except SubmissionFileError as exc:
                verdicts.append(Verdict(exc.kind, printable(str(exc)), file=exc.file, line=exc.line, program=spec.name))
                continue
            try:
                program = build_program(self.session.ctx, vs, fs, program=spec.name)
            except ProgramBuildError as exc:
                verdicts.extend(exc.verdicts)
                continue
            mismatches = interface_mismatches(program, self.contract(lab, spec.reference), (vs, fs), spec.name)
            if mismatches:  # it could not receive what glgrade uploads: nothing to draw
                program.release()
                verdicts.extend(mismatches)
            else:
                programs[spec.name] = program
        return programs, verdicts, time.perf_counter() - t0

    def contract(self, lab: LabSpec, reference: str) -> Contract:
        """The interface a student program of ``lab`` must match: what the reference declares,
        less the normal matrix where the lab does not provide it."""
        key = (reference, lab.provides_nmatrix)
        if key not in self._contracts:
            self._contracts[key] = Contract.from_programs(
                [self.session.reference_program(reference)], leave_out=() if lab.provides_nmatrix else ("Nmatrix",))
        return self._contracts[key]

    def _grade_check(self, lab, check: LightingCheck, student_prog, student_renders, *, seed, artifacts,
                     diagnose, passed_images: bool = True) -> "GradedCheck":
        t0 = time.perf_counter()
        spec = lab.program(check.program)
        state = self.session.scene_state(check.scene, check.vary, seed)
        reference = self.session.reference_render(state, spec.reference, check.term)
        masks = state.mask(spec.reference, check.term)
        materials = state.materials(check.term)
        notes = []
        # Two checks with the same program, scene and uniforms need one render: the
        # key is what the GPU would see, not the check's name.
        key = (check.program, state.key, tuple(materials))
        if key in student_renders:
            notes.append(f"{check.id}: reused the render of {student_renders[key][0]} "
                         f"(same program, scene and uniforms)")
        else:
            pace = self.pace.measure(state, student_prog, self.session.reference_program(spec.reference),
                                     (spec.reference, check.term), materials, lab.provides_nmatrix)
            if pace is not None and pace.too_slow:
                raise TooSlow(check.id, check.scene, check.program, pace)
            t_draw = time.perf_counter()
            image = state.renderer.render(student_prog, materials=materials, provide_nmatrix=lab.provides_nmatrix)
            student_renders[key] = (check.id, image)
            # The student's own draw and readback, without the warm-up (scene, reference, masks).
            image.timings["student_s"] = time.perf_counter() - t_draw
        student = student_renders[key][1]
        cmp = compare_images(student.colour, student.coverage, reference.colour, masks, check.tolerance)
        diagnoses, closest, incidents, behaviour = [], None, [], {}
        if not cmp.passed and cmp.verdict == "lighting" and diagnose:
            diagnoses, closest, behaviour = self._diagnose(lab, check, spec.reference, state, student, reference,
                                                           masks, student_prog)
        elif cmp.verdict == "too-few-pixels":  # the lab's fault: never a pass, said once per submission
            incidents.append(Incident(VerdictKind.LAB_ERROR, check, cmp))
        elif not cmp.passed and cmp.verdict != "lighting":  # (wrong lighting, not diagnosed: no incident)
            if cmp.verdict == "nan-output":
                cmp = replace(cmp, metrics={**cmp.metrics, "nonfinite_cause": likely_nan_cause(state, cmp.bad)})
            incidents.append(Incident(VerdictKind.GEOMETRY_MISMATCH if cmp.verdict == "geometry"
                                      else VerdictKind.NAN_OUTPUT, check, cmp))
        metrics = {**cmp.metrics, "render_s": student.timings.get("student_s", 0.0), **behaviour}
        images = {}
        if artifacts is not None and (passed_images or not cmp.passed):
            images = write_check_images(Path(artifacts), check, student, reference, cmp, masks, closest,
                                        encoded=state.pictures)
            metrics["heatmap_max"] = HEATMAP_MAX  # the scale of the error picture just written
        result = CheckResult.of(
            check, passed=cmp.passed, message=check_message(cmp, check, diagnoses), metrics=metrics,
            diagnoses=diagnoses, images=images, time_s=time.perf_counter() - t0,
        )
        return GradedCheck(result, tuple(notes), tuple(incidents))

    def _diagnose(self, lab, check, program, state, student, reference, masks, student_prog):
        ids = check.mutants or lab.mutants
        ids = [m for m in ids if m in self.session.catalogue and self.session.catalogue[m].applies_to(program)]
        images = {m: self.session.mutant_render(state, m, program, check.term).colour for m in ids}
        compare_mask = masks.interior & student.coverage
        messages = {m: self.session.catalogue[m].message for m in ids}
        found = rank_mutants(student.colour, reference.colour, images, messages, compare_mask)
        # Behaviour (probing, fitting) names mistake families and rules out catalogue names.
        found, notes = with_behaviour(self.session, lab, check, program, state, student_prog, student, masks, found)
        closest = next(((d.id, images[d.id]) for d in found if d.id in images), None)
        return found, closest, notes


@dataclass(frozen=True)
class Incident:
    """A check that failed for a reason the whole submission shares (a wrong shape, NaN output)."""

    verdict: VerdictKind  # GEOMETRY_MISMATCH, NAN_OUTPUT or LAB_ERROR
    check: LightingCheck
    comparison: Comparison

    def where(self) -> str:
        if self.verdict is VerdictKind.LAB_ERROR:
            # A hidden check's id and scene stay hidden from the student (they are in its own result).
            if self.check.hidden:
                return "a hidden check"
            return f"{self.check.id} (scene {self.check.scene}: {self.comparison.metrics['reference_pixels']} pixels)"
        where = f"{self.check.id} (scene {self.check.scene}"
        if self.verdict is VerdictKind.NAN_OUTPUT:
            m = self.comparison.metrics
            where += f", {m['nonfinite_pixels']} pixels, the first at x={m['nonfinite_at'][0]} y={m['nonfinite_at'][1]}"
            where += f"; likely cause: {m['nonfinite_cause']}"
        return where + ")"


@dataclass(frozen=True)
class GradedCheck:
    """What grading one check produced: its result, notes on what was skipped, incidents."""

    result: CheckResult
    notes: tuple[str, ...] = ()
    incidents: tuple[Incident, ...] = ()


_VERDICT_TEXT = {
    VerdictKind.GEOMETRY_MISMATCH: "The drawn shape differs from the reference (coverage), so lighting was not compared",
    VerdictKind.NAN_OUTPUT: "The shader writes NaN or Inf",
    VerdictKind.LAB_ERROR: "A check of this lab compares too few pixels to grade anything; this is the lab's fault, "
                 "not yours",
}
_VERDICT_HINT = {VerdictKind.GEOMETRY_MISMATCH: GEOMETRY_HINT, VerdictKind.NAN_OUTPUT: NAN_HINT,
                 VerdictKind.LAB_ERROR: "your teacher has to fix its scene (glgrade validate names it)"}


def incident_verdicts(incidents) -> list[Verdict]:
    """One verdict per kind for the whole submission, naming every check and scene it hit, in order."""
    by_kind: dict[VerdictKind, list[Incident]] = {}
    for incident in incidents:
        by_kind.setdefault(incident.verdict, []).append(incident)
    return [
        Verdict(vid, f"{_VERDICT_TEXT[vid]}; {_VERDICT_HINT[vid]}. Seen in: {', '.join(i.where() for i in seen)}",
                program=seen[0].check.program)
        for vid, seen in by_kind.items()
    ]


def _stage_file(program_spec, stage: Optional[str]) -> Optional[str]:
    return {"vertex": program_spec.vertex, "fragment": program_spec.fragment}.get(stage or "")


def _not_built_message(verdicts) -> str:
    kinds = {v.id for v in verdicts}
    if VerdictKind.INTERFACE_MISMATCH in kinds and not kinds & {VerdictKind.COMPILE_ERROR, VerdictKind.LINK_ERROR}:
        return "not graded: the shaders do not match the lab's interface"
    return "not graded: the shaders did not compile" if verdicts else "not graded"
