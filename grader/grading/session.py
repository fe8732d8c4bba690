"""Grading one submission of a lab: compile, render per check, compare, diagnose.

``GradingSession`` holds one GL context and everything that stays the same
between submissions (reference and mutant programs, scene renders, masks),
so a worker grading a class pays for them once.  It runs untrusted shaders:
call it inside a time-limited child process (see sandbox.py), never in a
process that must survive a driver crash.
"""
from __future__ import annotations

import hashlib
import re
import time
import warnings
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Optional

import numpy as np

from .. import __version__
from ..compare.metrics import ALPHA, Comparison, compare_images
from ..diagnose.alpha import AlphaSample, alpha_finding
from ..diagnose.catalogue import UNPROVIDED_UNIFORM_MUTANTS, load_catalogue
from ..diagnose.interface import fragment_outputs, unread_outputs_like, unwritten_inputs, unwritten_outputs
from ..diagnose.match import rank_mutants
from ..diagnose.picture import picture_findings
from ..gl.context import create_context, renderer_info
from ..gl.program import ProgramBuildError, build_program
from ..gl.render import LIGHT_FIELDS, MATERIAL_FIELDS, RenderedImage
from ..io.scenes import SceneWarning, load_scene_by_name
from ..io.shaders import reference_sources, reference_texts, student_sources
from ..model.errors import SubmissionError
from ..model.findings import Finding, explains_picture, in_report_order
from ..model.lab import CheckSpec, LabSpec
from ..model.result import CheckResult, SubmissionResult, Verdict
from ..model.variation import vary_scene
from .artifacts import HEATMAP_MAX, write_check_images
from .scene_state import SceneState, describe_places, likely_nan_cause
from .wording import FEW_PIXELS, GEOMETRY_HINT, NAN_HINT, TERM_NAMES, check_message, difference_sentence, percent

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

    def scene_state(self, name: str, vary=(), seed: Optional[int] = None) -> SceneState:
        key = (name, tuple(vary), seed if vary else None)
        if key not in self._scenes:
            with warnings.catch_warnings():
                # A scene's "OpenGL leaves this undefined" warnings are for the teacher
                # who writes it (glgrade scenes shows them), not for every student run.
                warnings.simplefilter("ignore", SceneWarning)
                scene = at_resolution(load_scene_by_name(name), self.resolution)
            if vary:
                scene = vary_scene(scene, vary, seed or 0)
            self._scenes[key] = SceneState.create(self.ctx, scene)
        return self._scenes[key]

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
        alpha_points = lab.alpha_points if lab.kind == "lighting" else 0.0
        result = SubmissionResult(
            lab=lab.id, passed=False, score=0.0, max_score=sum(c.points for c in checks) + alpha_points,
            renderer=self.renderer, grader_version=__version__, seed=seed,
            files=file_hashes(folder, lab.files),
        )
        if not include_hidden and len(checks) < len(lab.checks):
            result.skipped.append(f"{len(lab.checks) - len(checks)} hidden check(s) are graded by the teacher only")
        if lab.kind == "colour":
            from ..colour.grade import grade_colour_checks

            check_results, verdicts = grade_colour_checks(self.ctx, lab, folder, checks, artifacts=artifacts, diagnose=diagnose)
            result.errors.extend(verdicts)
            for c in check_results:
                result.checks.append(c)
                if on_check:
                    on_check(c)
            return _finish(result, t_start)

        programs, verdicts, t_compile, interfaces = self._compile_student(lab, folder)
        result.errors.extend(verdicts)
        result.timings["compile"] = t_compile
        # Inputs the vertex shader never writes: said once for the submission, and first
        # on every failing check of that program.
        for interface in interfaces.values():
            result.findings.extend(interface.findings)
        student_renders: dict[tuple, tuple[str, RenderedImage]] = {}
        alpha_samples: list[AlphaSample] = []
        for check in checks:
            if check.program not in programs:
                c = _not_run(check, "not graded: the shaders did not compile" if verdicts else "not graded")
            else:
                c, sample = self._grade_check(lab, check, programs[check.program], student_renders,
                                              seed=seed, artifacts=artifacts, diagnose=diagnose, result=result,
                                              inputs=interfaces[check.program].findings)
                if sample is not None:
                    alpha_samples.append(sample)
            result.checks.append(c)
            if on_check:
                on_check(c)
        alpha = _judge_alpha(lab, alpha_samples, {n: i.output for n, i in interfaces.items()})
        if isinstance(alpha, CheckResult):
            result.checks.append(alpha)
            if on_check:
                on_check(alpha)
        elif alpha is not None:
            result.findings.append(alpha)
        return _finish(result, t_start)

    def _compile_student(self, lab: LabSpec, folder: Path):
        programs, verdicts, interfaces = {}, [], {}
        t0 = time.perf_counter()
        for spec in lab.programs:
            try:
                vs, fs = student_sources(folder, spec.vertex, spec.fragment)
            except SubmissionError as exc:
                verdicts.append(Verdict("missing-file", str(exc), program=spec.name))
                continue
            try:
                programs[spec.name] = build_program(self.ctx, vs, fs, program=spec.name)
            except ProgramBuildError as exc:
                verdicts.extend(exc.verdicts)
                continue
            interfaces[spec.name] = StageInterfaces.read(vs, fs, programs[spec.name], lab)
        return programs, verdicts, time.perf_counter() - t0, interfaces

    def _grade_check(self, lab, check: CheckSpec, student_prog, student_renders, *, seed, artifacts, diagnose,
                     result, inputs=()) -> tuple[CheckResult, Optional[AlphaSample]]:
        t0 = time.perf_counter()
        spec = lab.program(check.program)
        state = self.scene_state(check.scene, check.vary, seed)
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
            image = state.renderer.render(student_prog, materials=materials, provide_nmatrix=lab.provides_nmatrix)
            student_renders[key] = (check.id, image)
            # The student's own draw and readback, without the warm-up (scene, reference, masks).
            image.timings["student_s"] = time.perf_counter() - t_draw
        student = student_renders[key][1]
        # R, G, B decide the check; the alpha is measured here and judged once per submission.
        cmp = compare_images(student.colour, student.coverage, reference.colour, masks, check.tolerance)
        compared = masks.coverage & student.coverage & ~masks.dont_care
        alpha = None
        if cmp.verdict in ("pass", "lighting"):
            a = _compare_alpha(student, reference, masks, compared, check.tolerance)
            alpha = AlphaSample.measure(check.id, check.program, check.scene, check.hidden, a, student.colour[..., 3],
                                        reference.colour[..., 3], compared)
        findings, places = [], None
        if not cmp.passed:
            findings, places = self._findings(check, spec.reference, state, student, reference, masks, cmp, compared)
            findings = list(in_report_order(list(inputs) + findings))
        diagnoses, closest = [], None
        evidenced = tuple(f.evidence["mutant"] for f in findings
                          if f.kind == "unprovided-uniform" and f.evidence.get("mutant"))
        if not cmp.passed and cmp.verdict == "lighting" and diagnose and evidenced:
            diagnoses, closest = self._diagnose(lab, check, spec.reference, state, student, reference, masks,
                                                cmp.severity, cmp.metrics.get("mean_error"), only=evidenced)
        elif not cmp.passed and cmp.verdict == "lighting" and diagnose and not explains_picture(findings):
            diagnoses, closest = self._diagnose(lab, check, spec.reference, state, student, reference, masks,
                                                cmp.severity, cmp.metrics.get("mean_error"))
        elif not cmp.passed and cmp.verdict != "lighting":
            if cmp.verdict == "nan-output":
                unwritten = [f for f in inputs if f.kind in ("unwritten-output", "unwritten-input")]
                cmp.metrics["nonfinite_cause"] = (
                    _short_cause(unwritten[0]) if unwritten else likely_nan_cause(state, cmp.bad))
            _add_verdict(result, "geometry-mismatch" if cmp.verdict == "geometry" else "nan-output",
                         check, cmp)
        metrics = {k: (float(v) if isinstance(v, (float, np.floating)) else v) for k, v in cmp.metrics.items()}
        metrics["render_s"] = student.timings.get("student_s", 0.0)
        metrics["heatmap_max"] = HEATMAP_MAX
        alpha_differs = alpha is not None and not alpha.passed
        if alpha_differs:
            metrics["alpha_max_error"] = alpha.max_error
        c = CheckResult(
            id=check.id, title=check.title, passed=cmp.passed,
            score=check.points if cmp.passed else 0.0, max_score=check.points,
            message=check_message(cmp, check, diagnoses, tuple(findings), places, alpha_differs),
            metrics=metrics, diagnoses=diagnoses, hidden=check.hidden, scene=check.scene, term=check.term,
            findings=findings,
        )
        if artifacts is not None:
            c.images = write_check_images(Path(artifacts), check, student, reference, cmp, masks, closest,
                                          marked=places, show_alpha=alpha_differs)
        c.time_s = time.perf_counter() - t0
        return c, alpha

    def _findings(self, check, program, state, student, reference, masks, cmp, compared):
        """The image-level findings of a failing check, and the places of a few failing pixels."""
        what = TERM_NAMES.get(check.term, check.term)
        m = cmp.metrics
        if cmp.verdict == "geometry":
            found = [Finding("geometry", f"The shape drawn differs from the reference on "
                                         f"{percent(m['coverage_mismatch'])} of its pixels; {GEOMETRY_HINT}.",
                             {"coverage_mismatch": m["coverage_mismatch"]})]
            if not student.coverage.any():
                found.insert(0, Finding("empty", "Nothing was drawn: every pixel is background.",
                                        {"reference_pixels": int(masks.coverage.sum())}))
            return found, None
        if cmp.verdict == "nan-output":
            return [Finding("nan-output", f"Your shader writes NaN or Inf on {m['nonfinite_pixels']} pixels of "
                                          f"scene {check.scene}.",
                            {"pixels": m["nonfinite_pixels"], "first": m.get("nonfinite_at")})], None
        found = picture_findings(student.colour[..., :3], reference.colour[..., :3], compared, check.tolerance, what)
        n_bad = int(m.get("bad_pixels", 0))
        if not 0 < n_bad <= FEW_PIXELS:
            return found, None  # many pixels (the picture says where), or failed on the mean alone
        places = describe_places(state, program, check.term, cmp.bad, masks.band)
        found.append(Finding("few-pixels", difference_sentence(cmp, what, check.tolerance, places),
                             {"pixels": places, "max_error": m["max_error"]}))
        return found, places

    def _diagnose(self, lab, check, program, state, student, reference, masks, reference_severity,
                  reference_distance=None, only=()):
        ids = only or check.mutants or lab.mutants
        ids = [m for m in ids if m in self.catalogue and self.catalogue[m].applies_to(program)]
        images = {m: self.mutant_render(state, m, program, check.term).colour for m in ids}
        messages = {m: self.catalogue[m].message for m in ids}
        found = rank_mutants(student.colour, student.coverage, reference.colour, images, messages, masks,
                             check.tolerance, reference_severity, reference_distance)
        closest = (found[0].id, images[found[0].id]) if found else None
        return found, closest


@dataclass(frozen=True)
class StageInterfaces:
    """What a student's two stages declare: the inputs never written, the fragment output."""

    findings: tuple[Finding, ...]
    output: Optional[tuple[str, str]]  # (name, type) of the one fragment output, if there is one

    @classmethod
    def read(cls, vs, fs, program=None, lab: Optional[LabSpec] = None) -> "StageInterfaces":
        found = []
        unbound = _unbound_uniforms(program, lab) if program is not None and lab is not None else []
        if unbound:
            listed = _names(unbound)
            one = len(unbound) == 1
            found.append(Finding(
                "unprovided-uniform",
                f"Your shader reads the uniform{'' if one else 's'} {listed}, which {'is' if one else 'are'} not part "
                f"of the shader interface: the grader never sets {'it' if one else 'them'}, so {'it stays' if one else 'they stay'} "
                f"zero (black for a colour). Use the interface's names (lights[i].diffuse, material.diffuse, "
                f"globalAmbient, ...; see the lab's README).",
                {"uniforms": unbound}))
        if program is not None and lab is not None and not lab.provides_nmatrix and program.get("Nmatrix", None) is not None:
            # The linked program's active uniforms: it really reads Nmatrix (not just declares it).
            found.append(Finding(
                "unprovided-uniform",
                f"Your shader reads the uniform `Nmatrix`, which the {lab.id} lab does not provide: it stays zero, "
                f"so every normal multiplied by it is zero. Derive the normal matrix in the shader, "
                f"transpose(inverse(mat3(VMmatrix))).",
                {"uniform": "Nmatrix", "mutant": UNPROVIDED_UNIFORM_MUTANTS["Nmatrix"]}))
        for var in unwritten_outputs(fs.text):
            found.append(Finding(
                "unwritten-output",
                f"{fs.file} never writes its output `{var['name']}` (it is declared, never assigned; a line "
                f"commented out?), so every pixel's colour is undefined (black, garbage or NaN): assign `{var['name']}` at the end of main().",
                {"output": var["name"], "fragment": fs.file}))
        for var in unwritten_inputs(vs.text, fs.text):
            name = var["name"]
            if var["declared_in_vertex"]:
                how = f"{vs.file} declares `out {var['type']} {name}` but never assigns it"
            else:
                how = f"{fs.file} reads it, but {vs.file} has no output of that name"
                alike = unread_outputs_like(vs.text, fs.text, name)
                if alike:
                    how += f" (it writes {', '.join(f'`{a}`' for a in alike)}: renamed?)"
            found.append(Finding(
                "unwritten-input",
                f"`{name}` is never written by the vertex shader: {how}. The driver links the two stages "
                f"anyway and the input's value is undefined (it reads as zero or garbage), so everything "
                f"computed from it is wrong; write `{name}` in {vs.file} under the same name.",
                {"input": name, "type": var["type"], "fragment": fs.file, "vertex": vs.file,
                 "declared_in_vertex": var["declared_in_vertex"]}))
        outputs = fragment_outputs(fs.text)
        output = (outputs[0].name, outputs[0].type) if len(outputs) == 1 else None
        return cls(tuple(found), output)


_INTERFACE_UNIFORM = re.compile(
    r"^(?:lights\[\d+\]\.(?:" + "|".join(g for g, _ in LIGHT_FIELDS) + r")|material\.(?:" + "|".join(MATERIAL_FIELDS)
    + r")|numLights|globalAmbient|localViewer|VMmatrix|Pmatrix|Nmatrix)$")


def _unbound_uniforms(program, lab: LabSpec) -> list[str]:
    """Active uniforms of the student's program that the grader never binds (they stay zero).

    Nmatrix in a lab that leaves it out has its own finding and mistake; samplers and
    the like are not the interface's either and are reported too.
    """
    import moderngl

    names = []
    for name in program:
        member = program[name]
        if isinstance(member, moderngl.Uniform) and not _INTERFACE_UNIFORM.match(name):
            names.append(name)
    return names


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


def _short_cause(finding: Finding) -> str:
    """An unwritten output or input as the cause of undefined (NaN) pixels."""
    ev = finding.evidence
    if finding.kind == "unwritten-output":
        return f"{ev['fragment']} never writes its output `{ev['output']}`, so its value is undefined"
    return f"the input `{ev['input']}` is never written by {ev['vertex']}, so its value is undefined"


ALPHA_CHECK_ID = "alpha"


def _judge_alpha(lab: LabSpec, samples: list[AlphaSample], outputs: dict):
    """The alpha, once per submission: a check of its own when the lab gives it points,
    else a finding (None when it is right or nothing measured it)."""
    finding = alpha_finding(samples, outputs)
    if lab.alpha_points <= 0.0 or not samples:
        return finding
    passed = finding is None
    message = "The output alpha is the material's diffuse alpha on every check." if passed else finding.message
    return CheckResult(id=ALPHA_CHECK_ID, title="Output alpha is material.diffuse.a", passed=passed,
                       score=lab.alpha_points if passed else 0.0, max_score=lab.alpha_points, message=message,
                       metrics={},
                       term="alpha", findings=[] if passed else [finding])


_VERDICT_TEXT = {
    "geometry-mismatch": "The drawn shape differs from the reference (coverage), so lighting was not compared",
    "nan-output": "The shader writes NaN or Inf",
}


def _add_verdict(result: SubmissionResult, vid: str, check: CheckSpec, cmp: Comparison) -> None:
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
    hint = GEOMETRY_HINT if vid == "geometry-mismatch" else NAN_HINT
    result.errors.append(Verdict(vid, f"{_VERDICT_TEXT[vid]}; {hint}. Seen in: {where}", program=check.program))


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
