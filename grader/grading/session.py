"""Grading one submission of a lab, in this process.

``GradingSession`` holds one GL context and everything that stays the same
between submissions (reference and mutant programs, scene renders, masks),
so a worker grading a class pays for them once.  ``grade`` hands the checks
to the grader of the lab's kind (its LabKind's ``grader``, io/lab_kinds.py) and
builds the SubmissionResult once from what it found.  It runs untrusted shaders:
call it inside a time-limited child process (see sandbox.py), never in a
process that must survive a driver crash.
"""
from __future__ import annotations

import hashlib
import time
import warnings
from dataclasses import replace
from functools import cached_property
from pathlib import Path
from typing import Callable, Optional

import numpy as np

from .. import __version__
from ..diagnose.catalogue import load_catalogue
from ..gl.context import create_context, renderer_info
from ..gl.program import build_program
from ..gl.render import RenderedImage
from ..io.scenes import SceneWarning, load_scene_by_name
from ..io.shaders import reference_sources, reference_texts
from ..model.message import say
from ..model.request import GradingRequest
from ..model.result import SubmissionResult
from ..model.variation import vary_scene
from ..io.lab_kinds import KINDS
from .lab_grader import LabGrader, OnCheck
# Imported with the session, not at the first lighting submission: a worker pays for it
# before it says it is ready (the colour grader's modules are imported when first used).
from . import lighting  # noqa: F401
from . import warm_cache
from .scene_state import SceneState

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


def drawing_order(items: list, slot: int, count: int) -> list:
    """``items`` as worker ``slot`` of ``count`` draws them: its own share first (every count-th,
    from its slot on), then the others' from the last back, so that a worker that is early meets
    the late ones half way instead of drawing what they are about to."""
    own = items[slot::count]
    rest = [x for i, x in enumerate(items) if i % count != slot]
    return own + rest[::-1]


class GradingSession:
    def __init__(self, ctx=None, resolution: Optional[int] = DEFAULT_RESOLUTION, disk_cache: bool = True,
                 repair_budget: Optional[float] = None, worker_slot: tuple[int, int] = (0, 1)):
        """``disk_cache``: keep the scenes' warm state (probe, reference and mutant renders, masks)
        in the private disk cache for the next process (warm_cache.py); ``repair_budget``: the
        seconds of repair search a ``grade`` that names none gets (None: the check command's)."""
        self.repair_budget = repair_budget
        self._owns_context = ctx is None  # only a context of our own may be swapped (use_compat_context)
        self.ctx = ctx or create_context()
        self.resolution = resolution
        self.disk_cache = disk_cache
        self.renderer = str(renderer_info(self.ctx))
        self._texts = reference_texts()
        self._programs: dict[tuple, object] = {}
        self._student_programs: list = []  # the submission being graded's, released after it
        self._scenes: dict[tuple, SceneState] = {}
        self._graders: dict[str, LabGrader] = {}
        self.worker_slot = worker_slot  # (k, n): the k-th of n workers grading at once (mutant_renders)

    # -- warm state ----------------------------------------------------------
    @cached_property
    def catalogue(self):
        """The mistake catalogue, read when a diagnosis or a mistake's render first needs it:
        a passing submission in a fresh worker never does."""
        return load_catalogue()

    def reference_program(self, name: str):
        key = ("reference", name)
        if key not in self._programs:
            vs, fs = reference_sources(name, texts=self._texts)
            self._programs[key] = build_program(self.ctx, vs, fs, program=name)
        return self._programs[key]

    def reference_sources(self, name: str):
        """The reference program's (vertex, fragment) ShaderSources, as reference_program compiles them."""
        return reference_sources(name, texts=self._texts)

    def mutant_program(self, mutant_id: str, program: str):
        key = ("mutant", mutant_id, program)
        if key not in self._programs:
            vs, fs = self.catalogue[mutant_id].sources(program, texts=self._texts)
            self._programs[key] = build_program(self.ctx, vs, fs, program=f"{mutant_id}/{program}")
        return self._programs[key]

    def student_program(self, vs, fs, name: str):
        """A program of the submission being graded: released, with the vertex arrays its draws
        built, when grade() returns (a worker grading a class kept every student's, about
        1.6 MiB each, until its address-space limit)."""
        program = build_program(self.ctx, vs, fs, program=name)
        self._student_programs.append(program)
        return program

    def _release_student_programs(self) -> None:
        for program in self._student_programs:
            for state in self._scenes.values():
                state.renderer.forget(program)
            program.release()
        self._student_programs.clear()

    def load_scene(self, name: str, vary=(), seed: Optional[int] = None):
        """A scene as grading draws it: at the session's resolution, varied from the seed."""
        with warnings.catch_warnings():
            # A scene's "OpenGL leaves this undefined" warnings are for the teacher
            # who writes it (glgrade scenes shows them), not for every student run.
            warnings.simplefilter("ignore", SceneWarning)
            scene = at_resolution(load_scene_by_name(name), self.resolution)
        if vary:
            scene = vary_scene(scene, vary, seed or 0)
        return scene

    def scene_state(self, name: str, vary=(), seed: Optional[int] = None, lighting=None) -> SceneState:
        """The warm state of a scene; ``lighting`` replaces the scene's (an interface profile's assumptions)."""
        key = (name, tuple(vary), seed if vary else None) + ((lighting,) if lighting is not None else ())
        if key not in self._scenes:
            scene = self.load_scene(name, vary, seed)
            if lighting is not None:
                scene = replace(scene, lighting=lighting)
            cache_key = warm_cache.scene_key(scene, self.renderer) if self.disk_cache else None
            self._scenes[key] = SceneState.create(self.ctx, scene, key, cache_key)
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

    def _cached_render(self, state: SceneState, program: str, term: str, mutant_id: Optional[str] = None,
                       lighting=None, materials: Optional[list] = None) -> RenderedImage:
        """The reference's render of ``program`` (a catalogue mutant's, given ``mutant_id``) from the
        disk cache (warm_cache.py), else drawn.  ``lighting`` and ``materials`` replace the scene's
        and the term's: a diagnosis probe's (diagnose/probing.py)."""
        if mutant_id is None:
            what, sources = "reference", reference_sources(program, texts=self._texts)
            build = lambda: self.reference_program(program)  # noqa: E731
        else:
            what, sources = f"mutant:{mutant_id}", self.catalogue[mutant_id].sources(program, texts=self._texts)
            build = lambda: self.mutant_program(mutant_id, program)  # noqa: E731
        if lighting is not None or materials is not None:
            # A probe's inputs are part of the key: frozen dataclasses of floats, whose repr is exact.
            what = f"{what}|probe|{lighting!r}|{materials!r}"
        rkey = warm_cache.render_key(state.cache_key, what, program, term, sources)
        image = warm_cache.load_render(rkey, state.scene)
        if image is None:
            image = state.renderer.render(build(), lighting=lighting, materials=materials or state.materials(term))
            warm_cache.store_render(rkey, image)
        return image

    def reference_render(self, state: SceneState, program: str, term: str) -> RenderedImage:
        key = (program, term)
        if key not in state.references:
            state.references[key] = self._cached_render(state, program, term)
        return state.references[key]

    def mutant_render(self, state: SceneState, mutant_id: str, program: str, term: str) -> RenderedImage:
        key = (mutant_id, program, term)
        if key not in state.mutants:
            state.mutants[key] = self._cached_render(state, program, term, mutant_id)
        return state.mutants[key]

    def mutant_renders(self, state: SceneState, mutant_ids, program: str, term: str) -> dict[str, RenderedImage]:
        """mutant_render of each of ``mutant_ids``, keyed in their order, drawn in this worker's
        order (drawing_order).  The workers of a batch each need the same mistakes' renders of a
        scene none of them has drawn (a hidden check's scene, varied by the batch's new seed), at
        about the same moment, and each first looks in the disk cache, which the others fill: so
        they share that drawing, and each mistake program's JIT compiling (about 40 ms at its
        first draw), instead of every worker doing all of it.  A render is the same whoever draws
        it (the cache holds the very floats), so the order changes no result."""
        ids = list(dict.fromkeys(mutant_ids))
        for mutant_id in drawing_order(ids, *self.worker_slot):
            self.mutant_render(state, mutant_id, program, term)
        return {m: self.mutant_render(state, m, program, term) for m in ids}

    def probe_colour(self, state: SceneState, program: str, term: str, lighting, materials,
                     mutant_id: Optional[str] = None) -> np.ndarray:
        """The reference's colour (a catalogue mutant's, given ``mutant_id``) of ``program`` under a
        probe's lighting and materials, from the disk cache when a process drew it before: a cold
        worker diagnosing one failing submission drew about twenty of them, JIT-compiling the
        reference and each mutant program it probed on the way."""
        return self._cached_render(state, program, term, mutant_id, lighting, list(materials)).colour

    def close(self) -> None:
        self._release_student_programs()
        for state in self._scenes.values():
            state.release()
        for prog in self._programs.values():
            prog.release()
        self._scenes.clear()
        self._programs.clear()

    # -- grading -------------------------------------------------------------
    def grader(self, kind: str):
        """The grader of ``kind`` labs (one per session, made when first needed)."""
        if kind not in self._graders:
            make: Callable[[GradingSession], LabGrader] = KINDS[kind].load("grader")
            self._graders[kind] = make(self)
        return self._graders[kind]

    def grade(self, request: GradingRequest, folder: Path, *, on_check: Optional[OnCheck] = None) -> SubmissionResult:
        """Grade ``folder`` as ``request`` asks (model/request.py: the lab, the hidden checks, the
        seed, the pictures, the diagnosis and the repair search); ``on_check`` sees each check as
        it finishes.  A request that names no repair budget gets the session's.
        """
        t_start = time.perf_counter()
        folder = Path(folder)
        lab, checks = request.lab, request.checks
        if request.repair_budget is None and self.repair_budget is not None:
            request = replace(request, repair_budget=self.repair_budget)
        notes: list[str] = []
        if not request.include_hidden and len(checks) < len(lab.checks):
            notes.append(say("{n} hidden check(s) are graded by the teacher only", n=len(lab.checks) - len(checks)))
        grader = self.grader(lab.kind)
        try:
            outcome = grader.grade(request, folder, checks, on_check=on_check)
        finally:
            self._release_student_programs()
        notes.extend(outcome.notes)
        if outcome.checks and all(c.passed for c in outcome.checks):
            notes.append(say("diagnosis: not needed, every check passed"))
        return SubmissionResult(
            # A check the lab's interface cannot carry is skipped (a note says why) and not counted.
            lab=lab.id, max_score=sum(c.points for c in checks if c.id not in outcome.skipped) + outcome.extra_points,
            checks=outcome.checks,
            errors=outcome.errors, findings=outcome.findings,
            time_s=time.perf_counter() - t_start, renderer=self.renderer, grader_version=__version__,
            skipped=notes, seed=request.seed, files=file_hashes(folder, lab.files), timings=outcome.timings,
        )

