"""Diagnosis by behaviour: probing, fitting and mistake families (docs/diagnosis.md).

The corpus under tests/submissions/corpus holds student-style shaders written
for it (three code styles, none patched from the references); each case
folder's expected.toml says which mistake ids explain it, and
tests/grading/test_corpus.py checks that every case gets one of them and no
failing check names anything else first.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from grader.diagnose import fitting, probing
from grader.io.labs import find_lab
from grader.model.scene import Light, Lighting, Material
from grader.model.request import GradingRequest

ROOT = Path(__file__).resolve().parents[2]
CORPUS = ROOT / "tests" / "submissions" / "corpus"


# The corpus cases themselves are run by tests/grading/test_corpus.py (one runner, one schema).


def test_probing_draws_nothing_for_a_passing_or_a_literal_catalogue_mistake(grading):
    correct = grading.grade(GradingRequest.of(find_lab("lighting-terms")), CORPUS / "correct-style-b-lighting-terms")
    assert correct.passed and not any("probe_renders" in c.metrics for c in correct.checks)
    literal = grading.grade(GradingRequest.of(find_lab("lighting-terms")), ROOT / "tests" / "submissions" / "independent"
                            / "half-vector-not-normalized")
    failed = [c for c in literal.checks if not c.passed]
    # Where the catalogue's mutant looks exactly like the picture nothing is probed.
    exact = [c for c in failed if c.metrics.get("probe_renders") == 0]
    assert exact and all(c.diagnoses[0].id == "half-vector-not-normalized" for c in exact)


def test_a_probe_whose_answer_is_decided_is_not_drawn(grading):
    """A picture saturated on all but a few pixels: no probe's render could leave enough of them
    to observe a response, so none is drawn, and nothing is said of what it responds to."""
    result = grading.grade(GradingRequest.of(find_lab("light-sources")), CORPUS / "exponent-quarter")
    [bright] = [c for c in result.checks if c.id == "robust-bright-lights"]
    assert not bright.passed and bright.metrics.get("probe_renders") == 0
    assert not any(f.kind == "input-sensitivity" for f in bright.findings)
    others = [c for c in result.checks if not c.passed and c.id != "robust-bright-lights"]
    assert any(c.metrics.get("probe_renders", 0) > 0 for c in others)  # the rest is probed as ever
    valid = np.zeros(1000, dtype=bool)
    valid[:199] = True
    assert not probing.observable(valid)
    valid[199] = True
    assert probing.observable(valid)  # 20 % of the compared pixels (and at least 50)


def test_a_reference_cannot_respond_to_a_must_not_respond_probe(grading):
    """The cross probes and a directional light's attenuation leave the reference's picture exactly unchanged."""
    state = grading.scene_state("directional-attenuation")
    program = grading.reference_program("phong")
    for term in ("diffuse", "specular", "full"):
        materials = state.materials(term)
        planned = [p for p in probing.plan_probes(state.scene.lighting, materials) if p.kind == "must-not-respond"]
        probes = planned + list(probing.cross_probes(state.scene.lighting, materials, term))
        assert probes
        base = state.renderer.render(program, materials=materials)
        for p in probes:
            changed = state.renderer.render(program, lighting=p.lighting, materials=list(p.materials))
            np.testing.assert_array_equal(changed.colour, base.colour, err_msg=f"{term} {p.id}")


# -- fitting, on synthetic geometry (pure NumPy) ------------------------------------------

def _sphere_points(n: int = 4000):
    """Eye-space points on the front half of a unit sphere at z = -3, with their normals."""
    rng = np.random.default_rng(0)
    v = rng.normal(size=(n, 3))
    v /= np.linalg.norm(v, axis=1, keepdims=True)
    v[:, 2] = np.abs(v[:, 2])
    return v + np.array([0.0, 0.0, -3.0]), v


def _geometry(lighting, material):
    P, N = _sphere_points()
    shape = (len(P), 1)
    position, normal = P.reshape(-1, 1, 3), N.reshape(-1, 1, 3)
    g = fitting.gather_geometry(position, normal, np.zeros(shape, dtype=np.int32), np.arange(len(P)),
                                lighting, [material])
    return g, fitting.lights_at(g, lighting)


MATERIAL = Material(ambient=(0.1, 0.1, 0.1, 1.0), diffuse=(0.4, 0.3, 0.2, 1.0), specular=(0.6, 0.6, 0.6, 1.0),
                    shininess=8.0)


def _student(g, lights, lighting, highlight):
    colour = fitting._global(g, lighting)
    for li in lights:
        colour = colour + fitting._contribution(li, np.where(li.n_dot_l > 0, highlight(li), 0.0), li.attenuation)
    return np.clip(colour, 0.0, 1.0)


def test_fit_names_a_fixed_exponent_and_tells_phong_from_blinn():
    lighting = Lighting(lights=(Light(diffuse=(1, 1, 1, 1), specular=(1, 1, 1, 1), position=(-1.0, 1.0, 1.2, 0.0)),),
                        global_ambient=(0.2, 0.2, 0.2, 1.0))
    g, lights = _geometry(lighting, MATERIAL)
    fixed = _student(g, lights, lighting, lambda li: li.n_dot_h ** 32.0)
    fits = {(f.model, f.viewer): f for f in fitting.fit_highlight(fixed, g, lights, lighting)}
    blinn = fits[("blinn", "infinite")]
    assert blinn.explains and abs(blinn.value("k") - 32.0) < 0.5 and blinn.value("shininess") == 8.0
    phong_picture = _student(g, lights, lighting, lambda li: li.r_dot_v ** 8.0)
    fits = {(f.model, f.viewer): f for f in fitting.fit_highlight(phong_picture, g, lights, lighting)}
    assert fits[("phong", "infinite")].explains and abs(fits[("phong", "infinite")].value("k") - 8.0) < 0.1
    assert fits[("phong", "infinite")].error <= 0.5 * fits[("blinn", "infinite")].error


def test_fit_recovers_attenuation_coefficients_and_a_missing_attenuation():
    light = Light(diffuse=(1.2, 1.2, 1.2, 1), position=(1.5, 1.0, 0.0, 1.0), constant_attenuation=1.0,
                  linear_attenuation=0.2, quadratic_attenuation=0.1)
    lighting = Lighting(lights=(light,), global_ambient=(0.1, 0.1, 0.1, 1.0))
    g, lights = _geometry(lighting, MATERIAL)
    li = lights[0]
    rest = fitting._global(g, lighting)
    B = fitting._contribution(li, np.where(li.n_dot_l > 0, li.n_dot_h ** 8.0, 0.0), np.ones(len(g.P)))
    linear_only = np.clip(rest + B / (1.0 + 0.2 * li.distance)[:, None], 0.0, 1.0)
    fit = next(f for f in fitting.fit_attenuation(linear_only, g, lights, lighting) if f.model == "inverse-quadratic")
    assert fit.explains
    assert abs(fit.value("c") - 1.0) < 0.02 and abs(fit.value("l") - 0.2) < 0.02 and abs(fit.value("q")) < 0.01
    unattenuated = np.clip(rest + B, 0.0, 1.0)
    const = next(f for f in fitting.fit_attenuation(unattenuated, g, lights, lighting) if f.model == "constant")
    assert const.explains and abs(const.value("a") - 1.0) < 1e-6


def test_a_fit_that_does_not_reproduce_the_picture_explains_nothing():
    lighting = Lighting(lights=(Light(diffuse=(1, 1, 1, 1), specular=(1, 1, 1, 1), position=(-1.0, 1.0, 1.2, 0.0)),))
    g, lights = _geometry(lighting, MATERIAL)
    # A highlight that no power of n.h or r.v makes: a hard-edged disc.
    disc = _student(g, lights, lighting, lambda li: (li.n_dot_h > 0.97).astype(float))
    assert not any(f.explains for f in fitting.fit_highlight(disc, g, lights, lighting))


def test_a_highlight_search_is_skipped_only_where_no_fit_could_explain(monkeypatch):
    """The bound that skips the exponent search (fitting._no_highlight_explains) is exact: on
    pictures that a highlight model reproduces it never fires, and wherever it fires the full
    search, run anyway, explains nothing."""
    lighting = Lighting(lights=(Light(diffuse=(1, 1, 1, 1), specular=(1, 1, 1, 1), position=(-1.0, 1.0, 1.2, 0.0)),),
                        global_ambient=(0.2, 0.2, 0.2, 1.0))
    g, lights = _geometry(lighting, MATERIAL)
    explained = [_student(g, lights, lighting, lambda li, k=k: li.n_dot_h ** k) for k in (2.0, 32.0, 200.0)]
    explained.append(_student(g, lights, lighting, lambda li: 0.5 * li.r_dot_v ** 8.0))
    rng = np.random.default_rng(7)
    base = _student(g, lights, lighting, lambda li: li.n_dot_h ** 8.0)
    # Wrong in other ways: a diffuse term of another colour, darker or brighter everywhere, noise.
    others = [np.clip(base * np.array([1.0, 0.7, 0.7]), 0, 1), np.clip(base - 0.05, 0, 1), np.clip(base + 0.05, 0, 1),
              np.clip(base + rng.normal(0, 0.02, base.shape), 0, 1), np.clip(base * 1.01, 0, 1),
              # brighter where lit, in red only: no multiple of the white highlight is that colour
              np.clip(base + 0.15 * np.maximum(lights[0].n_dot_l, 0.0)[:, None] * np.array([1.0, 0.0, 0.0]), 0, 1)]
    searched = fitting._no_highlight_explains
    fired = []
    for i, picture in enumerate(explained + others):
        # Whether the search was skipped: fit_highlight's result with the bound, then without it.
        calls = []
        monkeypatch.setattr(fitting, "_no_highlight_explains", lambda *a: calls.append(searched(*a)) or calls[-1])
        with_bound = fitting.fit_highlight(picture, g, lights, lighting)
        monkeypatch.setattr(fitting, "_no_highlight_explains", lambda *a: False)
        full = fitting.fit_highlight(picture, g, lights, lighting)
        fired.append(bool(calls and calls[0]))
        if i < len(explained):
            assert any(f.explains for f in full)  # a model reproduces it: the search must run
        if fired[-1]:
            assert with_bound == [] and not any(f.explains for f in full)
        else:
            assert with_bound == full
    assert not any(fired[:len(explained)]) and any(fired[len(explained):]) and fired[-1], fired


def test_the_colour_bound_is_below_every_multiple_of_the_light():
    """fitting._off_the_line never exceeds the clipped error of rest + t * w, whatever t (seeded)."""
    rng = np.random.default_rng(11)
    n = 20000
    rest, y = rng.uniform(-0.3, 1.3, (n, 3)), rng.uniform(-0.1, 0.995, (n, 3))
    w = rng.uniform(0.0, 1.0, (n, 3)) * (rng.random((n, 3)) > 0.2)  # some channels unlit
    bound = fitting._off_the_line(rest, y, w)
    assert bound.mean() > 0.05  # not vacuous on random pictures
    for t in np.concatenate([rng.normal(0.0, 3.0, 40), [0.0, 1e6, -1e6]]):
        error = np.abs(np.clip(rest + t * w, 0.0, 1.0) - y).max(axis=1)
        assert np.all(bound <= error), t


# -- probing, pure parts --------------------------------------------------------------------

def test_probes_are_planned_only_for_inputs_that_can_change_something():
    lighting = Lighting(lights=(Light(diffuse=(1, 1, 1, 1), position=(0.0, 0.0, 1.0, 0.0)),),
                        global_ambient=(0.0, 0.0, 0.0, 1.0))
    diffuse_only = Material(ambient=(0, 0, 0, 1), diffuse=(0.5, 0.5, 0.5, 1), specular=(0, 0, 0, 1))
    ids = {p.id for p in probing.plan_probes(lighting, [diffuse_only])}
    assert {"material.diffuse", "lights.diffuse", "lights.position", "directional.attenuation"} <= ids
    # Nothing the scene has at zero, no spot or point-light probes without such lights, and
    # Nmatrix only where the lab leaves it to the student.
    assert not ids & {"material.specular", "material.shininess", "globalAmbient", "lights.attenuation",
                      "lights.spotExponent", "Nmatrix"}
    assert "Nmatrix" in {p.id for p in probing.plan_probes(lighting, [diffuse_only], lab_provides_nmatrix=False)}


def test_an_observation_says_ignores_only_against_a_reference_that_responds():
    probe = probing.Probe("material.shininess", "material.shininess", ("material.shininess",), Lighting(), ())
    ref = np.full((100, 3), 10 / 255)
    assert probing.observe(probe, np.zeros((100, 3)), ref).ignores
    assert probing.observe(probe, None, ref, reads=False).ignores
    assert probing.observe(probe, ref * 1.1, ref).alike
    assert not probing.observe(probe, ref * 0.5, ref).ignores
    weak = np.full((100, 3), 0.5 / 255)  # under RESPONDS: no verdict either way
    assert not probing.observe(probe, np.zeros((100, 3)), weak).ignores
    extra = probing.observe(probe, ref, np.zeros((100, 3)))
    assert extra.responds_where_reference_cannot
    # A saturated picture tells nothing: too few unclamped pixels, no observation.
    assert probing.observe(probe, np.zeros((100, 3)), ref, valid=np.zeros(100, dtype=bool)) is None


def test_responses_differ_only_when_the_changes_clearly_differ():
    a = np.full((200, 3), 8 / 255)
    assert not probing.responses_differ(a, a * 0.9)
    assert probing.responses_differ(a, np.zeros_like(a))
    assert not probing.responses_differ(a * 0.01, np.zeros_like(a))  # neither responds
