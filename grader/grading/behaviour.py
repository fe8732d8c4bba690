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

from ..compare.oracle import as_uploaded
from ..diagnose import fitting, probing
from ..diagnose.families import OWN_INPUTS, Finding, recognise
from ..model.terms import isolate_term

PER_FRAGMENT = {"phong"}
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


def examine(session, lab, check, reference_program: str, state, student_program, student, masks,
            catalogue_ids=()) -> Behaviour:
    """Probe and fit the student's failing render of ``check``."""
    pixels = masks.interior & student.coverage
    index = np.flatnonzero(pixels)
    if index.size == 0:
        return Behaviour((), (), (), (), 0)
    lighting = state.scene.lighting
    materials = tuple(state.materials(check.term))
    reference_base = session.reference_render(state, reference_program, check.term).colour
    renders = 0

    def reference_colour(probe) -> np.ndarray:
        key = (reference_program, check.term, probe.id)
        if key not in state.probes:
            state.probes[key] = state.renderer.render(
                session.reference_program(reference_program), lighting=probe.lighting,
                materials=list(probe.materials)).colour
        return state.probes[key]

    def student_colour(probe) -> np.ndarray:
        nonlocal renders
        renders += 1
        provide = lab.provides_nmatrix if probe.provide_nmatrix is None else probe.provide_nmatrix
        return state.renderer.render(student_program, lighting=probe.lighting, materials=list(probe.materials),
                                     provide_nmatrix=provide).colour

    def observe(probe) -> probing.Observation:
        if probe.id == "Nmatrix":
            ref_change = np.zeros((index.size, 3))  # the reference always has its normal matrix
        else:
            ref_base = reference_colour(probe.base) if probe.base else reference_base
            ref_change = probing.change(reference_colour(probe), ref_base, index)
        ref_response = float(np.abs(ref_change).max(axis=-1).mean())
        if probe.kind == "change" and ref_response < probing.RESPONDS and not (
                probe.id in FAMILY_PROBES and ref_response <= probing.EXACT_ZERO):
            # The reference barely responds: nothing to compare.  (A family probe the reference
            # cannot respond to at all, such as attenuation in an emission check, is kept: a
            # student's picture that responds there is evidence.)
            return None
        if probe.uniforms and not any(u in student_program for u in probe.uniforms):
            return probing.observe(probe, None, ref_change)
        stu_base = student_colour(probe.base) if probe.base else student.colour
        return probing.observe(probe, probing.change(student_colour(probe), stu_base, index), ref_change)

    # Stage 1: the probes that decide a family (and the term's own inputs); stage 2, the
    # rest, only where stage 1, the fits and the catalogue found nothing to name: they
    # give plain observations, and cost one student render each.
    planned = probing.plan_probes(lighting, materials, lab_provides_nmatrix=lab.provides_nmatrix)
    first = FAMILY_PROBES | set(OWN_INPUTS.get(check.term, ()))
    observations = [o for o in map(observe, [p for p in planned if p.id in first]) if o is not None]
    own = next((o for o in observations if o.probe == f"material.{check.term}"), None)
    if own is not None and own.ignores:
        observations += [o for o in map(observe, probing.cross_probes(lighting, materials, check.term))
                         if o is not None]
    fits = ()
    if reference_program in PER_FRAGMENT:
        fits = _fits(state, check.term, pixels, student.colour)
    lights = as_uploaded(isolate_term(state.scene, check.term)).lighting.lights
    findings, contradicted = recognise(check.term, tuple(observations), fits, lights, tuple(catalogue_ids))
    if not any(f.names_mistake for f in findings) and not catalogue_ids:
        observations += [o for o in map(observe, [p for p in planned if p.id not in first]) if o is not None]
        findings, contradicted = recognise(check.term, tuple(observations), fits, lights, tuple(catalogue_ids))
    return Behaviour(tuple(observations), fits, findings, contradicted, renders)


def _fits(state, term: str, pixels: np.ndarray, colour: np.ndarray) -> tuple[fitting.Fit, ...]:
    scene = as_uploaded(isolate_term(state.scene, term))
    lighting = scene.lighting
    probe = state.probe
    g = fitting.gather_geometry(probe.position, probe.normal, probe.object_id, pixels, lighting,
                                [o.material for o in scene.objects])
    lights = fitting.lights_at(g, lighting)
    y = colour[pixels][:, :3].astype(np.float64)
    out = []
    if term in ("specular", "full"):
        out += fitting.fit_highlight(y, g, lights, lighting)
    if term != "emission" and any(li.position[3] != 0.0 or (li.constant_attenuation, li.linear_attenuation,
                                                            li.quadratic_attenuation) != (1.0, 0.0, 0.0)
                                  for li in lighting.lights):
        out += fitting.fit_attenuation(y, g, lights, lighting)
    return tuple(out)
