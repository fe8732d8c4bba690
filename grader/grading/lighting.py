"""Grading a lighting lab's checks: compile, render each check's scene, compare, find, diagnose.

The warm state (GL programs, scene renders, masks) is the GradingSession's, so
that a worker grading a class pays for it once; this grader holds only the
procedure, and what it says about a submission (compile errors, one verdict
per kind of incident: a wrong shape, NaN output; the findings judged once: the
output alpha, inputs never written, uniforms outside the interface).

A failing check's image-level findings (grader/model/findings.py) come before
any catalogue mistake, and a mistake is named only when its render explains
the picture (grader/diagnose/match.py).
"""
from __future__ import annotations

import time
from dataclasses import dataclass, replace
from pathlib import Path
from typing import TYPE_CHECKING, Callable, Optional, Sequence

import numpy as np

from ..compare.metrics import ALPHA, Comparison, compare_images
from ..diagnose.alpha import AlphaSample, alpha_finding
from ..diagnose.catalogue import UNPROVIDED_UNIFORM_MUTANTS
from ..diagnose.interface import fragment_outputs, unread_outputs_like, unwritten_inputs, unwritten_outputs
from ..diagnose.match import rank_mutants
from ..diagnose.picture import picture_findings
from ..gl.binding import default_profile, unbound_uniforms
from ..gl.contract import Contract, interface_mismatches
from ..gl.outputs import output_mismatches
from ..gl.program import ProgramBuildError
from ..gl.render import RenderedImage
from ..io.glsl_portability import float_suffix_note
from ..io.shaders import student_sources
from ..model.errors import SubmissionFileError
from ..model.findings import Finding, explains_picture, in_report_order
from ..model.interface import (InterfaceProfile, SceneFit, fit_scene, glsl_version, prepare_sources, transform_hint,
                               translate_names)
from ..model.lab import CHECK_REPAIR_BUDGET_S as CHECK_BUDGET_S, LabSpec, LightingCheck
from ..model.request import GradingRequest
from ..model.terms import isolate_term
from ..model.result import CheckResult, Verdict
from ..model.text import printable
from ..model.verdicts import Phase, VerdictKind
from ..model.spots import FADE_UNIFORMS
from .artifacts import HEATMAP_MAX, write_check_images
from .lab_grader import LabOutcome, OnCheck
from . import warm_cache
from .pace import PaceMeter, TooSlow
if TYPE_CHECKING:
    from .repair import Target

from .scene_state import describe_difference, describe_places, likely_nan_cause
from ..model.message import N_, Message, joined, say, sayn
from .wording import FEW_PIXELS, UNDEFINED_KINDS, GEOMETRY_HINT, NAN_HINT, check_message, difference_sentence, percent, term_name


class LightingGrader:
    """The grader of ``kind = "lighting"`` labs, over a GradingSession's warm state."""

    check_type = LightingCheck

    def __init__(self, session):
        self.session = session
        self._contracts: dict[tuple, Contract] = {}
        self.pace = PaceMeter()

    def grade(self, request: GradingRequest, folder: Path, checks: Sequence[LightingCheck], *,
              on_check: Optional[OnCheck]) -> LabOutcome:
        """The request's ``repair_budget``: seconds of repair search for a submission with failing
        visible checks (None: the check command's default, 0: none); its ``show_edits``: repairs
        carry the edited code whatever the lab's ``[feedback] repairs`` says (a teacher's batch)."""
        lab, seed = request.lab, request.seed
        profile = lab.interface or default_profile()
        budget = CHECK_BUDGET_S if request.repair_budget is None else float(request.repair_budget)
        searching = request.diagnose and budget > 0 and lab.repairs != "off"
        targets: dict[str, Callable[[], Target]] = {}  # made into Targets only if a search runs
        deferred: list[int] = []  # failing checks reported once the search has verified their causes
        notes, skipped = [], []
        if profile.builtin_state:
            self.session.use_compat_context()
        if not profile.is_default:
            notes.append(say("interface: graded through profile {name} ({source})", name=profile.name,
                             source=profile.source or say("built-in")))
        programs, verdicts, t_compile, interfaces, reports, read_notes = self._compile_student(lab, folder, profile)
        notes.extend(read_notes)
        student_renders: dict[tuple, tuple[str, RenderedImage]] = {}
        results, incidents, samples, assumed = [], [], [], {}
        stopped: Optional[str] = None  # why the remaining checks are not graded
        for check in checks:
            fit = self._fit(profile.for_program(check.program), check, seed)
            if fit.skip:
                skipped.append(check.id)
                # A hidden check's id and scene stay hidden from the student.
                notes.append(say("a hidden check: skipped: this interface cannot carry its scene") if check.hidden
                             else say("{check}: skipped: {why}", check=check.id, why=fit.skip))
                continue
            if stopped is not None:
                c = CheckResult.of(check, passed=False, message=stopped)
            elif check.program not in programs:
                c = CheckResult.of(check, passed=False, message=_not_built_message(verdicts, check.program))
            else:
                try:
                    graded = self._grade_check(request, check, programs[check.program], student_renders,
                                               inputs=interfaces[check.program].findings,
                                               profile=profile.for_program(check.program),
                                               lighting=fit.scene.lighting if fit.notes else None)
                except TooSlow as slow:  # the same answer under any load, in seconds, not at the time limit
                    stage = slow.pace.stage
                    verdicts.append(Verdict(VerdictKind.TOO_SLOW, slow.message, stage=stage,
                                            file=_stage_file(lab.program(check.program), stage),
                                            program=check.program))
                    stopped = say("not graded: the shaders are far slower than the reference (stopped at {check})",
                                  check=check.id)
                    c = CheckResult.of(check, passed=False, message=stopped)
                else:
                    c = graded.result
                    if graded.target is not None:
                        targets[check.id] = graded.target
                    notes.extend(graded.notes)
                    incidents.extend(graded.incidents)
                    if graded.alpha is not None:
                        samples.append(graded.alpha)
                    for note in fit.notes:
                        assumed.setdefault(note, []).append(say("a hidden check") if check.hidden else check.id)
            results.append(c)
            if searching and not c.passed and check.id in targets:
                deferred.append(len(results) - 1)
            elif on_check:
                on_check(c)
        if deferred:
            # The search's module (its operators, the GLSL parser) is imported only when a
            # submission is searched: a passing one, or a batch with the search off, never is.
            from .repair import verify_causes

            results = verify_causes(self.session, lab, profile, results, {k: make() for k, make in targets.items()},
                                    self._originals, budget,
                                    request.show_edits or lab.repairs == "edit", notes)
        for i in deferred:
            if on_check:
                on_check(results[i])
        # Inputs never written, uniforms outside the interface: said once for the submission
        # (and first on every failing check of that program); the alpha, judged once.
        findings = [f for i in interfaces.values() for f in i.findings]
        if deferred and all(results[i].repairs for i in deferred if not results[i].hidden):
            # Every failing check passes once the verified edits are made, with every uniform the
            # grader never sets left at zero: such a uniform is read, but it is not what is wrong.
            unset = [f for f in findings if f.kind == "unprovided-uniform" and "mutant" not in f.evidence]
            for f in unset:
                names = ", ".join(f"`{u}`" for u in f.evidence.get("uniforms", ()))
                notes.append(say("your shader also reads {names}, which the grader never sets (it stays zero); "
                                 "with it at zero the verified changes make every failing check pass, so it is not "
                                 "what is wrong", names=names))
            findings = [f for f in findings if f not in unset]
            results = [replace(c, findings=tuple(f for f in c.findings if f not in unset)) for c in results]
        alpha = _judge_alpha(lab, samples, {n: i.output for n, i in interfaces.items()})
        if isinstance(alpha, CheckResult):
            results.append(alpha)
            if on_check:
                on_check(alpha)
        elif alpha is not None:
            findings.append(alpha)
        notes.extend(say("{note} (in {checks})", note=note, checks=joined(list(dict.fromkeys(ids)), ", "))
                     for note, ids in assumed.items())
        mismatch = interface_findings(reports) if not results or not all(c.passed for c in results) else []
        hint = None if profile.is_default else transform_hint(profile)
        return LabOutcome(tuple(results), (*mismatch, *verdicts, *incident_verdicts(incidents, hint)), tuple(notes),
                          {"compile": t_compile}, findings=tuple(findings), extra_points=lab.alpha_points,
                          skipped=tuple(skipped))

    def _fit(self, profile: InterfaceProfile, check: LightingCheck, seed) -> SceneFit:
        """Whether the check's scene can be given to a program of ``profile`` (glgrade's own: always)."""
        if profile.is_default:
            return SceneFit(None)
        scene = self.session.load_scene(check.scene, check.vary, seed)
        return fit_scene(profile, isolate_term(scene, check.term), check.term)

    def _compile_student(self, lab: LabSpec, folder: Path, profile: Optional[InterfaceProfile] = None):
        profile = profile or default_profile()
        programs, verdicts, interfaces, reports = {}, [], {}, {}
        self._originals = {}  # program -> {stage: (file, text)} as the student wrote them
        read_notes: list[str] = []  # how the files were read (a comment that is not UTF-8)
        t0 = time.perf_counter()
        base = profile
        for spec in lab.programs:
            profile = base.for_program(spec.name)  # a course whose programs name things apart
            try:
                vs, fs = student_sources(folder, spec.vertex, spec.fragment)
            except SubmissionFileError as exc:
                # a message's parameters are the lab's file names; a plain text is escaped here
                verdicts.append(Verdict(exc.kind, exc.text or printable(str(exc)), file=exc.file, line=exc.line,
                                        program=spec.name))
                continue
            self._originals[spec.name] = {"vertex": (vs.file, vs.text), "fragment": (fs.file, fs.text)}
            for note in vs.notes + fs.notes:  # a file shared by two programs is noted once
                said = note if isinstance(note, Message) else printable(note)
                if said not in read_notes:
                    read_notes.append(said)
            own_texts = (vs.text, fs.text)  # the files as written, before a prelude goes in front
            vs_text, fs_text = prepare_sources((vs.text, fs.text), profile)
            vs, fs = replace(vs, text=vs_text), replace(fs, text=fs_text)
            try:
                program = self.session.student_program(vs, fs, spec.name)
            except ProgramBuildError as exc:
                verdicts.extend(exc.verdicts)
                continue
            for own, compiled, file in zip(own_texts, (vs_text, fs_text), (vs.file, fs.file)):
                # What this driver took although the file's GLSL version has no such thing (0.0f
                # in GLSL 1.10): a note that costs nothing, since a strict driver would refuse it.
                note = float_suffix_note(own, file, *glsl_version(compiled))
                if note is not None and note not in read_notes:
                    read_notes.append(note)
            outputs = [v.name for v in fragment_outputs(fs.text) if v.type != "block"]
            misplaced = output_mismatches(program, fs, outputs, spec.name)
            if misplaced:  # its colour never reaches the picture read: nothing to draw (it read as NaN)
                verdicts.extend(misplaced)
                continue
            if not profile.is_default:
                # A course's own interface: the profile says the names and types (interface_report);
                # a wrong-typed one is left unset and named first when a check fails.  Imported
                # here, as behaviour is in _diagnose: a cold worker grading glgrade's own
                # interface, or a passing submission, never loads them (about 12 ms).
                from ..diagnose.interface_report import interface_report
                from ..io.glsl_declarations import read_declarations, read_declarations_after

                if any(profile.prelude):
                    declared = read_declarations_after(profile.prelude[0], own_texts[0], vs.file, "vertex").merged(
                        read_declarations_after(profile.prelude[1], own_texts[1], fs.file, "fragment"))
                else:
                    declared = read_declarations(vs.text, vs.file, "vertex").merged(
                        read_declarations(fs.text, fs.file, "fragment"))
                reports[spec.name] = interface_report(profile, spec.name, declared, set(program))
                programs[spec.name] = program
                interfaces[spec.name] = StageInterfaces.read(vs, fs, program, lab, profile)
                continue
            mismatches = interface_mismatches(program, self.contract(lab, spec.reference), (vs, fs), spec.name)
            if mismatches:  # it could not receive what glgrade uploads: nothing to draw
                program.release()
                verdicts.extend(mismatches)
            else:
                programs[spec.name] = program
                interfaces[spec.name] = StageInterfaces.read(vs, fs, program, lab)
        return programs, verdicts, time.perf_counter() - t0, interfaces, reports, read_notes

    def contract(self, lab: LabSpec, reference: str) -> Contract:
        """The interface a student program of ``lab`` must match: what the reference declares,
        less the normal matrix where the lab does not provide it."""
        key = (reference, lab.provides_nmatrix)
        if key not in self._contracts:
            # glgrade's own uniforms of a course's spot fade are the reference's, not the lab's
            # interface: a student declaring one is told nothing about its type.
            leave_out = tuple(name for _, name, _ in FADE_UNIFORMS) + (() if lab.provides_nmatrix else ("Nmatrix",))
            # Read from the compiled reference once per machine, then from the disk cache:
            # a cold worker need not compile the reference for it (warm_cache.py).
            ckey = (warm_cache.contract_key(self.session.renderer, [self.session.reference_sources(reference)],
                                            leave_out) if self.session.disk_cache else None)
            entries = warm_cache.load_contract(ckey)
            if entries is None:
                contract = Contract.from_programs([self.session.reference_program(reference)], leave_out=leave_out)
                warm_cache.store_contract(ckey, contract.entries)
            else:
                contract = Contract(entries)
            self._contracts[key] = contract
        return self._contracts[key]

    def _grade_check(self, request: GradingRequest, check: LightingCheck, student_prog, student_renders, *,
                     inputs=(), profile: Optional[InterfaceProfile] = None,
                     lighting=None) -> "GradedCheck":
        t0 = time.perf_counter()
        lab, seed, artifacts = request.lab, request.seed, request.artifacts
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
            notes.append(say("{check}: reused the render of {other} (same program, scene and uniforms)",
                             check=check.id, other=student_renders[key][0]))
        else:
            pace = self.pace.measure(state, student_prog, lambda: self.session.reference_program(spec.reference),
                                     (spec.reference, check.term), materials, lab.provides_nmatrix, profile,
                                     disk_key=lambda: warm_cache.pace_key(
                                         state.cache_key, spec.reference, check.term,
                                         self.session.reference_sources(spec.reference)))
            if pace is not None and pace.too_slow:
                raise TooSlow(check.id, check.scene, check.program, pace)
            t_draw = time.perf_counter()
            image = state.renderer.render(student_prog, materials=materials, provide_nmatrix=lab.provides_nmatrix,
                                          profile=profile)
            student_renders[key] = (check.id, image)
            # The student's own draw and readback, without the warm-up (scene, reference, masks).
            image.timings["student_s"] = time.perf_counter() - t_draw
        student = student_renders[key][1]
        # R, G, B decide the check; the alpha is measured here and judged once per submission.
        cmp = compare_images(student.colour, student.coverage, reference.colour, masks, check.tolerance)
        compared = masks.coverage & student.coverage & ~masks.dont_care
        if cmp.verdict in ("pass", "lighting", "nan-output") and any(f.kind in UNDEFINED_KINDS for f in inputs):
            # An output never written, or an input the vertex shader never writes: GLSL leaves the
            # colour undefined, and what a driver draws for it is its own (llvmpipe: bits that
            # read as NaN; softpipe: zeros; a GPU: whatever its registers held).  A verdict on
            # that picture would be the driver's, so no check of the program passes and none is
            # judged on its colours: the shaders' text is the cause (its finding says which name).
            # The coverage is not undefined: a geometry mismatch or a lab's too-small scene stands.
            cmp = Comparison(False, "undefined", {"covered_pixels": cmp.metrics.get("covered_pixels", 0),
                                                  "coverage_mismatch": cmp.metrics.get("coverage_mismatch", 0.0)})
        alpha = None
        if cmp.verdict in ("pass", "lighting"):
            a = _compare_alpha(student, reference, masks, compared, check.tolerance)
            alpha = AlphaSample.measure(check.id, check.program, check.scene, check.hidden, a,
                                        student.colour[..., 3], reference.colour[..., 3], compared)
        findings, places = [], None
        if not cmp.passed:
            findings, places = self._findings(check, spec.reference, state, student, reference, masks, cmp,
                                              compared, _hint(profile))
            findings = list(in_report_order(list(inputs) + findings))
        diagnoses, closest, incidents, behaviour = [], None, [], {}
        nan_cause: Optional[Message] = None  # what likely divided by zero (its English is in the metrics)
        evidenced = tuple(f.evidence["mutant"] for f in findings
                          if f.kind == "unprovided-uniform" and "mutant" in f.evidence)
        # What the shaders' text shows (an output or input never written, a uniform outside the
        # interface) is the cause, and so is a black or flat picture (the term adds no light,
        # nothing is lit): no name is tried, neither by picture nor by behaviour, except the
        # mistake a read-but-unprovided uniform is.
        from_source = explains_picture(findings)
        if not cmp.passed and cmp.verdict == "lighting" and request.diagnose and (evidenced or not from_source):
            diagnoses, closest, behaviour = self._diagnose(
                lab, check, spec.reference, state, student, reference, masks, student_prog, cmp,
                only=evidenced, by_behaviour=not evidenced)
        elif cmp.verdict == "too-few-pixels":  # the lab's fault: never a pass, said once per submission
            incidents.append(Incident(VerdictKind.LAB_ERROR, check, cmp))
        elif not cmp.passed and cmp.verdict not in ("lighting", "undefined"):  # (not diagnosed: no incident)
            if cmp.verdict == "nan-output":
                unwritten = [f for f in inputs if f.kind in ("unwritten-output", "unwritten-input")]
                nan_cause = _short_cause(unwritten[0]) if unwritten else likely_nan_cause(state, cmp.bad)
                cmp = replace(cmp, metrics={**cmp.metrics, "nonfinite_cause": nan_cause.english})
            kind = VerdictKind.NAN_OUTPUT if cmp.verdict != "geometry" else (
                VerdictKind.DRAW_REFUSED if _refused(student) else VerdictKind.GEOMETRY_MISMATCH)
            incidents.append(Incident(kind, check, cmp, nan_cause))
        # Behaviour's plain observations (what the picture responds to, the model it fits) are findings.
        behaviour = dict(behaviour)
        findings = list(in_report_order(findings + list(behaviour.pop("findings", ()))))
        how: Optional[Message] = None
        if cmp.verdict == "lighting" and not places and not any(f.kind in ("black", "constant") for f in findings):
            # Many pixels differ, or the mean alone failed: say how and where, not only how much.
            how = describe_difference(state, student.colour[..., :3], reference.colour[..., :3], compared,
                                      cmp.bad, check.tolerance.pixel)
        metrics = {**cmp.metrics, "render_s": student.timings.get("student_s", 0.0), **behaviour}
        if cmp.verdict == "lighting":
            # The limits it was held to, so that a report can say which one failed (a check can
            # fail on its mean error with no pixel over the per-pixel threshold).
            tol = check.tolerance
            metrics.update(max_error_limit=tol.max, mean_error_limit=tol.mean, bad_fraction_limit=tol.bad_fraction)
        alpha_differs = alpha is not None and not alpha.passed
        if alpha_differs:
            metrics["alpha_max_error"] = alpha.max_error
        images = {}
        if artifacts is not None and (request.passed_images or not cmp.passed or alpha_differs):
            images = write_check_images(Path(artifacts), check, student, reference, cmp, masks, closest,
                                        encoded=state.pictures, marked=places, show_alpha=alpha_differs)
            metrics["heatmap_max"] = HEATMAP_MAX  # the scale of the error picture just written
        result = CheckResult.of(
            check, passed=cmp.passed,
            message=check_message(cmp, check, diagnoses, tuple(findings), places, alpha_differs, _hint(profile),
                                  how, nan_cause),
            metrics=metrics, diagnoses=diagnoses, images=images, time_s=time.perf_counter() - t0,
            findings=findings,
        )
        def target() -> "Target":
            from .repair import Target

            return Target(check, state, reference, masks, materials, cmp.passed,
                          float(cmp.metrics.get("mean_error", 0.0)), lab.provides_nmatrix, tuple(diagnoses),
                          cmp.verdict, tuple(findings),
                          lambda ds: check_message(cmp, check, ds, tuple(findings), places, alpha_differs,
                                                   _hint(profile), nan_cause=nan_cause))
        return GradedCheck(result, tuple(notes), tuple(incidents), alpha, target)

    def _findings(self, check, program, state, student, reference, masks, cmp, compared, hint=GEOMETRY_HINT):
        """The image-level findings of a failing check, and the places of a few failing pixels
        (``hint``: the vertex transform in the student's interface)."""
        what = term_name(check.term)
        m = cmp.metrics
        if cmp.verdict == "geometry" and _refused(student):
            # Nothing drawn because OpenGL would not draw: the transform was never run.
            return [Finding("draw-refused", say("OpenGL refused to draw with your program ({error}), so nothing was "
                                                "drawn; this says nothing about your vertex transform. {hint}.",
                                                error=student.gl_error, hint=REFUSED_HINT),
                            {"gl_error": student.gl_error})], None
        if cmp.verdict == "geometry":
            found = [Finding("geometry", say("The shape drawn differs from the reference on {share} of its pixels; "
                                             "{hint}.", share=percent(m["coverage_mismatch"]), hint=hint),
                             {"coverage_mismatch": m["coverage_mismatch"]})]
            if not student.coverage.any():
                found.insert(0, Finding("empty", say("Nothing was drawn: every pixel is background."),
                                        {"reference_pixels": int(masks.coverage.sum())}))
            return found, None
        if cmp.verdict == "nan-output":
            return [Finding("nan-output", say("Your shader writes NaN or Inf on {pixels} pixels of scene {scene}.",
                                              pixels=m["nonfinite_pixels"], scene=check.scene),
                            {"pixels": m["nonfinite_pixels"], "first": m.get("nonfinite_at")})], None
        if cmp.verdict != "lighting":
            return [], None
        found = picture_findings(student.colour[..., :3], reference.colour[..., :3], compared, check.tolerance, what,
                                 objects=state.probe.object_id)
        n_bad = int(m.get("bad_pixels", 0))
        if not 0 < n_bad <= FEW_PIXELS:
            return found, None  # many pixels (the picture says where), or failed on the mean alone
        places = describe_places(state, program, check.term, cmp.bad, masks.band)
        found.append(Finding("few-pixels", difference_sentence(cmp, what, check.tolerance, places),
                             {"pixels": places, "max_error": m["max_error"]}))
        return found, places

    def _diagnose(self, lab, check, program, state, student, reference, masks, student_prog, cmp, *, only=(),
                  by_behaviour: bool = True):
        """Catalogue mistakes whose render explains the picture (only those in ``only`` when
        given), then behaviour's families and contradictions (``by_behaviour``)."""
        ids = only or check.mutants or lab.mutants
        ids = [m for m in ids if m in self.session.catalogue and self.session.catalogue[m].applies_to(program)]
        profile = (lab.interface or default_profile()).for_program(check.program)
        # A mistake is named in the words of the student's interface; one that speaks of a
        # quantity this interface lacks is not a mistake this student can make.
        messages = {m: translate_names(self.session.catalogue[m].message, default_profile(), profile) for m in ids}
        ids = [m for m in ids if messages[m] is not None]
        images = {m: r.colour for m, r in self.session.mutant_renders(state, ids, program, check.term).items()}
        found = rank_mutants(student.colour, student.coverage, reference.colour, images, messages, masks,
                             check.tolerance, cmp.severity, cmp.metrics.get("mean_error"))
        notes = {}
        if by_behaviour:
            # Behaviour (probing, fitting) names mistake families and rules out catalogue names.
            from .behaviour import with_behaviour

            found, notes = with_behaviour(self.session, lab, check, program, state, student_prog, student, masks,
                                          found)
        closest = next(((d.id, images[d.id]) for d in found if d.id in images), None)
        return found, closest, notes


@dataclass(frozen=True)
class Incident:
    """A check that failed for a reason the whole submission shares (a wrong shape, NaN output)."""

    verdict: VerdictKind  # GEOMETRY_MISMATCH, DRAW_REFUSED, NAN_OUTPUT or LAB_ERROR
    check: LightingCheck
    comparison: Comparison
    cause: Optional[Message] = None  # NaN output: what likely divided by zero

    def where(self) -> Message:
        if self.verdict is VerdictKind.LAB_ERROR:
            # A hidden check's id and scene stay hidden from the student (they are in its own result).
            if self.check.hidden:
                return say("a hidden check")
            return say("{check} (scene {scene}: {pixels} pixels)", check=self.check.id, scene=self.check.scene,
                       pixels=self.comparison.metrics["reference_pixels"])
        if self.verdict is VerdictKind.NAN_OUTPUT:
            m = self.comparison.metrics
            return say("{check} (scene {scene}, {pixels} pixels, the first at x={x} y={y}; likely cause: {cause})",
                       check=self.check.id, scene=self.check.scene, pixels=m["nonfinite_pixels"],
                       x=m["nonfinite_at"][0], y=m["nonfinite_at"][1], cause=self.cause or m["nonfinite_cause"])
        return say("{check} (scene {scene})", check=self.check.id, scene=self.check.scene)


@dataclass(frozen=True)
class GradedCheck:
    """What grading one check produced: its result, notes on what was skipped, incidents."""

    result: CheckResult
    notes: tuple[str, ...] = ()
    incidents: tuple[Incident, ...] = ()
    alpha: Optional[AlphaSample] = None  # what this check's renders showed of the alpha
    # What the repair search needs to draw this check again, made only when a search runs.
    target: Optional[Callable[[], "Target"]] = None


@dataclass(frozen=True)
class StageInterfaces:
    """What a student's two stages declare: the inputs never written, the fragment output."""

    findings: tuple[Finding, ...]
    output: Optional[tuple[str, str]]  # (name, type) of the one fragment output, if there is one

    @classmethod
    def read(cls, vs, fs, program=None, lab: Optional[LabSpec] = None,
             profile: Optional[InterfaceProfile] = None) -> "StageInterfaces":
        found = []
        own = profile is None or profile.is_default  # another interface's uniforms: interface_findings
        # glgrade's own names, as its profile lists them; Nmatrix in a lab that leaves it out is one of
        # them (it has its own finding below).
        unbound = unbound_uniforms(program, profile or default_profile()) \
            if own and program is not None and lab is not None else []
        if unbound:
            listed = _names(unbound)
            one = len(unbound) == 1
            found.append(Finding(
                "unprovided-uniform",
                sayn("Your shader reads the uniform {listed}, which is not part of the shader interface: the grader "
                     "never sets it, so it stays zero (black for a colour). Use the interface's names "
                     "(lights[i].diffuse, material.diffuse, globalAmbient, ...; see the lab's README).",
                     "Your shader reads the uniforms {listed}, which are not part of the shader interface: the grader "
                     "never sets them, so they stay zero (black for a colour). Use the interface's names "
                     "(lights[i].diffuse, material.diffuse, globalAmbient, ...; see the lab's README).",
                     len(unbound), listed=listed),
                {"uniforms": unbound}))
        if own and program is not None and lab is not None and not lab.provides_nmatrix \
                and program.get("Nmatrix", None) is not None:
            # The linked program's active uniforms: it really reads Nmatrix (not just declares it).
            found.append(Finding(
                "unprovided-uniform",
                say("Your shader reads the uniform `Nmatrix`, which the {lab} lab does not provide: it stays zero, "
                    "so every normal multiplied by it is zero. Derive the normal matrix in the shader, "
                    "transpose(inverse(mat3(VMmatrix))).", lab=lab.id),
                {"uniform": "Nmatrix", "mutant": UNPROVIDED_UNIFORM_MUTANTS["Nmatrix"]}))
        for var in unwritten_outputs(fs.text):
            found.append(Finding(
                "unwritten-output",
                say("{file} never writes its output `{name}` (it is declared, never assigned; a line commented "
                    "out?), so every pixel's colour is undefined (black, garbage or NaN): assign `{name}` at the end "
                    "of main().", file=fs.file, name=var["name"]),
                {"output": var["name"], "fragment": fs.file}))
        for var in unwritten_inputs(vs.text, fs.text):
            name = var["name"]
            if var["declared_in_vertex"]:
                how = say("{vertex} declares `out {type} {name}` but never assigns it", vertex=vs.file,
                          type=var["type"], name=name)
            else:
                how = say("{fragment} reads it, but {vertex} has no output of that name", fragment=fs.file,
                          vertex=vs.file)
                alike = unread_outputs_like(vs.text, fs.text, name)
                if alike:
                    how = joined([how, say("(it writes {names}: renamed?)",
                                           names=", ".join(f"`{a}`" for a in alike))])
            found.append(Finding(
                "unwritten-input",
                say("`{name}` is never written by the vertex shader: {how}. The driver links the two stages anyway "
                    "and the input's value is undefined (it reads as zero or garbage), so everything computed from "
                    "it is wrong; write `{name}` in {vertex} under the same name.", name=name, how=how,
                    vertex=vs.file),
                {"input": name, "type": var["type"], "fragment": fs.file, "vertex": vs.file,
                 "declared_in_vertex": var["declared_in_vertex"]}))
        outputs = fragment_outputs(fs.text)
        output = (outputs[0].name, outputs[0].type) if len(outputs) == 1 else None
        return cls(tuple(found), output)


def _compare_alpha(student, reference, masks, compared, tol) -> Comparison:
    """The alpha channel compared like a term, with a fast path for the common case: an
    alpha within the per-pixel threshold on every compared pixel passes without the band's
    neighbourhood search."""
    d = np.abs(student.colour[..., 3][compared] - reference.colour[..., 3][compared])
    if d.size and np.isfinite(d).all() and float(d.max()) <= tol.pixel:
        return Comparison(True, "pass", {"max_error": float(d.max()), "bad_fraction": 0.0})
    return compare_images(student.colour, student.coverage, reference.colour, masks, tol, ALPHA)


def _names(names: list[str]) -> str:
    quoted = [f"`{n}`" for n in names]
    return quoted[0] if len(quoted) == 1 else ", ".join(quoted[:-1]) + " and " + quoted[-1]


def _short_cause(finding: Finding) -> Message:
    """An unwritten output or input as the cause of undefined (NaN) pixels."""
    ev = finding.evidence
    if finding.kind == "unwritten-output":
        return say("{fragment} never writes its output `{output}`, so its value is undefined",
                   fragment=ev["fragment"], output=ev["output"])
    return say("the input `{input}` is never written by {vertex}, so its value is undefined", input=ev["input"],
               vertex=ev["vertex"])


ALPHA_CHECK_ID = "alpha"


def _judge_alpha(lab: LabSpec, samples: list[AlphaSample], outputs: dict):
    """The alpha, once per submission: a check of its own when the lab gives it points
    (always there, so the lab's points add up), else a finding (None when it is right or
    nothing measured it)."""
    finding = alpha_finding(samples, outputs)
    if lab.alpha_points <= 0.0:
        return finding
    if not samples:
        passed, message = False, say("not graded: no check measured the alpha")
    elif finding is None:
        passed, message = True, say("The output alpha is the material's diffuse alpha on every check.")
    else:
        passed, message = False, finding.text or finding.message
    return CheckResult(id=ALPHA_CHECK_ID, title="Output alpha is material.diffuse.a", passed=passed,
                       max_score=lab.alpha_points, message=message, term="alpha",
                       findings=() if finding is None else (finding,))


_VERDICT_TEXT = {
    VerdictKind.GEOMETRY_MISMATCH: say("The drawn shape differs from the reference (coverage), so lighting was not "
                                       "compared"),
    VerdictKind.NAN_OUTPUT: say("The shader writes NaN or Inf"),
    VerdictKind.DRAW_REFUSED: say("OpenGL refused to draw with the program (a GL error, not a wrong transform), so "
                                  "nothing was compared"),
    VerdictKind.LAB_ERROR: say("A check of this lab compares too few pixels to grade anything; this is the lab's "
                               "fault, not yours"),
}
# Why GL refuses a draw that compiled and linked; the grader gives every sampler a unit of its
# own (gl/samplers.py), so what is left is in the program.
REFUSED_HINT = say("OpenGL refuses a draw whose program cannot run in the state it is given (the grader gives "
                   "each sampler a texture unit of its own, so that is not it); where GL's program validation "
                   "says why, each check's message quotes it")


def _refused(image) -> bool:
    """The student's draw raised a GL error and left nothing on the picture."""
    return getattr(image, "gl_error", None) is not None and not image.coverage.any()


_VERDICT_HINT = {VerdictKind.GEOMETRY_MISMATCH: GEOMETRY_HINT, VerdictKind.NAN_OUTPUT: NAN_HINT,
                 VerdictKind.DRAW_REFUSED: REFUSED_HINT,
                 VerdictKind.LAB_ERROR: say("your teacher has to fix its scene (glgrade validate names it)")}

_TRANSFORM = "check the vertex transform: "


def _hint(profile: Optional[InterfaceProfile]) -> Message:
    """The vertex transform to check, in the student's interface."""
    return GEOMETRY_HINT if profile is None or profile.is_default else _hint_message(transform_hint(profile))


def _hint_message(text: str) -> Message:
    """model/interface.py's transform hint as a message: its code said as it is."""
    if text.startswith(_TRANSFORM):
        return say("check the vertex transform: {code}", code=text[len(_TRANSFORM):])
    return say("{text}", text=text)


def interface_findings(reports) -> list[Verdict]:
    """For a course's own interface: the facts that can explain a failure, one verdict per
    program, put first (glgrade's own interface is checked by gl/contract.py instead)."""
    findings = []
    for program, report in reports.items():
        problems = report.problems
        if problems:
            facts = "; ".join(r.sentence(report.profile) for r in problems)
            findings.append(Verdict(VerdictKind.INTERFACE_MISMATCH,
                                    printable(f"The program does not match interface {report.profile!r}: {facts}"),
                                    program=program))
    return findings


def incident_verdicts(incidents, geometry_hint: Optional[str] = None) -> list[Verdict]:
    """``geometry_hint``: model/interface.py's transform hint for a course's own interface."""
    """One verdict per kind for the whole submission, naming every check and scene it hit, in order."""
    by_kind: dict[VerdictKind, list[Incident]] = {}
    for incident in incidents:
        by_kind.setdefault(incident.verdict, []).append(incident)
    hints = {**_VERDICT_HINT, **({VerdictKind.GEOMETRY_MISMATCH: _hint_message(geometry_hint)} if geometry_hint else {})}
    return [
        Verdict(vid, say("{what}; {hint}. Seen in: {checks}", what=_VERDICT_TEXT[vid], hint=hints[vid],
                         checks=joined([i.where() for i in seen], ", ")),
                program=seen[0].check.program)
        for vid, seen in by_kind.items()
    ]


def _stage_file(program_spec, stage: Optional[str]) -> Optional[str]:
    return {"vertex": program_spec.vertex, "fragment": program_spec.fragment}.get(stage or "")


def _not_built_message(verdicts, program: Optional[str] = None) -> str:
    """Why a check's program was never drawn, in the words of what happened to it: a file
    refused before anything was compiled is no compile error, and a missing file is missing."""
    own = [v for v in verdicts if program is None or v.program in (None, program)] or list(verdicts)
    kinds = {v.id for v in own}
    built = {VerdictKind.COMPILE_ERROR, VerdictKind.LINK_ERROR}
    files = [v for v in own if v.id.phase is Phase.FILES]
    if files and not kinds & built:
        missing = [v.file for v in files if v.id == VerdictKind.MISSING_FILE and v.file]
        if len(missing) == len(files):
            nor = N_(" and no ")  # (outside the call: Babel finds no template two calls deep)
            return say("not graded: the submission has no {files}", files=joined(list(dict.fromkeys(missing)), nor))
        names = ", ".join(dict.fromkeys(v.file for v in files if v.file)) or say("a file")
        return say("not graded: {names} was refused before compiling ({kind}); nothing was compiled", names=names,
                   kind=say(files[0].id.title))
    if VerdictKind.INTERFACE_MISMATCH in kinds and not kinds & built:
        return say("not graded: the shaders do not match the lab's interface")
    grader = [v for v in own if v.id == VerdictKind.GRADER_FAILED]
    if grader and not kinds & built:
        if all(v.stage for v in grader):  # a compiler's refusal of a valid GLSL version (gl/program.py)
            return say("not graded: the renderer grading here cannot compile this version of GLSL (its limit, not "
                       "your shader's)")
        return say("not graded: the grader failed (not a mistake of yours)")
    return say("not graded: the shaders did not compile") if own else say("not graded")
