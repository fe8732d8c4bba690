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
from ..diagnose.interface_report import interface_report
from ..diagnose.match import rank_mutants
from ..gl.binding import default_profile
from ..gl.program import ProgramBuildError, build_program
from ..gl.render import RenderedImage
from ..io.glsl_declarations import read_declarations
from ..io.shaders import student_sources
from ..model.errors import SubmissionError
from ..model.interface import InterfaceProfile, SceneFit, fit_scene, prepare_sources, transform_hint, translate_names
from ..model.lab import LabSpec, LightingCheck
from ..model.terms import isolate_term
from ..model.result import CheckResult, Verdict
from .artifacts import HEATMAP_MAX, write_check_images
from .behaviour import with_behaviour
from .lab_grader import LabOutcome, OnCheck
from .scene_state import likely_nan_cause
from .wording import GEOMETRY_HINT, NAN_HINT, check_message


class LightingGrader:
    """The grader of ``kind = "lighting"`` labs, over a GradingSession's warm state."""

    check_type = LightingCheck

    def __init__(self, session):
        self.session = session

    def grade(self, lab: LabSpec, folder: Path, checks: Sequence[LightingCheck], *, seed: Optional[int],
              artifacts: Optional[Path], diagnose: bool, on_check: Optional[OnCheck]) -> LabOutcome:
        profile = lab.interface or default_profile()
        notes, skipped = [], []
        if profile.builtin_state:
            self.session.use_compat_context()
        if not profile.is_default:
            notes.append(f"interface: graded through profile {profile.name} ({profile.source or 'built-in'})")
        programs, verdicts, reports, t_compile = self._compile_student(lab, folder, profile)
        student_renders: dict[tuple, tuple[str, RenderedImage]] = {}
        results, incidents, assumed = [], [], {}
        for check in checks:
            fit = self._fit(profile, check, seed)
            if fit.skip:
                skipped.append(check.id)
                # A hidden check's id and scene stay hidden from the student.
                notes.append("a hidden check: skipped: this interface cannot carry its scene" if check.hidden
                             else f"{check.id}: skipped: {fit.skip}")
                continue
            if check.program not in programs:
                c = CheckResult.of(check, passed=False,
                                   message="not graded: the shaders did not compile" if verdicts else "not graded")
            else:
                graded = self._grade_check(lab, check, programs[check.program], student_renders, seed=seed,
                                           artifacts=artifacts, diagnose=diagnose, profile=profile,
                                           lighting=fit.scene.lighting if fit.notes else None)
                c = graded.result
                notes.extend(graded.notes)
                incidents.extend(graded.incidents)
                for note in fit.notes:
                    assumed.setdefault(note, []).append("a hidden check" if check.hidden else check.id)
            results.append(c)
            if on_check:
                on_check(c)
        notes.extend(f"{note} (in {', '.join(dict.fromkeys(ids))})" for note, ids in assumed.items())
        findings = interface_findings(reports) if not all(c.passed for c in results) or not results else []
        hint = None if profile.is_default else transform_hint(profile)
        return LabOutcome(tuple(results), (*findings, *verdicts, *incident_verdicts(incidents, hint)), tuple(notes),
                          {"compile": t_compile}, tuple(skipped))

    def _fit(self, profile: InterfaceProfile, check: LightingCheck, seed) -> SceneFit:
        """Whether the check's scene can be given to a program of ``profile`` (glgrade's own: always)."""
        if profile.is_default:
            return SceneFit(None)
        scene = self.session.load_scene(check.scene, check.vary, seed)
        return fit_scene(profile, isolate_term(scene, check.term), check.term)

    def _compile_student(self, lab: LabSpec, folder: Path, profile: Optional[InterfaceProfile] = None):
        profile = profile or default_profile()
        programs, verdicts, reports = {}, [], {}
        t0 = time.perf_counter()
        for spec in lab.programs:
            try:
                vs, fs = student_sources(folder, spec.vertex, spec.fragment)
            except SubmissionError as exc:
                verdicts.append(Verdict("missing-file", str(exc), program=spec.name))
                continue
            vs_text, fs_text = prepare_sources((vs.text, fs.text), profile)
            vs, fs = replace(vs, text=vs_text), replace(fs, text=fs_text)
            program = None
            try:
                program = programs[spec.name] = build_program(self.session.ctx, vs, fs, program=spec.name)
            except ProgramBuildError as exc:
                verdicts.extend(exc.verdicts)
            declared = read_declarations(vs.text, vs.file, "vertex").merged(
                read_declarations(fs.text, fs.file, "fragment"))
            reports[spec.name] = interface_report(profile, spec.name, declared,
                                                  set(program) if program is not None else None)
        return programs, verdicts, reports, time.perf_counter() - t0

    def _grade_check(self, lab, check: LightingCheck, student_prog, student_renders, *, seed, artifacts,
                     diagnose, profile: Optional[InterfaceProfile] = None, lighting=None) -> "GradedCheck":
        t0 = time.perf_counter()
        spec = lab.program(check.program)
        state = self.session.scene_state(check.scene, check.vary, seed, lighting)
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
            t_draw = time.perf_counter()
            image = state.renderer.render(student_prog, materials=materials, provide_nmatrix=lab.provides_nmatrix,
                                          profile=profile)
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
            incidents.append(Incident("lab-error", check, cmp))
        elif not cmp.passed and cmp.verdict != "lighting":  # --no-diagnose: a lighting failure is no incident
            if cmp.verdict == "nan-output":
                cmp = replace(cmp, metrics={**cmp.metrics, "nonfinite_cause": likely_nan_cause(state, cmp.bad)})
            incidents.append(Incident("geometry-mismatch" if cmp.verdict == "geometry" else "nan-output", check, cmp))
        metrics = {**cmp.metrics, "render_s": student.timings.get("student_s", 0.0), **behaviour}
        images = {}
        if artifacts is not None:
            images = write_check_images(Path(artifacts), check, student, reference, cmp, masks, closest)
            metrics["heatmap_max"] = HEATMAP_MAX  # the scale of the error picture just written
        result = CheckResult.of(
            check, passed=cmp.passed, message=check_message(cmp, check, diagnoses, _hint(profile)), metrics=metrics,
            diagnoses=diagnoses, images=images, time_s=time.perf_counter() - t0,
        )
        return GradedCheck(result, tuple(notes), tuple(incidents))

    def _diagnose(self, lab, check, program, state, student, reference, masks, student_prog):
        ids = check.mutants or lab.mutants
        ids = [m for m in ids if m in self.session.catalogue and self.session.catalogue[m].applies_to(program)]
        profile = lab.interface or default_profile()
        # A mistake is named in the words of the student's interface; one that speaks of a
        # quantity this interface lacks is not a mistake this student can make.
        messages = {m: translate_names(self.session.catalogue[m].message, default_profile(), profile) for m in ids}
        ids = [m for m in ids if messages[m] is not None]
        images = {m: self.session.mutant_render(state, m, program, check.term).colour for m in ids}
        compare_mask = masks.interior & student.coverage
        found = rank_mutants(student.colour, reference.colour, images, messages, compare_mask)
        # Behaviour (probing, fitting) names mistake families and rules out catalogue names; for a
        # course's own interface its probes go through the profile and speak its names.
        found, notes = with_behaviour(self.session, lab, check, program, state, student_prog, student, masks, found)
        closest = next(((d.id, images[d.id]) for d in found if d.id in images), None)
        return found, closest, notes


@dataclass(frozen=True)
class Incident:
    """A check that failed for a reason the whole submission shares (a wrong shape, NaN output)."""

    verdict: str  # "geometry-mismatch", "nan-output" or "lab-error"
    check: LightingCheck
    comparison: Comparison

    def where(self) -> str:
        if self.verdict == "lab-error":
            # A hidden check's id and scene stay hidden from the student (they are in its own result).
            if self.check.hidden:
                return "a hidden check"
            return f"{self.check.id} (scene {self.check.scene}: {self.comparison.metrics['reference_pixels']} pixels)"
        where = f"{self.check.id} (scene {self.check.scene}"
        if self.verdict == "nan-output":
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
    "geometry-mismatch": "The drawn shape differs from the reference (coverage), so lighting was not compared",
    "nan-output": "The shader writes NaN or Inf",
    "lab-error": "A check of this lab compares too few pixels to grade anything; this is the lab's fault, "
                 "not yours",
}
_VERDICT_HINT = {"geometry-mismatch": GEOMETRY_HINT, "nan-output": NAN_HINT,
                 "lab-error": "your teacher has to fix its scene (glgrade validate names it)"}


def _hint(profile: Optional[InterfaceProfile]) -> str:
    """The vertex transform to check, in the student's interface."""
    return GEOMETRY_HINT if profile is None or profile.is_default else transform_hint(profile)


def interface_findings(reports) -> list[Verdict]:
    """The interface facts that can explain a failure, one verdict per program, put first.

    glgrade's own interface keeps its findings; only a wrong type is new to say
    there (such a uniform is left unset where writing it used to fail the grader).
    """
    findings = []
    for program, report in reports.items():
        problems = report.problems
        if report.profile == "glgrade":
            problems = tuple(r for r in problems if r.status == "wrong-type")
        if problems:
            facts = "; ".join(r.sentence(report.profile) for r in problems)
            findings.append(Verdict("interface-mismatch",
                                    f"The program does not match interface {report.profile!r}: {facts}",
                                    program=program))
    return findings


def incident_verdicts(incidents, geometry_hint: Optional[str] = None) -> list[Verdict]:
    """One verdict per kind for the whole submission, naming every check and scene it hit, in order.

    ``geometry_hint`` names the vertex transform in the student's interface (default: glgrade's)."""
    by_kind: dict[str, list[Incident]] = {}
    for incident in incidents:
        by_kind.setdefault(incident.verdict, []).append(incident)
    hints = {**_VERDICT_HINT, **({"geometry-mismatch": geometry_hint} if geometry_hint else {})}
    return [
        Verdict(vid, f"{_VERDICT_TEXT[vid]}; {hints[vid]}. Seen in: {', '.join(i.where() for i in seen)}",
                program=seen[0].check.program)
        for vid, seen in by_kind.items()
    ]
