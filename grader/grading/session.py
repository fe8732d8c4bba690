"""Grading one submission of a lab: compile, render per check, compare, diagnose.

``GradingSession`` holds one GL context and everything that stays the same
between submissions (reference and mutant programs, scene renders, masks),
so a worker grading a class pays for them once.  It runs untrusted shaders:
call it inside a time-limited child process (see sandbox.py), never in a
process that must survive a driver crash.
"""
from __future__ import annotations

import hashlib
import time
import warnings
from dataclasses import replace
from pathlib import Path
from typing import Callable, Optional

import numpy as np

from .. import __version__
from ..compare.metrics import Comparison, compare_images
from ..diagnose.catalogue import load_catalogue
from ..diagnose.match import rank_mutants
from ..diagnose.interface_report import interface_report
from ..gl.binding import default_profile
from ..gl.context import create_context, renderer_info
from ..gl.program import ProgramBuildError, build_program
from ..gl.render import RenderedImage
from ..io.glsl_declarations import read_declarations
from ..io.scenes import SceneWarning, load_scene_by_name
from ..io.shaders import reference_sources, reference_texts, student_sources
from ..model.errors import SubmissionError
from ..model.interface import InterfaceProfile, fit_scene, prepare_sources, translate_names, transform_hint
from ..model.lab import CheckSpec, LabSpec
from ..model.result import CheckResult, SubmissionResult, Verdict
from ..model.terms import isolate_term
from ..model.variation import vary_scene
from .artifacts import HEATMAP_MAX, write_check_images
from .scene_state import SceneState, likely_nan_cause
from .wording import GEOMETRY_HINT, NAN_HINT, check_message

OnCheck = Callable[[CheckResult], None]

# Grading renders every scene at this width (height follows the scene's
# aspect ratio); None keeps each scene's own size.  Chosen with `glgrade
# bench`: see docs/benchmarks.md.
DEFAULT_RESOLUTION: Optional[int] = 128


def file_hashes(folder: Path, names) -> dict[str, str]:
    out = {}
    for name in names:
        path = Path(folder) / name
        if path.is_file():
            out[name] = hashlib.sha256(path.read_bytes()).hexdigest()
    return out


def at_resolution(scene, width: Optional[int]):
    """The scene rendered ``width`` pixels wide, its aspect ratio kept."""
    if not width or width == scene.width:
        return scene
    return scene.with_size(int(width), max(1, round(width * scene.height / scene.width)))


class GradingSession:
    def __init__(self, ctx=None, resolution: Optional[int] = DEFAULT_RESOLUTION):
        self._owns_context = ctx is None  # only a context of our own may be swapped (use_compat_context)
        self.ctx = ctx or create_context()
        self.resolution = resolution
        self.renderer = str(renderer_info(self.ctx))
        self._texts = reference_texts()
        self.catalogue = load_catalogue()
        self._programs: dict[tuple, object] = {}
        self._scenes: dict[tuple, SceneState] = {}

    # -- warm state ----------------------------------------------------------
    def reference_program(self, name: str):
        key = ("reference", name)
        if key not in self._programs:
            vs, fs = reference_sources(name, texts=self._texts)
            self._programs[key] = build_program(self.ctx, vs, fs, program=name)
        return self._programs[key]

    def mutant_program(self, mutant_id: str, program: str):
        key = ("mutant", mutant_id, program)
        if key not in self._programs:
            vs, fs = self.catalogue[mutant_id].sources(program, texts=self._texts)
            self._programs[key] = build_program(self.ctx, vs, fs, program=f"{mutant_id}/{program}")
        return self._programs[key]

    def load_scene(self, name: str, vary=(), seed: Optional[int] = None):
        with warnings.catch_warnings():
            # A scene's "OpenGL leaves this undefined" warnings are for the teacher
            # who writes it (glgrade scenes shows them), not for every student run.
            warnings.simplefilter("ignore", SceneWarning)
            scene = at_resolution(load_scene_by_name(name), self.resolution)
        if vary:
            scene = vary_scene(scene, vary, seed or 0)
        return scene

    def scene_state(self, name: str, vary=(), seed: Optional[int] = None, lighting=None) -> SceneState:
        """The warm state of a scene; ``lighting`` replaces the scene's (a profile's assumptions)."""
        key = (name, tuple(vary), seed if vary else None, lighting)
        if key not in self._scenes:
            scene = self.load_scene(name, vary, seed)
            if lighting is not None:
                scene = replace(scene, lighting=lighting)
            self._scenes[key] = SceneState.create(self.ctx, scene)
        return self._scenes[key]

    def use_compat_context(self) -> None:
        """Move to a compatibility-profile context (gl-compat's built-in state) and stay there.

        Everything warm belongs to the old context and is dropped; the
        references draw the same in either profile.  Only in a process with no
        other GL context (a worker): see gl/compat.py.
        """
        if getattr(self.ctx, "compat", None) is not None:
            return
        if not self._owns_context:
            from ..model.errors import GraderError

            raise GraderError("this interface reads OpenGL's built-in state and needs a compatibility-profile "
                              "context; the session was given a core one (grade in a worker, or pass "
                              "gl.compat.create_compat_context())")
        from ..gl.compat import create_compat_context

        self.close()
        self.ctx.release()
        self.ctx = create_compat_context()
        self.renderer = str(renderer_info(self.ctx))

    def reference_render(self, state: SceneState, program: str, term: str) -> RenderedImage:
        key = (program, term)
        if key not in state.references:
            state.references[key] = state.renderer.render(self.reference_program(program), materials=state.materials(term))
        return state.references[key]

    def mutant_render(self, state: SceneState, mutant_id: str, program: str, term: str) -> RenderedImage:
        key = (mutant_id, program, term)
        if key not in state.mutants:
            prog = self.mutant_program(mutant_id, program)
            state.mutants[key] = state.renderer.render(prog, materials=state.materials(term))
        return state.mutants[key]

    def close(self) -> None:
        for state in self._scenes.values():
            state.release()
        for prog in self._programs.values():
            prog.release()
        self._scenes.clear()
        self._programs.clear()

    # -- grading -------------------------------------------------------------
    def grade(
        self,
        lab: LabSpec,
        folder: Path,
        *,
        include_hidden: bool = False,
        seed: Optional[int] = None,
        artifacts: Optional[Path] = None,
        diagnose: bool = True,
        on_check: Optional[OnCheck] = None,
    ) -> SubmissionResult:
        """Grade ``folder`` against ``lab``; ``on_check`` sees each check as it finishes."""
        t_start = time.perf_counter()
        folder = Path(folder)
        checks = lab.checks if include_hidden else lab.visible_checks()
        result = SubmissionResult(
            lab=lab.id, passed=False, score=0.0, max_score=sum(c.points for c in checks),
            renderer=self.renderer, grader_version=__version__, seed=seed,
            files=file_hashes(folder, lab.files),
        )
        if not include_hidden and len(checks) < len(lab.checks):
            result.skipped.append(f"{len(lab.checks) - len(checks)} hidden check(s) are graded by the teacher only")
        profile = lab.interface or default_profile()
        if lab.kind == "colour":
            from ..colour.grade import grade_colour_checks

            check_results, verdicts = grade_colour_checks(self.ctx, lab, folder, checks, artifacts=artifacts, diagnose=diagnose)
            result.errors.extend(verdicts)
            for c in check_results:
                result.checks.append(c)
                if on_check:
                    on_check(c)
            return _finish(result, t_start)

        if profile.builtin_state:
            self.use_compat_context()
            result.renderer = self.renderer
        if not profile.is_default:
            result.skipped.append(f"interface: {profile.name} ({profile.source or 'built-in'})")
        programs, verdicts, reports, t_compile = self._compile_student(lab, folder, profile)
        result.errors.extend(verdicts)
        result.timings["compile"] = t_compile
        student_renders: dict[tuple, tuple[str, RenderedImage]] = {}
        adapted: dict[str, list[str]] = {}
        for check in checks:
            fit = self._fit(profile, check, seed)
            if fit.skip:
                # Not graded and not counted: the course's interface cannot carry this scene.
                result.max_score -= check.points
                result.skipped.append(f"{check.id}: skipped: {fit.skip}")
                continue
            if check.program not in programs:
                c = _not_run(check, "not graded: the shaders did not compile" if verdicts else "not graded")
            else:
                c = self._grade_check(lab, check, programs[check.program], student_renders, profile=profile,
                                      lighting=fit.scene.lighting if fit.notes else None,
                                      seed=seed, artifacts=artifacts, diagnose=diagnose, result=result)
                for note in fit.notes:
                    adapted.setdefault(note, []).append(check.id)
            result.checks.append(c)
            if on_check:
                on_check(c)
        result.skipped.extend(f"{note} (in {', '.join(ids)})" for note, ids in adapted.items())
        _add_interface_findings(result, reports)
        return _finish(result, t_start)

    def _fit(self, profile: InterfaceProfile, check: CheckSpec, seed):
        if profile.is_default:
            from ..model.interface import SceneFit

            return SceneFit(None)
        scene = self.load_scene(check.scene, check.vary, seed)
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
                program = programs[spec.name] = build_program(self.ctx, vs, fs, program=spec.name)
            except ProgramBuildError as exc:
                verdicts.extend(exc.verdicts)
            declared = read_declarations(vs.text, vs.file, "vertex").merged(
                read_declarations(fs.text, fs.file, "fragment"))
            active = set(program) if program is not None else None
            reports[spec.name] = interface_report(profile, spec.name, declared, active)
        return programs, verdicts, reports, time.perf_counter() - t0

    def _grade_check(self, lab, check: CheckSpec, student_prog, student_renders, *, seed, artifacts, diagnose, result,
                     profile: Optional[InterfaceProfile] = None, lighting=None) -> CheckResult:
        t0 = time.perf_counter()
        spec = lab.program(check.program)
        state = self.scene_state(check.scene, check.vary, seed, lighting)
        reference = self.reference_render(state, spec.reference, check.term)
        masks = state.mask(spec.reference, check.term)
        materials = state.materials(check.term)
        # Two checks with the same program, scene and uniforms need one render: the
        # key is what the GPU would see, not the check's name.
        key = (check.program, id(state), tuple(materials))
        if key in student_renders:
            result.skipped.append(f"{check.id}: reused the render of {student_renders[key][0]} "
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
        diagnoses, closest = [], None
        hint = GEOMETRY_HINT if profile is None or profile.is_default else transform_hint(profile)
        if not cmp.passed and cmp.verdict == "lighting" and diagnose:
            diagnoses, closest = self._diagnose(lab, check, spec.reference, state, student, reference, masks)
        elif not cmp.passed and cmp.verdict != "lighting":  # --no-diagnose: a lighting failure is no verdict
            if cmp.verdict == "nan-output":
                cmp.metrics["nonfinite_cause"] = likely_nan_cause(state, cmp.bad)
            _add_verdict(result, "geometry-mismatch" if cmp.verdict == "geometry" else "nan-output",
                         check, cmp, hint)
        metrics = {k: (float(v) if isinstance(v, (float, np.floating)) else v) for k, v in cmp.metrics.items()}
        metrics["render_s"] = student.timings.get("student_s", 0.0)
        metrics["heatmap_max"] = HEATMAP_MAX
        c = CheckResult(
            id=check.id, title=check.title, passed=cmp.passed,
            score=check.points if cmp.passed else 0.0, max_score=check.points,
            message=check_message(cmp, check, diagnoses, hint), metrics=metrics,
            diagnoses=diagnoses, hidden=check.hidden, scene=check.scene, term=check.term,
        )
        if artifacts is not None:
            c.images = write_check_images(Path(artifacts), check, student, reference, cmp, masks, closest)
        c.time_s = time.perf_counter() - t0
        return c

    def _diagnose(self, lab, check, program, state, student, reference, masks):
        ids = check.mutants or lab.mutants
        ids = [m for m in ids if m in self.catalogue and self.catalogue[m].applies_to(program)]
        profile = lab.interface or default_profile()
        # A mistake is named in the words of the student's interface; one that speaks of a
        # quantity this interface lacks is not a mistake this student can make.
        messages = {m: translate_names(self.catalogue[m].message, default_profile(), profile) for m in ids}
        ids = [m for m in ids if messages[m] is not None]
        images = {m: self.mutant_render(state, m, program, check.term).colour for m in ids}
        compare_mask = masks.interior & student.coverage
        found = rank_mutants(student.colour, reference.colour, images, messages, compare_mask)
        closest = (found[0].id, images[found[0].id]) if found else None
        return found, closest


_VERDICT_TEXT = {
    "geometry-mismatch": "The drawn shape differs from the reference (coverage), so lighting was not compared",
    "nan-output": "The shader writes NaN or Inf",
}


def _add_verdict(result: SubmissionResult, vid: str, check: CheckSpec, cmp: Comparison,
                 geometry_hint: str = GEOMETRY_HINT) -> None:
    """One verdict per kind for the whole submission, naming every check and scene it hit."""
    where = f"{check.id} (scene {check.scene}"
    if vid == "nan-output":
        m = cmp.metrics
        where += f", {m['nonfinite_pixels']} pixels, the first at x={m['nonfinite_at'][0]} y={m['nonfinite_at'][1]}"
        where += f"; likely cause: {m['nonfinite_cause']}"
    where += ")"
    for v in result.errors:
        if v.id == vid:
            v.message += f", {where}"
            return
    hint = geometry_hint if vid == "geometry-mismatch" else NAN_HINT
    result.errors.append(Verdict(vid, f"{_VERDICT_TEXT[vid]}; {hint}. Seen in: {where}", program=check.program))


def _add_interface_findings(result: SubmissionResult, reports) -> None:
    """The interface facts that can explain a failure, as the first finding (only when something failed)."""
    if all(c.passed for c in result.checks) and result.checks:
        return
    findings = []
    for program, report in reports.items():
        problems = report.problems
        if report.profile == "glgrade":
            # glgrade's own interface keeps its findings; only a wrong type is new to say (such a
            # uniform is left unset where writing it used to fail the grader).
            problems = tuple(r for r in problems if r.status == "wrong-type")
        if problems:
            facts = "; ".join(r.sentence(report.profile) for r in problems)
            findings.append(Verdict("interface-mismatch",
                                    f"The program does not match interface {report.profile!r}: {facts}",
                                    program=program))
    result.errors[:0] = findings


def _not_run(check: CheckSpec, message: str) -> CheckResult:
    return CheckResult(id=check.id, title=check.title, passed=False, score=0.0, max_score=check.points,
                       message=message, hidden=check.hidden, scene=check.scene, term=check.term)


def _finish(result: SubmissionResult, t_start: float) -> SubmissionResult:
    result.score = float(sum(c.score for c in result.checks))
    result.passed = bool(result.checks) and all(c.passed for c in result.checks) and not result.errors
    result.time_s = time.perf_counter() - t_start
    if result.checks and all(c.passed for c in result.checks):
        result.skipped.append("diagnosis: not needed, every check passed")
    return result
