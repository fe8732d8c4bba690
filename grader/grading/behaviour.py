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

import numpy as np

from ..compare.metrics import compare_images
from ..compare.oracle import as_uploaded
from ..diagnose import families, fitting, probing
from ..diagnose.families import OWN_INPUTS, Finding, recognise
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
    findings: tuple[Finding, ...]
    contradicted: tuple[str, ...]  # catalogue ids the behaviour rules out
    student_renders: int



def _profile(lab):
    """The lab's interface profile, or None for glgrade's own (every probe as written)."""
    return lab.interface if lab.interface is not None and not lab.interface.is_default else None


def _in_profile(profile, text: str):
    """``text`` (in glgrade's names) in the profile's names; None where it names what the profile lacks."""
    if profile is None:
        return text
    from ..gl.binding import default_profile
    from ..model.interface import translate_names

    return translate_names(text, default_profile(), profile)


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
    """Probe and fit the student's failing render of ``check``."""
    pixels = masks.interior & student.coverage
    index = np.flatnonzero(pixels)
    if index.size == 0:
        return Behaviour((), (), (), (), 0)
    lighting = state.scene.lighting
    materials = tuple(state.materials(check.term))
    renders = 0
    profile = _profile(lab)  # a course's own interface: probes go through its names (gl/binding.py)

    def cached(owner: str, program, probe) -> np.ndarray:
        """A reference's or a mutant's colour under ``probe``, kept warm in the scene state."""
        key = (owner, check.term, probe.id)
        if key not in state.probes:
            state.probes[key] = state.renderer.render(program, lighting=probe.lighting,
                                                      materials=list(probe.materials)).colour
        return state.probes[key]

    def reference_change(probe) -> np.ndarray:
        if probe.id == "Nmatrix":
            return np.zeros((index.size, 3))  # the reference always has its normal matrix
        prog = session.reference_program(reference_program)
        base = session.reference_render(state, reference_program, check.term).colour
        return probing.change(cached(reference_program, prog, probe), base, index)

    def student_colour(probe) -> np.ndarray:
        nonlocal renders
        renders += 1
        provide = lab.provides_nmatrix if probe.provide_nmatrix is None else probe.provide_nmatrix
        return state.renderer.render(student_program, lighting=probe.lighting, materials=list(probe.materials),
                                     provide_nmatrix=provide, profile=lab.interface).colour

    def observe(probe, zero_reference_too: bool):
        ref = reference_change(probe)
        ref_response = float(np.abs(ref).max(axis=-1).mean())
        if probe.kind == "change" and ref_response < probing.RESPONDS and not (
                zero_reference_too and ref_response <= probing.EXACT_ZERO):
            # The reference barely responds: nothing to compare.  Where it cannot respond at all
            # (attenuation in an emission check, globalAmbient in a diffuse check) a student's
            # picture that responds is evidence, so those are kept when asked for.
            return None
        if probe.uniforms and not any(_reads(student_program, u, profile) for u in probe.uniforms):
            # The compiler removed every uniform the probe changes: the picture cannot respond.
            changes[probe.id] = (np.zeros_like(ref), probing.unsaturated(student.colour, index=index))
            return probing.observe(probe, None, ref, reads=False)
        stu_probe = student_colour(probe)
        changes[probe.id] = (probing.change(stu_probe, student.colour, index),
                             probing.unsaturated(student.colour, stu_probe, index=index))
        return probing.observe(probe, changes[probe.id][0], ref, changes[probe.id][1])

    changes: dict[str, tuple[np.ndarray, np.ndarray]] = {}  # probe id -> the student's change, valid pixels

    def run(probes, zero_reference_too=False) -> list:
        return [o for o in (observe(p, zero_reference_too) for p in probes) if o is not None]

    # Fits first: they cost no render, and a fit that explains the picture (with the rest of
    # the equation the reference's) leaves nothing else wrong in this check to probe for.
    scene_lights = as_uploaded(isolate_term(state.scene, check.term)).lighting.lights
    has_highlight = check.term in ("specular", "full") and any(
        any(float(c) > 0.0 for c in m.specular[:3]) for m in materials) and any(
        any(float(c) > 0.0 for c in li.specular[:3]) for li in lighting.lights)
    attenuated = any(li.kind != "directional" or (li.constant_attenuation, li.linear_attenuation,
                                                   li.quadratic_attenuation) != (1.0, 0.0, 0.0)
                     for li in lighting.lights)
    fits = ()
    if reference_program in PER_FRAGMENT and (has_highlight or attenuated):
        fits = _fits(state, check.term, pixels, student.colour,
                     session.reference_render(state, reference_program, check.term).colour, has_highlight, attenuated)
    explaining = [f for f in fits if f.explains]

    # Stage 1: the probes that decide a family, and the term's own material colour; where a
    # fit explains the picture, only the probes its family's wording needs.
    planned = _answerable(profile, probing.plan_probes(lighting, materials, lab_provides_nmatrix=lab.provides_nmatrix))
    own_id = f"material.{check.term}"
    first = {p.id for p in planned if p.id in FAMILY_PROBES or p.id == own_id}
    if not any(li.kind == "directional" and (li.constant_attenuation, li.linear_attenuation,
                                             li.quadratic_attenuation) != (1.0, 0.0, 0.0)
               for li in lighting.lights):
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
    observations = run([p for p in planned if p.id in first], zero_reference_too=True)
    cross = ()
    own = next((o for o in observations if o.probe == own_id), None)
    if own is not None and own.ignores:
        # The term ignores its own colour: its other inputs, and the cross probes, say whether
        # it is missing or uses another field.
        cross = tuple(_answerable(profile, probing.cross_probes(lighting, materials, check.term)))
        observations += run(cross)
        if not any(o.responds_where_reference_cannot for o in observations if o.probe.startswith("cross.")):
            more = [p for p in planned if p.id in OWN_INPUTS.get(check.term, ()) and p.id not in first]
            first |= {p.id for p in more}
            observations += run(more)
    def judge():
        return recognise(check.term, tuple(observations), fits, scene_lights, tuple(catalogue_ids),
                         local_viewer=lighting.local_viewer)

    findings = judge()
    if check.term in TERM_CHECKS and not any(f.names_mistake for f in findings):
        # Stage 2, on a term check where behaviour named nothing yet: one probe of every other
        # term's inputs at once (the reference cannot respond to them here; if the picture does,
        # the single probes say which term uses this term's colour); stage 3, everything else.
        # Full-lighting checks stop at stage 1: a term check shows the same mistake cleaner,
        # and every probe costs a student render.
        leak = probing.leak_probe(lighting, materials, check.term)
        if leak is not None and not _answerable(profile, [leak]):
            leak = None
        leaks = run([leak]) if leak is not None else []
        observations += leaks
        if leaks and leaks[0].responds_where_reference_cannot:
            # One single probe at a time, until one names the term that leaks.
            by_leak = {p.id: p for p in planned}
            for p in [by_leak[i] for i in families.LEAK_PROBES if i in by_leak and i not in first]:
                first.add(p.id)
                observations += run([p], zero_reference_too=True)
                findings = judge()
                if any(f.names_mistake for f in findings):
                    break
        if not any(f.names_mistake for f in findings):
            observations += run([p for p in planned if p.id not in first], zero_reference_too=True)
            findings = judge()

    # A ranked mutant is ruled out when its picture, probed the same way, changes clearly
    # unlike the student's (probing.responses_differ): the mutant is not what the student wrote.
    by_id = {p.id: p for p in tuple(planned) + tuple(cross)}
    contradicted = list(families.signature_contradictions({o.probe: o for o in observations}, catalogue_ids))
    contradicted += families.fit_contradictions(fits, catalogue_ids, lighting.local_viewer)
    for mid in catalogue_ids:
        if mid in contradicted or mid not in session.catalogue:
            continue
        prog = session.mutant_program(mid, reference_program)
        base_full = session.mutant_render(state, mid, reference_program, check.term).colour
        for pid, (stu_change, valid) in changes.items():
            if pid not in by_id or pid == "Nmatrix":
                continue
            mutant_change = probing.change(cached(mid, prog, by_id[pid]), base_full, index)
            if probing.responses_differ(stu_change, mutant_change, valid):
                contradicted.append(mid)
                break
    return Behaviour(tuple(observations), fits, findings, tuple(contradicted), renders)


def _fits(state, term: str, pixels: np.ndarray, colour: np.ndarray, reference: np.ndarray, highlight: bool,
          attenuation: bool) -> tuple[fitting.Fit, ...]:
    scene = as_uploaded(isolate_term(state.scene, term))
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


def _looks_exactly_like(session, state, check, program, student, masks, mutant_id) -> bool:
    mutant = session.mutant_render(state, mutant_id, program, check.term)
    return compare_images(student.colour, student.coverage, mutant.colour, masks, check.tolerance).passed


def with_behaviour(session, lab, check, reference_program, state, student_program, student, masks, ranked):
    """The check's diagnoses with behaviour's families first and contradicted catalogue names removed.

    Returns (diagnoses, metrics): the metrics carry the plain observations and
    each finding's evidence, for reports and for docs/diagnosis.md's table.
    """
    if ranked and _looks_exactly_like(session, state, check, reference_program, student, masks, ranked[0].id):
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
        kept = [d for i, d in enumerate(ranked) if d.id not in ruled_out and (
            i == 0 or _looks_exactly_like(session, state, check, reference_program, student, masks, d.id))]
        notes = {"diagnosis_evidence": {d.id: ["catalogue"] for d in kept}, "probe_renders": 0}
        if ruled_out:
            notes["diagnosis_ruled_out"] = list(ruled_out)
        return kept, notes
    b = examine(session, lab, check, reference_program, state, student_program, student, masks,
                [d.id for d in ranked])
    catalogue = {d.id: d for d in ranked if d.id not in b.contradicted}
    profile = _profile(lab)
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
    notes = {"behaviour_observations": [m for f in b.findings if not f.names_mistake
                                        if (m := _in_profile(profile, f.message)) is not None],
             "diagnosis_evidence": evidence, "probe_renders": b.student_renders}
    if b.contradicted:
        notes["diagnosis_ruled_out"] = list(b.contradicted)
    return out, notes
