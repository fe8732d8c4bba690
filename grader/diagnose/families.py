"""Mistake families, recognised from behaviour (probing, fitting) and the catalogue.

The catalogue names a mistake when the student's picture looks like one
literal mutant.  A *family* is the mistake whatever its code shape: "the
exponent is not the material's shininess" covers ``pow(n.h, 32.0)``, a
forgotten pow and an exponent times four; "a directional light is
attenuated" covers the distance to ``position.xyz`` and a distance of 1.
A family is named only when the evidence explains it:

- probing says what the picture responds to (diagnose/probing.py);
- fitting says which model reproduces the picture (diagnose/fitting.py), and
  a fit counts only when it *explains* the picture (``Fit.explains``);
- the catalogue's ranked mutants are kept unless behaviour contradicts them:
  grading/behaviour.py probes each one on the inputs its patches touch
  (``mutant_inputs``) and drops one whose picture responds unlike the
  student's; ``fit_contradictions`` and ``signature_contradictions`` rule out
  the few a fit or the program itself tells apart.

Plain observations ("your highlight does not change with the lights'
specular colour") are findings too, without a mistake name: they are true
and say where to look when no family explains the picture.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Optional

from ..model.message import N_, NOTHING, Message, joined, say
from .fitting import Fit, attenuation_formula
from .probing import RESPONDS, Observation

TERM_WORDS = {"specular": say("Your highlight"), "diffuse": say("Your diffuse term"),
              "ambient": say("Your ambient term"), "emission": say("Your emission term"), "full": say("Your picture")}
# The inputs a term's own picture must respond to.
OWN_INPUTS = {
    "ambient": ("material.ambient", "lights.ambient", "globalAmbient"),
    "diffuse": ("material.diffuse", "lights.diffuse"),
    "specular": ("material.specular", "lights.specular"),
    "emission": ("material.emission",),
}
# In any check: an input the reference responds to and the student's picture ignores names
# the term it belongs to as missing (unless a family above explains the picture better).
IGNORED_INPUT_FAMILIES = {
    "material.emission": "emission-missing",
    "globalAmbient": "ambient-missing-global",
    "lights.ambient": "ambient-missing-light",
}
# A mutant whose picture never reads Nmatrix explains nothing about a shader that does not
# read it either (probing Nmatrix means providing it, which changes no mutant).
NMATRIX_MUTANTS = ("normal-matrix-uniform-missing",)
_MISSING_WORDS = {
    "emission-missing": say("the material's emission is missing (it is added once, unaffected by any light)."),
    "ambient-missing-global": say("the global ambient term globalAmbient * material.ambient is missing."),
    "ambient-missing-light": say("each light's ambient term lights[i].ambient * material.ambient is missing."),
}
# An exponent or a coefficient "equals" the scene's within this relative margin.
SAME_VALUE = 0.1


@dataclass(frozen=True)
class Finding:
    """One thing found about a failing check, with the kinds of evidence behind it."""

    id: str  # a mistake (family) id, or "input-sensitivity" / "fitted-model" for a plain observation
    message: Message  # the sentence a student reads (model/message.py)
    evidence: tuple[str, ...]  # "probing", "fitting", "catalogue"
    names_mistake: bool = True
    figures: tuple[tuple[str, object], ...] = ()  # what was measured, for reports (JSON-able)


def _same(a: float, b: float) -> bool:
    return abs(a - b) <= SAME_VALUE * max(abs(b), 1e-9)


def _best(fits, part: str, model: Optional[str] = None, light: Optional[int] = None, viewer: Optional[str] = None):
    cands = [f for f in fits if f.part == part and (model is None or f.model == model)
             and (light is None or f.light == light) and (viewer is None or f.viewer == viewer) and f.explains]
    return min(cands, key=lambda f: f.error) if cands else None


def _highlight_family(obs: dict[str, Observation], fits: tuple[Fit, ...], local_viewer: bool) -> list[Finding]:
    scene_viewer = "local" if local_viewer else "infinite"
    best = _best(fits, "highlight")
    out = []
    if best is not None and best.viewer != scene_viewer:
        # The picture is explained only from the other viewer: no claim about the exponent.
        want = say("normalize(-P), the direction to the eye") if local_viewer else say("(0, 0, 1)")
        viewer = say("local") if best.viewer == "local" else say("infinite")
        return [Finding("viewer-mode-wrong", say("Your highlight is the one seen by a {viewer} viewer; this scene has "
                                                 "localViewer = {flag}, so v is {want}.", viewer=viewer,
                                                 flag=str(local_viewer).lower(), want=want), ("fitting",))]
    blinn = _best(fits, "highlight", "blinn", viewer=scene_viewer)
    phong = _best(fits, "highlight", "phong", viewer=scene_viewer)
    shin = obs.get("material.shininess")
    # Phong's (r.v)^k and Blinn's (n.h)^(about 4k) look alike near a highlight: Phong is named
    # only when it reproduces the picture at most half as far off as the best Blinn fit.
    if phong is not None and (blinn is None or phong.error <= 0.5 * blinn.error):
        k, s = phong.value("k"), phong.value("shininess")
        exponent = NOTHING if _same(k, s) else say(" (its exponent is {k:.3g}; the material's shininess is {s:.3g})",
                                                    k=k, s=s)
        out.append(Finding("specular-phong-reflect",
                           say("Your highlight falls off like Phong's (r . v)^{k:.3g}, not Blinn-Phong's "
                               "(n . h)^shininess{exponent}: use h = normalize(l + v) and pow(max(dot(n, h), 0), "
                               "material.shininess).", k=k, exponent=exponent), ("fitting",)))
        return out
    if shin is not None and shin.ignores:
        if blinn is not None and _same(blinn.value("k"), 1.0):
            out.append(Finding("shininess-ignored", say("Your highlight does not change with material.shininess and "
                                                        "falls off like (n . h)^1: raise it to the shininess, "
                                                        "pow(max(dot(n, h), 0), material.shininess)."),
                               ("probing", "fitting")))
        elif blinn is not None:
            out.append(Finding("shininess-fixed", say("Your highlight does not change with material.shininess and "
                                                      "falls off like (n . h)^{k:.3g}; the material's shininess is "
                                                      "{s:.3g}: use material.shininess as the exponent.",
                                                      k=blinn.value("k"), s=blinn.value("shininess")),
                               ("probing", "fitting")))
        else:
            # Without a fit the highlight may be missing altogether: the family needs the
            # highlight itself to respond to material.specular about as the reference's does.
            spec = obs.get("material.specular")
            if spec is not None and spec.reference_responds and spec.student >= 0.5 * spec.reference:
                out.append(Finding("shininess-fixed", say("Your highlight does not change with material.shininess: "
                                                          "the exponent must be material.shininess."), ("probing",)))
        return out
    responds = shin is not None and not shin.ignores and shin.student >= RESPONDS
    if responds and blinn is not None and not _same(blinn.value("k"), blinn.value("shininess")):
        out.append(Finding("shininess-scaled", say("Your highlight falls off like (n . h)^{k:.3g}; the material's "
                                                   "shininess is {s:.3g}: the exponent is material.shininess itself.",
                                                   k=blinn.value("k"), s=blinn.value("shininess")),
                           ("fitting", "probing")))
    return out


def _attenuation_family(obs: dict[str, Observation], fits: tuple[Fit, ...], lights, catalogue_ids) -> list[Finding]:
    out = []
    d = obs.get("directional.attenuation")
    if d is not None and d.responds_where_reference_cannot:
        how, evidence = NOTHING, ("probing",)
        for i, li in enumerate(lights):
            if li.kind != "directional":
                continue
            const = _best(fits, "attenuation", "constant", light=i)
            kc, kl, kq = li.constant_attenuation, li.linear_attenuation, li.quadratic_attenuation
            if const is not None and _same(const.value("a"), 1.0 / (kc + kl + kq)):
                how = say(" (light {i} is scaled by {a:.3g} = 1 / (kc + kl + kq) everywhere, as if it were at "
                          "distance 1)", i=i, a=const.value("a"))
                evidence = ("probing", "fitting")
                break
        out.append(Finding("attenuation-on-directional",
                           say("Your picture changes with the attenuation coefficients of a directional light{how}; "
                               "OpenGL attenuates only positional lights (position.w != 0): a directional light's "
                               "attenuation is 1.", how=how), evidence))
    a = obs.get("lights.attenuation")
    if a is not None and a.ignores:
        unattenuated = [f for f in fits if f.part == "attenuation" and f.model == "constant" and f.explains
                        and _same(f.value("a"), 1.0)]
        shaped = [f for f in fits if f.part == "attenuation" and f.model == "inverse-quadratic" and f.explains]
        if unattenuated or ("attenuation-missing" in catalogue_ids and not shaped):
            out.append(Finding("attenuation-missing", say("Your picture does not change with the attenuation "
                                                          "coefficients of the positional lights, and they are not "
                                                          "attenuated at all: multiply each one's contribution by "
                                                          "1 / (kc + kl*d + kq*d*d)."),
                               ("probing", "fitting") if unattenuated else ("probing",)))
        else:
            how = NOTHING
            if shaped:
                q = min(shaped, key=lambda f: f.error)
                how = say(" (light {i} falls off like {formula})", i=q.light,
                          formula=attenuation_formula(q.value("c"), q.value("l"), q.value("q")))
            out.append(Finding("attenuation-coefficients-ignored",
                               say("Your picture does not change with the attenuation coefficients of the positional "
                                   "lights{how}: the attenuation is 1 / (kc + kl*d + kq*d*d) with the light's own kc, "
                                   "kl and kq.", how=how),
                               ("probing", "fitting") if shaped else ("probing",)))
    elif a is not None:
        for i, li in enumerate(lights):
            if li.kind == "directional":
                continue
            q = _best(fits, "attenuation", "inverse-quadratic", light=i)
            want = (li.constant_attenuation, li.linear_attenuation, li.quadratic_attenuation)
            if q is None:
                continue
            got = (q.value("c"), q.value("l"), q.value("q"))
            size = max(max(abs(w) for w in want), 1e-9)
            # The light's own coefficients times one factor is the right fall-off with a light
            # of another strength (a wrong colour, say): not an attenuation of the wrong form.
            factor = sum(g * w for g, w in zip(got, want)) / max(sum(w * w for w in want), 1e-18)
            if all(abs(g - factor * w) <= SAME_VALUE * abs(factor * w) + 0.01 * abs(factor) * size
                   for g, w in zip(got, want)):
                continue
            out.append(Finding("attenuation-wrong-form",
                               say("Light {i} falls off like {got} in your picture; its attenuation is {want} "
                                   "(1 / (kc + kl*d + kq*d*d), d the distance to the light).", i=i,
                                   got=attenuation_formula(*got), want=attenuation_formula(*want)),
                               ("probing", "fitting")))
            break
    return out


# In a term check only that term's material colour is non-zero, so a picture that responds
# to another term's light colours (or globalAmbient, or the shininess) has that other term
# computed with this term's material colour.
LEAK_PROBES = {"lights.diffuse": "diffuse", "lights.specular": "specular", "lights.ambient": "ambient",
               "globalAmbient": "ambient", "material.shininess": "specular"}


def _leaks(term: str, obs: dict[str, Observation]) -> list[Finding]:
    """A term check's picture that responds to another term's inputs, which the reference cannot.

    Either that other term uses this term's material colour, or this term uses the other
    term's light colour: the term's own light colour tells them apart (alike: this term is
    right, so the other one leaks; ignored: this term uses the wrong light colour).  With
    neither, nothing is named.
    """
    if term not in ("ambient", "diffuse", "specular"):
        return []
    own_light = obs.get(f"lights.{term}")
    out, wrong_light = {}, []
    for probe, other in LEAK_PROBES.items():
        o = obs.get(probe)
        if other == term or o is None or not o.responds_where_reference_cannot:
            continue
        if own_light is not None and own_light.alike:
            out.setdefault(other, []).append(o.input)
        elif own_light is not None and own_light.ignores and probe == f"lights.{other}":
            wrong_light.append(other)
    found = [Finding(f"{other}-uses-material-{term}",
                     (say("With only material.{term} non-zero, your picture changes with {inputs}: your {other} term "
                          "uses material.{term}; it is material.{other} times the lights' {other} colour and "
                          "globalAmbient.", term=term, other=other, inputs=joined(inputs, N_(" and ")))
                      if other == "ambient" else
                      say("With only material.{term} non-zero, your picture changes with {inputs}: your {other} term "
                          "uses material.{term}; it is material.{other} times the lights' {other} colour.",
                          term=term, other=other, inputs=joined(inputs, N_(" and ")))), ("probing",))
             for other, inputs in out.items()]
    found += [Finding(f"{term}-uses-light-{other}",
                      say("{words} changes with the lights' {other} colour, not their {term} colour: it is "
                          "material.{term} times lights[i].{term}.", words=TERM_WORDS[term], other=other, term=term),
                      ("probing",))
              for other in wrong_light]
    return found


def recognise(term: str, observations: tuple[Observation, ...], fits: tuple[Fit, ...], lights,
              catalogue_ids: tuple[str, ...] = (), local_viewer: bool = False) -> tuple[Finding, ...]:
    """Families and plain observations for one failing check (``catalogue_ids``: what the catalogue ranked)."""
    obs = {o.probe: o for o in observations}
    words = TERM_WORDS.get(term, TERM_WORDS["full"])
    families: list[Finding] = []
    own = [obs[p] for p in OWN_INPUTS.get(term, ()) if p in obs]
    crossed = [o for o in observations if o.probe.startswith("cross.") and o.responds_where_reference_cannot]
    own_field = obs.get(f"material.{term}")
    if own_field is not None and own_field.ignores and crossed:
        for o in crossed:
            field = o.probe.removeprefix("cross.material.")
            families.append(Finding(f"{term}-uses-material-{field}",
                                    say("{words} changes with material.{field}, not material.{term}: the {term} "
                                        "term is material.{term} times the lights' {term} colour.", words=words,
                                        field=field, term=term), ("probing",)))
    elif own and all(o.ignores for o in own):
        inputs = joined([o.input for o in own], ", ")
        families.append(Finding(f"{term}-missing", say("{words} does not change with {inputs}: the {term} term is "
                                                       "missing (or multiplied by zero).", words=words, inputs=inputs,
                                                       term=term), ("probing",)))
    if term in ("specular", "full"):
        families += _highlight_family(obs, fits, local_viewer)
    families += _attenuation_family(obs, fits, lights, catalogue_ids)
    families += _leaks(term, obs)
    spot = obs.get("lights.spotExponent")
    if spot is not None and spot.ignores:
        families.append(Finding("spot-exponent-ignored", say("The spot exponent has no effect on your picture: inside "
                                                             "the cone the spot factor is "
                                                             "pow(max(dot(-l, spotDirection), 0), spotExponent)."),
                                ("probing",)))
    emission_att = obs.get("lights.attenuation")
    if term == "emission" and emission_att is not None and emission_att.responds_where_reference_cannot:
        families.append(Finding("emission-attenuated", say("Your emission changes with the lights' attenuation: "
                                                           "emission is added once, outside the light loop, and "
                                                           "never attenuated."),
                                ("probing",)))
    for field, other in (("diffuse", "specular"), ("specular", "diffuse")):
        m, li, whole = obs.get(f"material.{field}"), obs.get(f"lights.{field}"), obs.get(f"term.{field}")
        # A term lost to wrong normals or light vectors ignores its colours too: "missing" only
        # where the other term responds like the reference's (the geometry is right).
        confirmed = obs.get(f"term.{other}") is not None and obs[f"term.{other}"].alike
        if term == "full" and confirmed and ((whole is not None and whole.ignores)
                                             or (m is not None and li is not None and m.ignores and li.ignores)):
            families.append(Finding(f"{field}-missing", say("{words} does not change with material.{field} or the "
                                                            "lights' {field} colour: the {field} term is missing (or "
                                                            "multiplied by zero).", words=words, field=field),
                                    ("probing",)))
    for probe, fid in IGNORED_INPUT_FAMILIES.items():
        o = obs.get(probe)
        if o is not None and o.ignores and not any(f.id == f"{term}-missing" for f in families):
            families.append(Finding(fid, say("{words} does not change with {input}; the reference's does: {missing}",
                                             words=words, input=o.input, missing=_MISSING_WORDS[fid]), ("probing",)))
    nm = obs.get("Nmatrix")
    if nm is not None and nm.responds_where_reference_cannot:
        families.append(Finding("normal-matrix-uniform-missing", say(
            "Your shader reads Nmatrix, which this lab does not provide (it stays zero); your picture changes when it "
            "is given: derive the normal matrix in the shader, transpose(inverse(mat3(VMmatrix)))."), ("probing",)))
    # Several families from one probe would contradict each other; keep the first per id.
    seen, named = set(), []
    for f in families:
        if f.id not in seen:
            seen.add(f.id)
            named.append(f)
    plain = []
    explained = ({"material.shininess", "lights.attenuation", "lights.spotExponent", "directional.attenuation",
                  "Nmatrix", "term.diffuse", "term.specular"} | set(IGNORED_INPUT_FAMILIES) | set(LEAK_PROBES)
                 ) if named else set()
    for o in observations:
        if o.probe in explained or o.probe.startswith("cross.") or o.probe == "leak" or (
                named and o.probe in OWN_INPUTS.get(term, ())):
            continue
        figures = (("probe", o.probe), ("student_response", o.student), ("reference_response", o.reference))
        if o.ignores:
            plain.append(Finding("input-sensitivity", say("{words} does not change with {input}; the reference's does.",
                                                          words=words, input=o.input),
                                 ("probing",), False, figures))
        elif o.responds_where_reference_cannot:
            plain.append(Finding("input-sensitivity", say("{words} changes with {input}, which cannot change the "
                                                          "reference's.", words=words, input=o.input),
                                 ("probing",), False, figures))
    if not named:
        plain += _fitted_models(fits, local_viewer)
    return tuple(named + plain)


def _fitted_models(fits: tuple[Fit, ...], local_viewer: bool) -> list[Finding]:
    """The models that reproduce the picture, said plainly where no family is named from them."""
    out = []
    scene_viewer = "local" if local_viewer else "infinite"
    best = _best(fits, "highlight")
    if best is not None and best.viewer == scene_viewer:
        base = "n . h" if best.model == "blinn" else "r . v"
        out.append(Finding("fitted-model", say("Your highlight falls off like ({base})^{k:.3g}; the material's "
                                               "shininess is {s:.3g}.", base=base, k=best.value("k"),
                                               s=best.value("shininess")), ("fitting",), False,
                           tuple(best.parameters) + (("model", best.model), ("error", best.error))))
    for f in fits:
        if f.part == "attenuation" and f.model == "inverse-quadratic" and f.explains:
            out.append(Finding("fitted-model", say("Light {i} falls off like {formula} in your picture.", i=f.light,
                                                   formula=attenuation_formula(f.value("c"), f.value("l"), f.value("q"))),
                               ("fitting",),
                               False, tuple(f.parameters) + (("light", f.light), ("error", f.error))))
    return out


# The uniforms a catalogue patch mentions, as the probes that change them.
_PATCH_INPUTS = (
    ("material.ambient", "material.ambient"), ("material.diffuse", "material.diffuse"),
    ("material.specular", "material.specular"), ("material.emission", "material.emission"),
    ("material.shininess", "material.shininess"), ("].ambient", "lights.ambient"),
    ("].diffuse", "lights.diffuse"), ("].specular", "lights.specular"), ("globalAmbient", "globalAmbient"),
    ("spotExponent", "lights.spotExponent"), ("spotCutoff", "lights.spotCutoff"),
    ("Attenuation", "lights.attenuation"), ("localViewer", "localViewer"), ("].position", "lights.position"),
)


def mutant_inputs(mutant) -> tuple[str, ...]:
    """The probes of the inputs a catalogue mutant's patches touch (none for a ``use`` mutant).

    A ranked mutant that does not look exactly like the picture is checked on these: if it
    were the student's mistake, the student's picture would respond to them as the mutant's does.
    """
    text = " ".join(p.find + " " + p.replace for p in getattr(mutant, "patches", ()))
    return tuple(dict.fromkeys(probe for key, probe in _PATCH_INPUTS if key in text))


def signature_contradictions(obs: dict[str, Observation], catalogue_ids) -> tuple[str, ...]:
    """Catalogue ids ruled out without probing their pictures (see NMATRIX_MUTANTS)."""
    nm = obs.get("Nmatrix")
    if nm is None or nm.responds_where_reference_cannot:
        return ()
    return tuple(m for m in catalogue_ids if m in NMATRIX_MUTANTS)


# Catalogue mutants that are one model of the highlight; a fit that reproduces the picture
# clearly better with another model rules them out.
HIGHLIGHT_MUTANTS = ("specular-phong-reflect", "shininess-ignored")


def fit_contradictions(fits: tuple[Fit, ...], catalogue_ids, local_viewer: bool) -> tuple[str, ...]:
    scene_viewer = "local" if local_viewer else "infinite"
    blinn = _best(fits, "highlight", "blinn", viewer=scene_viewer)
    phong = _best(fits, "highlight", "phong", viewer=scene_viewer)
    out = []
    if "specular-phong-reflect" in catalogue_ids and blinn is not None and (
            phong is None or blinn.error <= 0.5 * phong.error):
        out.append("specular-phong-reflect")
    if "shininess-ignored" in catalogue_ids and blinn is not None and not _same(blinn.value("k"), 1.0):
        out.append("shininess-ignored")
    return tuple(out)
