"""Hypothesis draws random scenes (lights of each type, materials, transforms in
sane and extreme ranges, scene units from 1e-3 to 1e4) and checks the Phong and
Gouraud references against the float64 oracle outside the don't-care set.

Deterministic (derandomize=True) and small (64 x 64, 40 examples) so CI is
reproducible and quick; a failure prints the drawn Scene.
"""
from __future__ import annotations

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from grader.compare.masks import CONE_EPS, TERMINATOR_EPS, degenerate_triangles
from grader.compare.oracle import shade
from grader.compare.probe_oracle import corner_dont_care, degenerate_by_object, eye_corners, shade_probe
from grader.gl.render import SceneRenderer
from grader.model import matrices
from grader.model.scene import Camera, Light, Lighting, Material, MeshSpec, Scene, SceneObject, Transform


SIZE = 64
U = 2.0 ** -24

unit = st.floats(0.0, 1.0)
colour = st.tuples(unit, unit, unit).map(lambda c: (*c, 1.0))
bright = st.one_of(colour, st.tuples(*[st.floats(0.0, 50.0)] * 3).map(lambda c: (*c, 1.0)))
direction = st.tuples(*[st.floats(-1.0, 1.0)] * 3).filter(lambda v: np.linalg.norm(v) > 0.2)


@st.composite
def lights(draw, units: float):
    kind = draw(st.sampled_from(["directional", "point", "spot"]))
    kw = dict(ambient=draw(colour), diffuse=draw(bright), specular=draw(bright))
    if kind == "directional":
        return Light(position=(*draw(direction), 0.0), **kw)
    pos = np.array(draw(direction)) * draw(st.floats(1.5, 4.0)) * units
    kc = draw(st.sampled_from([1.0, 1e-3, 0.0]))
    kl = draw(st.sampled_from([0.0, 0.3, 1e3])) / units
    kq = draw(st.sampled_from([0.0, 0.1, 1e6])) / units ** 2
    if kc == kl == kq == 0.0:
        kc = 1.0
    kw.update(position=(*pos, 1.0), constant_attenuation=kc, linear_attenuation=kl, quadratic_attenuation=kq)
    if kind == "spot":
        cutoff = draw(st.one_of(st.sampled_from([0.0, 90.0]), st.floats(1.0, 89.0)))
        exponent = draw(st.one_of(st.sampled_from([0.0, 128.0]), st.floats(0.0, 128.0)))
        towards_centre = -pos / np.linalg.norm(pos) + 0.3 * np.array(draw(direction))
        kw.update(spot_cutoff=cutoff, spot_exponent=exponent, spot_direction=tuple(towards_centre))
    return Light(**kw)


@st.composite
def scenes(draw):
    units = 10.0 ** draw(st.sampled_from([-3, 0, 0, 0, 4]))
    kind = draw(st.sampled_from(["sane", "extreme"]))
    if kind == "sane":
        scale = draw(st.tuples(*[st.floats(0.5, 1.5)] * 3))
    else:  # flattening ratios up to 1e-3 : 1 : 1e3 around the unit size
        scale = tuple(10.0 ** draw(st.floats(-3.0, 0.3)) if i == draw(st.integers(0, 2)) else 1.0
                      for i in range(3))
    signs = draw(st.tuples(*[st.sampled_from([1.0, -1.0])] * 3))
    scale = tuple(s * g * units for s, g in zip(scale, signs))
    rotations = tuple((draw(direction), draw(st.floats(-180.0, 180.0))) for _ in range(draw(st.integers(0, 2))))
    mesh = draw(st.sampled_from([
        MeshSpec("icosphere", (("subdivisions", 3),)),
        MeshSpec("torus", (("major_radius", 1.0), ("minor_radius", 0.4), ("major_sections", 24),
                           ("minor_sections", 12))),
        MeshSpec("plane", (("size", 2.0), ("subdivisions", 6))),
        MeshSpec("uv_sphere", (("count", (10, 10)),), normals="faceted"),
    ]))
    shininess = draw(st.one_of(st.sampled_from([0.0, 1.0, 128.0, 1000.0]), st.floats(1.0, 128.0)))
    material = Material(ambient=draw(colour), diffuse=draw(colour), specular=draw(colour),
                        emission=draw(st.sampled_from([(0.0, 0.0, 0.0, 1.0), (0.1, 0.05, 0.0, 1.0)])),
                        shininess=shininess)
    lighting = Lighting(lights=tuple(draw(st.lists(lights(units), min_size=1, max_size=3))),
                        global_ambient=draw(colour), local_viewer=draw(st.booleans()))
    camera = Camera(eye=(0.0, 1.0 * units, 4.0 * units), target=(0.0, 0.0, 0.0), near=0.5 * units,
                    far=20.0 * units)
    obj = SceneObject("thing", mesh, Transform(rotations=rotations, scale=scale), material)
    return Scene(name="random", description="drawn by hypothesis", camera=camera, width=SIZE, height=SIZE,
                 objects=(obj,), lighting=lighting)


def tolerance(scene) -> float:
    worst = max(np.multiply(scene.objects[0].material.specular[:3], l.specular[:3]).max()
                for l in scene.lighting.lights) * scene.objects[0].material.shininess
    return 1e-4 + 4.0 * U * worst


@settings(max_examples=40, deadline=None, derandomize=True, print_blob=True,
          suppress_health_check=[HealthCheck.too_slow])
@given(scene=scenes())
def test_random_scenes_reference_matches_oracle(extreme, scene):
    renderer = SceneRenderer(extreme.ctx, scene)
    try:
        phong = renderer.render(extreme.program("phong"))
        gouraud = renderer.render(extreme.program("gouraud"))
        probe = renderer.probe()
        covered = phong.coverage
        assert np.isfinite(phong.colour[covered]).all() and np.isfinite(gouraud.colour[covered]).all()
        up = extreme.as_uploaded(scene)
        obj = up.objects[0]
        tol = tolerance(scene)

        # Phong, per pixel
        oracle = shade_probe(probe, up, degenerate_by_object(renderer.meshes, renderer.view_model))
        compared = covered & ~oracle.dont_care
        expected = oracle.colour
        err = np.abs(phong.colour.astype(np.float64) - expected).max(axis=-1)[compared]
        assert err.size == 0 or err.max() <= tol, f"phong off the oracle by {err.max():.3g} > {tol:.3g}"

        # Gouraud, per vertex, rasterised by the grader's vertex_colour program
        soup, vm = renderer.meshes[0], renderer.view_model[0]
        P = eye_corners(soup.positions, vm)
        N = soup.normals.astype(np.float64) @ matrices.normal_matrix(vm).T
        v = shade(P, N, up.lighting, obj.material)
        corner = (v.terminator < TERMINATOR_EPS) | (v.cone_edge < CONE_EPS) | v.undefined
        image = renderer.render_vertex_colours([np.nan_to_num(v.colour)], flat=False)
        tri_dc, _ = corner_dont_care(probe, [{"decision": corner, "degenerate": np.repeat(degenerate_triangles(P), 3)}],
                                     flat=False)
        compared = covered & ~tri_dc
        err = np.abs(gouraud.colour.astype(np.float64) - image.colour).max(axis=-1)[compared]
        assert err.size == 0 or err.max() <= tol, f"gouraud off the oracle by {err.max():.3g} > {tol:.3g}"
    finally:
        # Unbind the renderer's framebuffer first: moderngl re-binds the "current" one
        # when the next renderer makes its framebuffers, and a deleted name is
        # GL_INVALID_OPERATION (release() does it too now: docs/extreme.md, "left out").
        extreme.ctx.detect_framebuffer(0).use()
        renderer.release()
