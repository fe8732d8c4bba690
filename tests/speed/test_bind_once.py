"""A program already holding a draw's uniform values is not bound again (gl/render.py _bind_once),
and never draws with another draw's values: what it draws is what a fresh bind draws."""
from __future__ import annotations

from dataclasses import replace

import numpy as np

import grader.gl.render as render


def _counting(monkeypatch) -> list:
    calls = []
    real = render.bind

    def counted(program, profile, values):
        calls.append(program)
        return real(program, profile, values)

    monkeypatch.setattr(render, "bind", counted)
    return calls


def test_the_same_draw_again_writes_no_uniform_and_draws_the_same(grading, monkeypatch):
    state = grading.scene_state("sphere-directional")
    program = grading.reference_program("phong")
    materials = state.materials("full")
    first = state.renderer.render(program, materials=materials).colour
    calls = _counting(monkeypatch)
    again = state.renderer.render(program, materials=materials).colour
    assert calls == []  # bound by the first render, nothing written since
    assert np.array_equal(first, again)


def test_another_material_scene_or_lighting_in_between_is_bound_back(grading, monkeypatch):
    a = grading.scene_state("sphere-directional")
    b = grading.scene_state("sphere-point")
    program = grading.reference_program("phong")
    mats = a.materials("full")
    fresh = a.renderer.render(program, materials=mats).colour
    calls = _counting(monkeypatch)
    other = [replace(m, diffuse=(0.9, 0.1, 0.1, 1.0)) for m in mats]  # equal in kind, another object
    assert not np.array_equal(a.renderer.render(program, materials=other).colour, fresh)
    assert np.array_equal(a.renderer.render(program, materials=mats).colour, fresh)
    b.renderer.render(program, materials=b.materials("full"))  # the same program, another scene's uniforms
    assert np.array_equal(a.renderer.render(program, materials=mats).colour, fresh)
    dim = replace(a.scene.lighting, global_ambient=(0.0, 0.0, 0.0, 1.0))
    assert not np.array_equal(a.renderer.render(program, lighting=dim, materials=mats).colour, fresh)
    assert np.array_equal(a.renderer.render(program, materials=mats).colour, fresh)
    assert len(calls) == 6  # each change of material, scene or lighting, and each way back
