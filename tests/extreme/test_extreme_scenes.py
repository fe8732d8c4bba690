"""Every extreme scene rendered with the reference and compared with the float64 oracle.

Phong: the probe gives what phong.frag receives, the oracle evaluates the
equation there (grader.compare.oracle.shade, interpolated_normals=True).
Gouraud and flat: the oracle lights every triangle corner and the grader's
vertex_colour program rasterises the colours like the reference does.  Outside
the don't-care set (docs/extreme.md) they must agree within TOLERANCE, or
within the float32 bound of a shininess above 128 (see ``tolerance``).
"""
from __future__ import annotations

import numpy as np
import pytest

from grader.compare.masks import NEAR_UNDEFINED_EPS
from grader.io.meshes import build_mesh

from grader.io.scenes import list_scenes

EXTREME = list_scenes("extreme")

TOLERANCE = 1e-4  # float32 shader arithmetic against float64; measured maxima are below 2e-5
U = 2.0 ** -24  # float32 unit roundoff
# Scenes whose equation GLSL leaves undefined everywhere (every pixel is don't-care).
ALL_UNDEFINED = {"attenuation-zero"}


def tolerance(scene) -> float:
    """TOLERANCE, plus the float32 bound of pow(n.h, s): d(x^s) <= s * dx with dx <= 4u.

    n.h comes from two renormalised float32 vectors (about 4 roundings), and
    pow multiplies its error by the shininess: for s = 10000 and a specular
    colour of 0.77 that is 1.8e-3 (measured: 5.7e-4).  For s <= 128 it adds
    at most 3e-5.
    """
    worst = 0.0
    for obj in scene.objects:
        spec = max((np.multiply(obj.material.specular[:3], light.specular[:3]).max()
                    for light in scene.lighting.lights), default=0.0)
        worst = max(worst, obj.material.shininess * spec)
    return TOLERANCE + 4.0 * U * worst


def test_the_extreme_set_has_at_least_12_described_scenes(extreme):
    assert len(EXTREME) >= 12
    for path in EXTREME:
        scene = extreme.scene(path)
        assert len(scene.description.split()) >= 25, f"{path.stem}: say what it stresses"
        assert "extreme" in scene.tags


def _scenes(extreme):
    return {p.stem: extreme.scene(p) for p in EXTREME}


def test_the_set_covers_every_condition_of_the_issue(extreme):
    """Each stress condition is present in the scene data, not only in a description."""
    scenes = _scenes(extreme)
    lights = [(n, l) for n, s in scenes.items() for l in s.lighting.lights]
    materials = [o.material for s in scenes.values() for o in s.objects]
    shininess = {m.shininess for m in materials if max(m.specular[:3]) > 0}
    assert {0.0, 1.0, 10000.0} <= shininess
    spots = [l for _, l in lights if l.kind == "spot"]
    assert {0.0, 90.0} <= {l.spot_cutoff for l in spots}
    assert {0.0, 128.0} <= {l.spot_exponent for l in spots}
    atts = [(l.constant_attenuation, l.linear_attenuation, l.quadratic_attenuation) for _, l in lights
            if l.kind != "directional"]
    assert (0.0, 0.0, 0.0) in atts
    assert max(max(a) for a in atts) >= 1e6 and min(a[0] for a in atts if a[0] > 0) <= 1e-6
    assert max(max(l.diffuse[:3]) for _, l in lights) >= 10.0  # far brighter than 1
    scales = [o.transform.scale for s in scenes.values() for o in s.objects]
    assert any(min(map(abs, sc)) <= 1e-4 and max(map(abs, sc)) >= 1e4 and 1.0 in sc for sc in scales)
    assert any(np.prod(sc) < 0 for sc in scales)  # mirrored
    assert any(max(map(abs, sc)) <= 1e-3 for sc in scales) and any(min(map(abs, sc)) >= 1e4 for sc in scales)
    # a directional light straight away from the infinite viewer (l + v = 0), n.l = 1e-4 grazing
    eye_dirs = [np.asarray(l.position[:3]) / np.linalg.norm(l.position[:3]) for n, l in lights
                if l.kind == "directional" and not scenes[n].lighting.local_viewer]
    assert any(np.allclose(d, (0.0, 0.0, -1.0)) for d in eye_dirs)
    floor_normals = {n: s for n, s in scenes.items() if n == "grazing-light"}
    for s in floor_normals.values():
        from grader.model import matrices
        up = matrices.view_matrix(s.camera)[:3, :3] @ (0.0, 1.0, 0.0)
        l0 = np.asarray(s.lighting.lights[0].position[:3])
        assert 5e-5 < float(up @ l0 / np.linalg.norm(l0)) < 2e-4
    # mesh data: zero-length normals and zero-area triangles in a triangle soup
    soups = [build_mesh(o) for s in scenes.values() for o in s.objects]
    assert any((np.linalg.norm(m.normals, axis=1) == 0).any() for m in soups)
    def zero_area(m):
        p = m.positions.reshape(-1, 3, 3).astype(np.float64)
        return (np.linalg.norm(np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]), axis=1) == 0).sum()
    assert any(zero_area(m) >= 3 for m in soups)


def test_scenes_warn_where_opengl_leaves_the_result_undefined(extreme):
    expected = {
        "attenuation-zero": "all attenuation coefficients are 0",
        "shininess-10000": "> 128",
        "light-behind": "l + v = 0",
        "broken-mesh": "normalize(0)",
        "spot-cutoffs": "cone edge passes through 1 vertex",  # cutoff 0 straight above a vertex
        "spot-edge-at-vertex": "cone edge passes through 4 vertices",
    }
    for path in EXTREME:
        got = " | ".join(extreme.warnings(path))
        if path.stem in expected:
            assert expected[path.stem] in got, f"{path.stem}: {got!r}"
        else:
            assert not got, f"{path.stem} warns unexpectedly: {got}"


def test_phong_reference_matches_the_oracle(extreme_path, extreme):
    scene = extreme.scene(extreme_path)
    reference = extreme.reference(extreme_path, "phong")
    probe = extreme.probe(extreme_path)
    assert np.array_equal(probe.coverage, reference.coverage)
    covered = reference.coverage
    assert covered.sum() > 0.1 * covered.size, "the scene's objects barely show"
    assert np.isfinite(reference.colour[covered]).all(), "the reference is not finite"
    oracle = extreme.pixel_oracle(extreme_path)
    compared = covered & ~oracle.dont_care
    assert np.isfinite(oracle.colour[compared]).all(), "the oracle is not finite outside don't-care"
    error = np.abs(reference.colour.astype(np.float64) - oracle.colour).max(axis=-1)
    worst = float(error[compared].max()) if compared.any() else 0.0
    tol = tolerance(scene)
    y, x = np.unravel_index(np.argmax(np.where(compared, error, -1.0)), error.shape)
    assert worst <= tol, (f"{scene.name}: Phong reference off the oracle by {worst:.3g} > {tol:.3g} at "
                          f"(x={x}, y={y}): {reference.colour[y, x]} vs {oracle.colour[y, x]}; "
                          f"don't-care {oracle.reasons}")
    if scene.name in ALL_UNDEFINED:
        assert not compared.any() and oracle.reasons["undefined"] >= covered.sum()
    else:
        assert compared.sum() > 0.6 * covered.sum(), f"don't-care takes most of {scene.name}: {oracle.reasons}"


@pytest.mark.parametrize("shading", ["gouraud", "flat"])
def test_per_vertex_reference_matches_the_oracle(extreme_path, shading, extreme):
    flat = shading == "flat"
    scene = extreme.scene(extreme_path)
    reference = extreme.reference(extreme_path, shading)
    covered = reference.coverage
    assert np.isfinite(reference.colour[covered]).all(), "the reference is not finite"
    oracle = extreme.vertex_oracle(extreme_path)
    # undefined corners are don't-care; give them a finite stand-in so nothing NaN is drawn
    image = extreme.renderer(extreme_path).render_vertex_colours(
        [np.nan_to_num(c, nan=0.0, posinf=1.0, neginf=0.0) for c in oracle.colours], flat)
    assert np.array_equal(image.coverage, covered)
    dont_care, reasons = extreme.triangle_dont_care(extreme_path, flat)
    compared = covered & ~dont_care
    error = np.abs(reference.colour.astype(np.float64) - image.colour.astype(np.float64)).max(axis=-1)
    worst = float(error[compared].max()) if compared.any() else 0.0
    tol = tolerance(scene)
    assert worst <= tol, f"{scene.name} {shading}: off the per-vertex oracle by {worst:.3g} > {tol:.3g}; {reasons}"
    if scene.name not in ALL_UNDEFINED:
        assert compared.sum() > 0.4 * covered.sum(), f"don't-care takes most of {scene.name}: {reasons}"


def test_the_dont_care_rules_fire_where_the_scene_says(extreme):
    """Each near-undefined condition is found by the reference's own decision variables."""
    by_name = {p.stem: p for p in EXTREME}
    ho = extreme.pixel_oracle(by_name["half-vector-vanishes"])
    assert ho.reasons["near-undefined"] > 0  # |l + v| -> 0 around the point behind the floor
    lo = extreme.pixel_oracle(by_name["light-on-surface"])
    assert lo.reasons["near-undefined"] > 0  # d -> 0 around the light on the floor
    assert (extreme.pixel_oracle(by_name["broken-mesh"]).reasons["undefined"] > 0)  # normalize(0) interpolated
    bo = extreme.vertex_oracle(by_name["broken-mesh"])
    assert bo.corner_reasons[0]["undefined"].sum() >= 3 * 6  # the zero normals' corners
    assert extreme.degenerate(by_name["broken-mesh"])[0].sum() == 5  # the five zero-area triangles
    for p in EXTREME:  # elsewhere only sub-rounding slivers of the 1e4-long board, covering almost nothing
        if p.stem != "broken-mesh":
            assert extreme.pixel_oracle(p).reasons["degenerate"] <= 0.01 * extreme.probe(p).coverage.sum(), p.stem
    vo = extreme.vertex_oracle(by_name["light-on-surface"])
    assert vo.corner_reasons[0]["undefined"].any()  # the floor vertex under the light: d = 0 exactly
    so = extreme.pixel_oracle(by_name["spot-cutoffs"])
    assert so.reasons["cone-edge"] > 0
    eo = extreme.vertex_oracle(by_name["spot-edge-at-vertex"])
    assert eo.corner_reasons[0]["cone-edge"].sum() >= 8 * 3  # corners on the cone edges
    # the domes: interpolated normals get short; the centre of the left one is exactly 0
    probe = extreme.probe(by_name["normals-cancel"])
    lengths = np.linalg.norm(probe.normal[probe.coverage], axis=-1)
    assert lengths.min() < 0.05 and NEAR_UNDEFINED_EPS < lengths.min()
