"""Sensitivity probing: which inputs does the student's picture respond to?

On a failing lighting check the grader re-renders the student's program and
the reference with one input changed at a time (a *probe*) and measures how
much each picture changes.  A term that does not change when the material's
shininess doubles ignores the shininess, whatever its code looks like; a
picture that changes with a directional light's attenuation coefficients
attenuates a light that OpenGL never attenuates.  This is evidence about
behaviour, independent of the code's shape and of the mistake catalogue.

This module is pure: it plans the probes (new uniform values as scene data)
and judges the pictures it is given.  The renders are made by the caller
(grading/behaviour.py) through the ordinary renderer.

Perturbations (chosen so that a term that uses the input changes by a third
or more of its value, far above the response threshold):

- colours (material ambient/diffuse/specular/emission, the lights' ambient,
  diffuse and specular, globalAmbient): rgb halved where non-zero;
- material.shininess: doubled (8 added when it is below 1);
- the lights' positions: a positional light moves by a fifth of its distance
  from the eye, a directional light's direction turns by 15 degrees;
- positional attenuation: kc, kl and kq times 1.5 (the factor becomes 2/3);
- directional attenuation: kc doubled, kl and kq + 0.5 (the reference must not change);
- spot exponent doubled (8 added below 1), spot cutoff times 0.75;
- localViewer toggled;
- Nmatrix, in labs that do not provide it: provided (a student's picture that
  changes reads the uniform the lab leaves zero);
- *cross* probes on a term check that ignores its own colour: another
  material colour is set to a grey while that colour's partner light colours
  are zero, so the reference's picture cannot change at all.  A diffuse term
  that responds uses ``material.specular``.

Response of a picture to a probe: the mean, over the check's compared pixels,
of the largest rgb change of a pixel.  Thresholds (docs/diagnosis.md):
the reference responds when that is at least ``RESPONDS`` (1/255); the
student *ignores* the input when its response is at most ``IGNORES_RATIO``
(5 %) of the reference's; the student responds *where the reference cannot*
when the reference's response is at most ``EXACT_ZERO`` and the student's at
least ``RESPONDS``; the two respond *alike* when the difference of the two
changes is at most ``ALIKE_RATIO`` (25 %) of the reference's response.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Optional

import numpy as np

from ..compare.metrics import channel_max
from ..model.message import N_, say
from ..model.scene import Lighting, Material

# The colours a probe names in words ("the lights' diffuse colour"), for the catalogue.
COLOUR_WORDS = (N_("ambient"), N_("diffuse"), N_("specular"))

RESPONDS = 1.0 / 255.0
IGNORES_RATIO = 0.05
ALIKE_RATIO = 0.25
EXACT_ZERO = 1e-6
CROSS_GREY = (0.6, 0.6, 0.6)
# A pixel with a channel at or above this is saturated by the final clamp; probes are judged
# where the student's picture is unsaturated in both renders, if that is MIN_VALID of the pixels.
SATURATED = 0.995
MIN_VALID = 0.2
# Two pictures respond differently to a probe when their changes differ by more than half
# the larger change (see responses_differ).
DIFFER_RATIO = 0.5

# What each material colour pairs with in the equation (the partners a cross probe zeroes).
PARTNERS = {"ambient": ("lights.ambient", "globalAmbient"), "diffuse": ("lights.diffuse",),
            "specular": ("lights.specular",)}
TERM_FIELDS = ("ambient", "diffuse", "specular")


@dataclass(frozen=True)
class Probe:
    """One changed input: the uniforms to draw with, and what it is called for the student."""

    id: str  # stable id, e.g. "material.shininess", "cross.material.specular"
    input: object  # the input in the student's words (a GLSL name, or a message: model/message.py)
    uniforms: tuple[str, ...]  # uniform names it changes (a program without any active ignores it)
    lighting: Lighting
    materials: tuple[Material, ...]
    kind: str = "change"  # "change": compared with the reference; "must-not-respond": the reference cannot change
    provide_nmatrix: Optional[bool] = None  # None: as the lab does


@dataclass(frozen=True)
class Observation:
    """How the student's and the reference's pictures responded to one probe."""

    probe: str
    input: str
    kind: str
    student: float  # mean largest rgb change over the compared pixels
    reference: float
    difference: float  # mean largest rgb difference between the two changes
    reads: bool = True  # False: the student's program has none of the probe's uniforms (it cannot respond)

    @property
    def reference_responds(self) -> bool:
        return self.reference >= RESPONDS

    @property
    def ignores(self) -> bool:
        """The reference responds and the student's picture does not."""
        return self.reference_responds and (not self.reads or self.student <= IGNORES_RATIO * self.reference)

    @property
    def responds_where_reference_cannot(self) -> bool:
        return self.reference <= EXACT_ZERO and self.student >= RESPONDS

    @property
    def alike(self) -> bool:
        return self.reference_responds and self.difference <= ALIKE_RATIO * self.reference


def _scaled(colour, factor: float):
    return tuple(float(c) * factor for c in colour[:3]) + tuple(colour[3:])


def _nonzero(colour) -> bool:
    return any(float(c) != 0.0 for c in colour[:3])


def _set_materials(materials, **fields) -> tuple[Material, ...]:
    return tuple(replace(m, **{f: fn(m) for f, fn in fields.items()}) for m in materials)


def _set_lights(lighting: Lighting, which, **fields) -> Lighting:
    lights = tuple(replace(li, **{f: fn(li) for f, fn in fields.items()}) if which(li) else li
                   for li in lighting.lights)
    return replace(lighting, lights=lights)


def _moved(light):
    x, y, z, w = (float(c) for c in light.position)
    if w != 0.0:
        p = np.array([x, y, z]) / w
        step = 0.2 * max(float(np.linalg.norm(p)), 1.0)
        p = p + step * np.array([2.0, 1.0, 0.0]) / math.sqrt(5.0)
        return (float(p[0]), float(p[1]), float(p[2]), 1.0)
    a = math.radians(15.0)
    return (x * math.cos(a) + z * math.sin(a), y, -x * math.sin(a) + z * math.cos(a), 0.0)


def _light_uniforms(*fields) -> tuple[str, ...]:
    return tuple(f"lights[0].{f}" for f in fields)  # an array's members are active together or not at all


def plan_probes(lighting: Lighting, materials, *, lab_provides_nmatrix: bool = True) -> tuple[Probe, ...]:
    """The probes that can change something in this scene (inputs that are zero everywhere are left out)."""
    materials = tuple(materials)
    out: list[Probe] = []

    def add(pid, words, uniforms, lit=None, mats=None, kind="change", provide=None):
        out.append(Probe(pid, words, tuple(uniforms), lit or lighting, mats or materials, kind, provide))

    for f in ("ambient", "diffuse", "specular", "emission"):
        if any(_nonzero(getattr(m, f)) for m in materials):
            add(f"material.{f}", f"material.{f}", [f"material.{f}"],
                mats=_set_materials(materials, **{f: lambda m, f=f: _scaled(getattr(m, f), 0.5)}))
    if any(_nonzero(m.specular) for m in materials):
        add("material.shininess", "material.shininess", ["material.shininess"],
            mats=_set_materials(materials, shininess=lambda m: m.shininess * 2.0 if m.shininess >= 1.0
                                else m.shininess + 8.0))
    lights = lighting.lights
    for f, glsl in (("ambient", "ambient"), ("diffuse", "diffuse"), ("specular", "specular")):
        if any(_nonzero(getattr(li, f)) for li in lights):
            add(f"lights.{f}", say("the lights' {f} colour (lights[i].{glsl})", f=say(f), glsl=glsl), _light_uniforms(glsl),
                lit=_set_lights(lighting, lambda li: True, **{f: lambda li, f=f: _scaled(getattr(li, f), 0.5)}))
    for f in ("diffuse", "specular"):
        # A whole term at once, its material and its lights' colour halved (one render tells
        # a missing term on a full-lighting check).
        if any(_nonzero(getattr(m, f)) for m in materials) and any(_nonzero(getattr(li, f)) for li in lights):
            add(f"term.{f}", say("material.{f} or the lights' {word} colour", f=f, word=say(f)), [f"material.{f}"] + list(_light_uniforms(f)),
                lit=_set_lights(lighting, lambda li: True, **{f: lambda li, f=f: _scaled(getattr(li, f), 0.5)}),
                mats=_set_materials(materials, **{f: lambda m, f=f: _scaled(getattr(m, f), 0.5)}))
    if lights:
        add("lights.position", say("the lights' position (lights[i].position)"), _light_uniforms("position"),
            lit=_set_lights(lighting, lambda li: True, position=_moved))
    positional = lambda li: li.position[3] != 0.0  # noqa: E731
    directional = lambda li: li.position[3] == 0.0  # noqa: E731
    spot = lambda li: li.spot_cutoff != 180.0  # noqa: E731
    att = ("constantAttenuation", "linearAttenuation", "quadraticAttenuation")
    if any(positional(li) for li in lights):
        add("lights.attenuation", say("the attenuation coefficients of positional lights"), _light_uniforms(*att),
            lit=_set_lights(lighting, positional, constant_attenuation=lambda li: li.constant_attenuation * 1.5,
                            linear_attenuation=lambda li: li.linear_attenuation * 1.5,
                            quadratic_attenuation=lambda li: li.quadratic_attenuation * 1.5))
    if any(directional(li) for li in lights):
        add("directional.attenuation", say("the attenuation coefficients of a directional light"),
            _light_uniforms(*att), kind="must-not-respond",
            lit=_set_lights(lighting, directional, constant_attenuation=lambda li: li.constant_attenuation * 2.0,
                            linear_attenuation=lambda li: li.linear_attenuation + 0.5,
                            quadratic_attenuation=lambda li: li.quadratic_attenuation + 0.5))
    if any(spot(li) for li in lights):
        add("lights.spotExponent", say("the spot exponent (lights[i].spotExponent)"), _light_uniforms("spotExponent"),
            lit=_set_lights(lighting, spot, spot_exponent=lambda li: li.spot_exponent * 2.0
                            if li.spot_exponent >= 1.0 else li.spot_exponent + 8.0))
        add("lights.spotCutoff", say("the spot cutoff (lights[i].spotCutoff)"), _light_uniforms("spotCutoff"),
            lit=_set_lights(lighting, spot, spot_cutoff=lambda li: li.spot_cutoff * 0.75))
    if lights:
        add("localViewer", "localViewer", ["localViewer"],
            lit=replace(lighting, local_viewer=not lighting.local_viewer))
    if _nonzero(lighting.global_ambient):
        add("globalAmbient", "globalAmbient", ["globalAmbient"],
            lit=replace(lighting, global_ambient=_scaled(lighting.global_ambient, 0.5)))
    if not lab_provides_nmatrix:
        add("Nmatrix", say("Nmatrix (which this lab does not provide)"), ["Nmatrix"], kind="must-not-respond",
            provide=True)
    return tuple(out)


def _zero_partners(lighting: Lighting, fields) -> Lighting:
    lit = lighting
    for f in fields:
        lit = _set_lights(lit, lambda li: True, **{f: lambda li, f=f: (0.0, 0.0, 0.0, float(getattr(li, f)[3]))})
        if f == "ambient":
            lit = replace(lit, global_ambient=(0.0, 0.0, 0.0, float(lighting.global_ambient[3])))
    return lit


def cross_probes(lighting: Lighting, materials, term: str) -> tuple[Probe, ...]:
    """For a term check: does the term respond to another term's material colour?

    Each probe sets one other material colour F to a grey and zeroes F's
    partner light colours (and globalAmbient for the ambient), so the
    reference's F term stays exactly zero.  It is drawn only when the term
    ignores its own colour; then the term does not use material.T at all, and
    a picture that changes uses material.F with T's own light colours.
    """
    if term not in TERM_FIELDS:
        return ()
    materials = tuple(materials)
    return tuple(Probe(f"cross.material.{f}", f"material.{f}", (f"material.{f}",), _zero_partners(lighting, [f]),
                       _set_materials(materials, **{f: lambda m, f=f: CROSS_GREY + (float(getattr(m, f)[3]),)}),
                       "must-not-respond")
                 for f in TERM_FIELDS if f != term)


def leak_probe(lighting: Lighting, materials, term: str) -> Optional[Probe]:
    """For a term check: every other term's light colours halved (and the shininess doubled) at once.

    Their material colours are zero in the check, so the reference cannot
    respond; a picture that does has another term computed with this term's
    colour, and the single probes (lights.ambient, globalAmbient, ...) say which.
    """
    if term not in TERM_FIELDS:
        return None
    lit = lighting
    for f in (f for f in TERM_FIELDS if f != term):
        lit = _set_lights(lit, lambda li: True, **{f: lambda li, f=f: _scaled(getattr(li, f), 0.5)})
        if f == "ambient":
            lit = replace(lit, global_ambient=_scaled(lighting.global_ambient, 0.5))
    mats = tuple(materials)
    if term != "specular":
        mats = _set_materials(mats, shininess=lambda m: m.shininess * 2.0 if m.shininess >= 1.0 else m.shininess + 8.0)
    return Probe("leak", "the other terms' inputs", (), lit, mats, "must-not-respond")


def observe(probe: Probe, student_change: Optional[np.ndarray], reference_change: np.ndarray,
            valid: Optional[np.ndarray] = None, reads: bool = True) -> Optional[Observation]:
    """``*_change``: signed (n, 3) rgb changes at the compared pixels; None: the student cannot respond.

    ``valid`` (bool (n,)) keeps the pixels where the student's picture is not
    saturated in either render: the final clamp hides any change there, so a
    saturated picture would seem to ignore everything.  With fewer than
    ``MIN_VALID`` of the pixels (and 50 at least) left there is no observation.
    """
    if valid is not None:
        if not observable(valid):
            return None
        if not valid.all():
            keep = np.flatnonzero(valid)
            reference_change = np.take(reference_change, keep, axis=0)
            student_change = None if student_change is None else np.take(student_change, keep, axis=0)
    ref = channel_max(np.abs(reference_change))
    if student_change is None:  # no change: the difference of the changes is the reference's
        stu, diff = np.zeros_like(ref), ref
    else:
        stu = channel_max(np.abs(student_change))
        diff = channel_max(np.abs(student_change - reference_change))
    clean = lambda x: float(np.where(np.isfinite(x), x, 1.0).mean()) if len(x) else 0.0  # noqa: E731
    return Observation(probe.id, probe.input, probe.kind, clean(stu), clean(ref), clean(diff), reads)


def responses_differ(a: np.ndarray, b: np.ndarray, valid: Optional[np.ndarray] = None) -> bool:
    """Whether two pictures' changes under one probe clearly differ: the mean largest rgb
    difference of the changes exceeds ``DIFFER_RATIO`` of the larger mean response (and that
    response is at least ``RESPONDS``).  Used to rule out a catalogue mutant: if it were the
    student's mistake, its picture would respond to every input as the student's does."""
    if valid is not None:
        if not observable(valid):
            return False
        keep = np.flatnonzero(valid)
        a, b = np.take(a, keep, axis=0), np.take(b, keep, axis=0)
    clean = lambda x: np.where(np.isfinite(x), x, 1.0)  # noqa: E731
    size = max(float(clean(channel_max(np.abs(a))).mean()), float(clean(channel_max(np.abs(b))).mean()))
    diff = float(clean(channel_max(np.abs(a - b))).mean())
    return size >= RESPONDS and diff > DIFFER_RATIO * size


def observable(valid: np.ndarray) -> bool:
    """Whether enough pixels are left unsaturated (``valid``) to observe a response at all."""
    return bool(valid.sum() >= max(50, MIN_VALID * len(valid)))


def unsaturated(*colours: np.ndarray, index: np.ndarray) -> np.ndarray:
    """Pixels (of ``index``) where every given picture is below ``SATURATED`` in all rgb channels."""
    ok = np.ones(len(index), dtype=bool)
    for c in colours:
        # channel_max < SATURATED is "every channel below it" (a NaN channel fails both).
        ok &= channel_max(_rows(c, index)[:, :3]) < SATURATED
    return ok


def rgb_at(colour: np.ndarray, index: np.ndarray) -> np.ndarray:
    """The rgb (n, 3) of a picture at the compared pixels ``index`` (flat indices), in float64."""
    return _rows(colour, index)[:, :3].astype(np.float64)


def _rows(colour: np.ndarray, index: np.ndarray) -> np.ndarray:
    # Whole pixels gathered from the contiguous (H*W, C) view, the channels dropped after:
    # gathering from the rgb slice's strided view takes twice as long.
    return np.take(colour.reshape(-1, colour.shape[-1]), index, axis=0)
