"""Diagnosis by behaviour for one failing lighting check: the renders and gathers it needs.

The probes (diagnose/probing.py) are drawn here with the scene's ordinary
renderer: the reference's responses are cached in the SceneState (a class
pays for them once per scene and term), the student's are drawn only on a
failing check, and not at all for a probe whose uniforms the student's
program does not even have (the compiler removed them: the picture cannot
respond).  Cross probes are drawn only when the term ignores its own material
colour.  The fits (diagnose/fitting.py) use the geometry probe, and only
for the per-fragment reference (a per-vertex one interpolates colours, which
no per-pixel model reproduces exactly).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Optional

import numpy as np

from ..compare.metrics import channel_max
from ..compare.oracle import as_uploaded
from ..diagnose import families, fitting, probing
from ..diagnose.families import OWN_INPUTS, recognise
from ..model.message import english
from ..model.findings import Finding
from ..model.result import Diagnosis
from ..model.terms import isolate_term

PER_FRAGMENT = {"phong"}
TERM_CHECKS = {"ambient", "diffuse", "specular", "emission"}
FAMILY_PROBES = {"material.shininess", "lights.attenuation", "directional.attenuation", "lights.spotExponent",
                 "Nmatrix"}


@dataclass(frozen=True)
class Behaviour:
    """What probing and fitting found on one failing check."""

    observations: tuple[probing.Observation, ...]
    fits: tuple[fitting.Fit, ...]
    findings: tuple[families.Finding, ...]  # families and plain observations
    contradicted: tuple[str, ...]  # catalogue ids the behaviour rules out
    student_renders: int



def _profile(lab, program=None):
    """The interface profile ``program``'s shaders read (a profile's [programs.NAME] where it
    has one), or None for glgrade's own (every probe as written)."""
    if lab.interface is None or lab.interface.is_default:
        return None
    return lab.interface.for_program(program)


def _in_profile(profile, text):
    """``text`` (in glgrade's names; a string or a message) in the profile's names; None where it
    names what the profile lacks.  A message renamed into another profile's names is said in
    English: its templates are written in glgrade's."""
    if profile is None:
        return text
    from ..gl.binding import default_profile
    from ..model.interface import translate_names

    return translate_names(english(text), default_profile(), profile)


def _answerable(profile, probes):
    """The probes a program of ``profile`` can answer: each uniform they change has a name there."""
    return [p for p in probes if all(_in_profile(profile, u) is not None for u in p.uniforms)]


def _reads(program, uniform: str, profile) -> bool:
    name = _in_profile(profile, uniform)
    if name is None:
        return False
    if name.startswith("gl_"):
        return True  # built-in state is no uniform the linker lists: only a render can tell
    base = name.split("[", 1)[0] if name.endswith("[0]") else name  # an array of a basic type: named by its base
    return name in program or base in program

def examine(session, lab, check, reference_program: str, state, student_program, student, masks,
            catalogue_ids=()) -> Behaviour:
    """Probe and fit the student's failing render of ``check`` (docs/diagnosis.md has the order)."""
    if not (masks.interior & student.coverage).any():
        return Behaviour((), (), (), (), 0)
    return _Examination(session, lab, check, reference_program, state, student_program, student, masks,
                        tuple(catalogue_ids)).run()


class _Examination:
    """One failing check's probes and fits, stage by stage; ``run`` returns the Behaviour."""

    def __init__(self, session, lab, check, reference_program, state, student_program, student, masks,
                 catalogue_ids):
        self.session, self.lab, self.check, self.program = session, lab, check, reference_program
        self.state, self.student_program, self.student = state, student_program, student
        self.catalogue_ids = catalogue_ids
        self.pixels = masks.interior & student.coverage
        self.index = np.flatnonzero(self.pixels)
        self.lighting = state.scene.lighting
        self.materials = tuple(state.materials(check.term))
        # A course's own interface: probes go through its names (gl/binding.py); a probe of a
        # quantity it lacks is not made.
        self.profile = _profile(lab, check.program)
        self.planned, self.cross = _plans(state, check.term, lab.provides_nmatrix, self.profile, self.lighting,
                                          self.materials)
        self.uploaded = _uploaded(state, check.term)
        self.scene_lights = self.uploaded.lighting.lights
        # The student's picture at the compared pixels, and where it is unsaturated: every probe
        # compares against them.
        self.base_rgb = probing.rgb_at(student.colour, self.index)
        self.base_valid = probing.unsaturated(student.colour, index=self.index)
        self._reference_rgb = None
        self.observations: list[probing.Observation] = []
        self.changes: dict[str, tuple[np.ndarray, np.ndarray]] = {}  # probe id -> student's change, valid pixels
        self.drawn: set[str] = set()  # probe ids already tried
        self.fits: tuple[fitting.Fit, ...] = ()
        self.renders = 0

    # -- renders and observations ---------------------------------------------------------
    def cached(self, probe, mutant_id: Optional[str] = None) -> np.ndarray:
        """The reference's colour under ``probe`` (a catalogue mutant's, given ``mutant_id``), kept
        warm in the scene state, and on disk by the session."""
        key = (mutant_id or self.program, self.check.term, probe.id)
        if key not in self.state.probes:
            self.state.probes[key] = self.session.probe_colour(self.state, self.program, self.check.term,
                                                               probe.lighting, probe.materials, mutant_id)
        return self.state.probes[key]

    def reference_change(self, probe) -> np.ndarray:
        if probe.id == "Nmatrix":
            return np.zeros((self.index.size, 3))  # the reference always has its normal matrix
        if self._reference_rgb is None:
            base = self.session.reference_render(self.state, self.program, self.check.term).colour
            self._reference_rgb = probing.rgb_at(base, self.index)
        changed = self.cached(probe)
        return probing.rgb_at(changed, self.index) - self._reference_rgb

    def student_colour(self, probe) -> np.ndarray:
        self.renders += 1
        provide = self.lab.provides_nmatrix if probe.provide_nmatrix is None else probe.provide_nmatrix
        return self.state.renderer.render(self.student_program, lighting=probe.lighting,
                                          materials=list(probe.materials), provide_nmatrix=provide,
                                          profile=self.profile).colour

    def observe(self, probe, zero_reference_too: bool):
        ref = self.reference_change(probe)
        ref_response = float(channel_max(np.abs(ref)).mean())
        if probe.kind == "change" and ref_response < probing.RESPONDS and not (
                zero_reference_too and ref_response <= probing.EXACT_ZERO):
            # The reference barely responds: nothing to compare.  Where it cannot respond at all
            # (attenuation in an emission check, globalAmbient in a diffuse check) a student's
            # picture that responds is evidence, so those are kept when asked for.
            return None
        if probe.uniforms and not any(_reads(self.student_program, u, self.profile) for u in probe.uniforms):
            # The compiler removed every uniform the probe changes: the picture cannot respond.
            self.changes[probe.id] = (np.zeros_like(ref), self.base_valid)
            return probing.observe(probe, None, ref, reads=False)
        if not probing.observable(self.base_valid):
            # The student's picture is saturated nearly everywhere: whatever the probe's render,
            # too few pixels would be left to observe (and to compare a mutant's response with).
            return None
        changed = self.student_colour(probe)
        change = probing.rgb_at(changed, self.index) - self.base_rgb
        valid = self.base_valid & probing.unsaturated(changed, index=self.index)
        self.changes[probe.id] = (change, valid)
        return probing.observe(probe, change, ref, valid)

    def probe(self, ids, zero_reference_too: bool = False) -> list:
        """Draw the planned (or cross) probes among ``ids`` not drawn yet; their observations."""
        todo = [(self.planned.get(i) or self.cross.get(i)) for i in dict.fromkeys(ids)]
        todo = [p for p in todo if p is not None and p.id not in self.drawn]
        self.drawn |= {p.id for p in todo}
        seen = [o for o in (self.observe(p, zero_reference_too) for p in todo) if o is not None]
        self.observations += seen
        return seen

    def obs(self, pid: str):
        return next((o for o in self.observations if o.probe == pid), None)

    def judge(self):
        return recognise(self.check.term, tuple(self.observations), self.fits, self.scene_lights,
                         self.catalogue_ids, local_viewer=self.lighting.local_viewer)

    # -- the stages -------------------------------------------------------------------------
    def run(self) -> Behaviour:
        term = self.check.term
        explaining = self.fit_first()
        self.stage_one(explaining)
        findings = self.judge()
        if term in TERM_CHECKS and not _names(findings):
            findings = self.stage_two()
        if term == "full" and not explaining and not _names(findings):
            findings = self.missing_terms()
        return Behaviour(tuple(self.observations), self.fits, findings, self.ruled_out(), self.renders)

    def fit_first(self) -> list:
        """Fits cost no render, and one that explains the picture (with the rest of the
        equation the reference's) leaves nothing else wrong in this check to probe for."""
        has_highlight = self.check.term in ("specular", "full") and any(
            any(float(c) > 0.0 for c in m.specular[:3]) for m in self.materials) and any(
            any(float(c) > 0.0 for c in li.specular[:3]) for li in self.lighting.lights)
        attenuated = any(li.kind != "directional" or _coefficients(li) != (1.0, 0.0, 0.0)
                         for li in self.lighting.lights)
        if self.program in PER_FRAGMENT and (has_highlight or attenuated):
            reference = self.session.reference_render(self.state, self.program, self.check.term).colour
            self.fits = _fits(self.state, self.check.term, self.pixels, self.student.colour, reference,
                              has_highlight, attenuated)
        return [f for f in self.fits if f.explains]

    def stage_one(self, explaining) -> None:
        """The probes that decide a family, and a term check's own material colour; where a
        fit explains the picture, only the probes its family's wording needs."""
        own = f"material.{self.check.term}"
        first = {i for i in self.planned if i in FAMILY_PROBES or i == own}
        if not any(li.kind == "directional" and _coefficients(li) != (1.0, 0.0, 0.0) for li in self.lighting.lights):
            # With the default coefficients an attenuated directional light looks right: the
            # probe cannot explain this check's failure.
            first.discard("directional.attenuation")
        if explaining:
            need = set()
            if any(f.part == "highlight" for f in explaining):
                need.add("material.shininess")
            if any(f.part == "attenuation" for f in explaining):
                need |= {"lights.attenuation", "directional.attenuation"}
            first &= need
        self.probe(sorted(first, key=list(self.planned).index), zero_reference_too=True)
        own_obs = self.obs(own)
        if own_obs is not None and own_obs.ignores:
            # The term ignores its own colour: the cross probes (another field instead?), then
            # its other inputs (missing altogether?).
            cross = self.probe(self.cross)
            if not any(o.responds_where_reference_cannot for o in cross):
                self.probe(OWN_INPUTS.get(self.check.term, ()))
        shininess = self.obs("material.shininess")
        if shininess is not None and shininess.ignores and not explaining:
            self.probe(["material.specular"])  # no fit: is there a highlight at all?

    def stage_two(self):
        """A term check behaviour named nothing on: one probe of every other term's inputs at
        once (the reference cannot respond to them here); if the picture responds, the term's
        own light colour and the single probes, one at a time, until one names which term
        pairs with which colour; then everything else."""
        findings = self.judge()
        leak = probing.leak_probe(self.lighting, self.materials, self.check.term)
        if leak is not None and not _answerable(self.profile, [leak]):
            leak = None
        if leak is not None and leak.id not in self.drawn:
            self.drawn.add(leak.id)
            seen = self.observe(leak, False)
            if seen is not None:
                self.observations.append(seen)
            if seen is not None and seen.responds_where_reference_cannot:
                for pid in [f"lights.{self.check.term}", *families.LEAK_PROBES]:
                    self.probe([pid], zero_reference_too=True)
                    findings = self.judge()
                    if _names(findings):
                        return findings
        self.probe(self.planned, zero_reference_too=True)
        return self.judge()

    def missing_terms(self):
        """A full-lighting check nothing explains: is a whole term missing?  One probe per term,
        its material and light colours halved together.  (Full
        checks stop here: a term check shows the other mistakes cleaner, and every probe is a
        student render.)"""
        self.probe(["term.diffuse", "term.specular"])
        return self.judge()

    def ruled_out(self) -> tuple[str, ...]:
        """Ranked mutants that behaviour contradicts.  Each is probed on the inputs its patches
        touch too (the student's renders first); one whose picture changes clearly unlike the
        student's under any probe drawn (probing.responses_differ) is not what the student wrote."""
        catalogue = self.session.catalogue if self.catalogue_ids else {}  # read only when a mistake is ranked
        touched = [i for mid in self.catalogue_ids if mid in catalogue for i in families.mutant_inputs(catalogue[mid])]
        self.probe(touched, zero_reference_too=True)
        out = list(families.signature_contradictions({o.probe: o for o in self.observations}, self.catalogue_ids))
        out += families.fit_contradictions(self.fits, self.catalogue_ids, self.lighting.local_viewer)
        for mid in self.catalogue_ids:
            if mid in out or mid not in catalogue:
                continue
            base = None
            for pid, (student_change, valid) in self.changes.items():
                probe = self.planned.get(pid) or self.cross.get(pid)
                if probe is None or pid == "Nmatrix" or not probing.observable(valid):
                    continue  # (too few unsaturated pixels: no response to compare, no render needed)
                if base is None:
                    base = probing.rgb_at(self.session.mutant_render(self.state, mid, self.program,
                                                                     self.check.term).colour, self.index)
                mutant_change = probing.rgb_at(self.cached(probe, mid), self.index) - base
                if probing.responses_differ(student_change, mutant_change, valid):
                    out.append(mid)
                    break
        return tuple(out)


def _names(findings) -> bool:
    return any(f.names_mistake for f in findings)


def _coefficients(light) -> tuple[float, float, float]:
    return (light.constant_attenuation, light.linear_attenuation, light.quadratic_attenuation)


def _plans(state, term: str, provides_nmatrix: bool, profile, lighting, materials):
    """The check's planned and cross probes by id, kept in the scene state: they depend on the
    scene, the term, the lab's Nmatrix and the interface, not on the student."""
    key = ("plans", term, repr((provides_nmatrix, profile)))
    if key not in state.probes:
        planned = {p.id: p for p in _answerable(profile, probing.plan_probes(
            lighting, materials, lab_provides_nmatrix=provides_nmatrix))}
        cross = {p.id: p for p in _answerable(profile, probing.cross_probes(lighting, materials, term))}
        state.probes[key] = (planned, cross)
    return state.probes[key]


def _uploaded(state, term: str):
    """The check's scene as the shaders receive it (term isolated, float32), kept in the state."""
    key = ("uploaded", term, "")
    if key not in state.probes:
        state.probes[key] = as_uploaded(isolate_term(state.scene, term))
    return state.probes[key]


def _fits(state, term: str, pixels: np.ndarray, colour: np.ndarray, reference: np.ndarray, highlight: bool,
          attenuation: bool) -> tuple[fitting.Fit, ...]:
    scene = _uploaded(state, term)
    lighting = scene.lighting
    probe = state.probe
    index = fitting.fit_pixels(pixels, colour, reference)
    g = fitting.gather_geometry(probe.position, probe.normal, probe.object_id, index, lighting,
                                [o.material for o in scene.objects])
    lights = fitting.lights_at(g, lighting)
    y = colour.reshape(-1, colour.shape[-1])[index, :3].astype(np.float64)
    out = []
    if highlight:
        out += fitting.fit_highlight(y, g, lights, lighting)
    if attenuation:
        out += fitting.fit_attenuation(y, g, lights, lighting)
    return tuple(out)


def with_behaviour(session, lab, check, reference_program, state, student_program, student, masks, ranked):
    """The check's diagnoses with behaviour's families first and contradicted catalogue names removed.

    Returns (diagnoses, metrics): the metrics carry the plain observations and
    each finding's evidence, for reports and for docs/diagnosis.md's table.
    """
    if ranked and ranked[0].confidence == "exact":
        # The student's picture is within the check's tolerance of a catalogue mutant's: the
        # mutant explains it, and probing could only agree.  Where two models of the highlight
        # look alike (Phong's (r.v)^s and Blinn's (n.h)^4s), the fit still tells them apart.
        ruled_out = ()
        if (reference_program in PER_FRAGMENT and check.term in ("specular", "full")
                and any(d.id in families.HIGHLIGHT_MUTANTS for d in ranked)):
            fits = _fits(state, check.term, masks.interior & student.coverage, student.colour,
                         session.reference_render(state, reference_program, check.term).colour, True, False)
            ruled_out = families.fit_contradictions(fits, [d.id for d in ranked], state.scene.lighting.local_viewer)
        # Only the mutants that look exactly like the picture too: a merely closer one is a
        # worse explanation than the one that reproduces it.
        kept = [d for i, d in enumerate(ranked) if d.id not in ruled_out and (i == 0 or d.confidence == "exact")]
        notes = {"diagnosis_evidence": {d.id: ["catalogue"] for d in kept}, "probe_renders": 0}
        if ruled_out:
            notes["diagnosis_ruled_out"] = list(ruled_out)
        return kept, notes
    b = examine(session, lab, check, reference_program, state, student_program, student, masks,
                [d.id for d in ranked])
    catalogue = {d.id: d for d in ranked if d.id not in b.contradicted}
    profile = _profile(lab, check.program)
    # Sentences in the student's names; one about a quantity their interface lacks is not said.
    named = [f for f in b.findings if f.names_mistake and _in_profile(profile, f.message) is not None]
    out, evidence = [], {}
    for f in named:
        # A family the catalogue also matched keeps the mutant's distances (and its picture).
        d = catalogue.pop(f.id, None)
        out.append(Diagnosis(f.id, _in_profile(profile, f.message), d.distance if d else None,
                             d.reference_distance if d else None))
        evidence[f.id] = list(f.evidence) + (["catalogue"] if d else [])
    for d in catalogue.values():
        out.append(d)
        evidence[d.id] = ["catalogue"]
    # Observations as findings, in the names the student's profile uses (dropped where it has none).
    plain = tuple(Finding(f.id, m, dict(f.figures)) for f in b.findings if not f.names_mistake
                  if (m := _in_profile(profile, f.message)) is not None)
    notes = {"findings": plain, "diagnosis_evidence": evidence, "probe_renders": b.student_renders}
    if b.contradicted:
        notes["diagnosis_ruled_out"] = list(b.contradicted)
    return out, notes
