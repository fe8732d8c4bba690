"""Reference Gouraud and flat shading vs Mesa's own fixed-function lighting (docs/oracles.md).

Mesa's compatibility profile still implements OpenGL 2.1's glLight /
glMaterial pipeline; fixed_function.py (beside this file) draws every scene with it in a
spawned child process.  The references must agree within 1/255 everywhere
except on documented don't-care pixels, all found from the float64
per-vertex decision variables (as in test_per_vertex):

- triangles with a corner near the terminator or a spot cone's edge, or
  where the value is undefined (pow(0, 0), normalize(0)).  Mesa's own
  deviations all fall inside that set, which the test checks: Mesa gives 1
  for 0^0 (shininess 0 where n.h <= 0, spot exponent 0) where llvmpipe's GLSL
  pow(0, y) gives 0; Mesa's cone test is strict (s > cos cutoff) and clamps
  the cutoff cosine at 0.
- Where the two pipelines' vertex transforms round differently, a pixel on a
  triangle edge may be given to the neighbouring triangle: on the
  reference's 1-pixel edge band a pixel may match any reference pixel of its
  3x3 neighbourhood, and coverage may differ only on the silhouette band.

Besides the scene files, three in-memory variants reach the corners the
files do not: shininess 0 with specular (the lecture's default material)
under every kind of light, where Mesa has a bug that fixed_function works
around (checked here to be still needed and to work), shininess 0 under a
directional light only (Mesa's own 0^0 = 1 path, no workaround), and a spot
with exponent 0 and cutoff 90 (pow(s, 0) and the clamped cutoff cosine).
"""
from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from grader.compare.masks import edge_band, neighbourhood
from fixed_function import SHADINGS, mesa_zero_shininess_bug, render_many, unsupported_reason
from grader.io.locations import scenes_dir
from grader.io.scenes import load_materials
from grader.model import matrices

TOLERANCE = 1.0 / 255.0


def mesa_deviations(vs, lighting, material) -> np.ndarray:
    """Corners where Mesa's fixed function may legitimately differ from the references (see module doc)."""
    P, n = vs.P, vs.N
    v = -P / np.linalg.norm(P, axis=1, keepdims=True) if lighting.local_viewer else np.array([0.0, 0.0, 1.0])
    out = np.zeros(len(P), dtype=bool)
    has_specular = np.any(np.asarray(material.specular[:3]) > 0.0)
    for light in lighting.lights:
        pos = np.asarray(light.position, dtype=np.float64)
        l = pos[:3] / pos[3] - P if pos[3] != 0.0 else np.broadcast_to(pos[:3], P.shape)
        l = l / np.linalg.norm(l, axis=1, keepdims=True)
        lit = np.ones(len(P), dtype=bool)
        if light.spot_cutoff != 180.0:
            d = np.asarray(light.spot_direction, dtype=np.float64)
            s = -l @ (d / np.linalg.norm(d))
            cos_cut = np.cos(np.radians(light.spot_cutoff))
            # The reference keeps s >= cos (the float32 cosine, which is slightly
            # negative for 90 degrees); Mesa keeps s > max(cos, 0).  They differ
            # only between those two thresholds (widened by float32 rounding).
            cos32 = float(np.cos(np.radians(np.float32(light.spot_cutoff), dtype=np.float32)))
            lo, hi = sorted((cos32, max(cos32, 0.0)))
            out |= (s >= min(lo, cos_cut) - 1e-6) & (s <= max(hi, cos_cut) + 1e-6)
            lit = s >= cos_cut
            if light.spot_exponent == 0.0:  # pow(0, 0) in the spot factor
                out |= lit & (s <= 0.0)
        if material.shininess == 0.0 and has_specular and np.any(np.asarray(light.specular[:3]) > 0.0):
            h = l + v
            h = h / np.linalg.norm(h, axis=1, keepdims=True)
            facing = np.einsum("ij,ij->i", n, l) > 0.0
            out |= lit & facing & (np.einsum("ij,ij->i", n, h) <= 0.0)
    return out


def neighbourhood_error(image: np.ndarray, reference: np.ndarray) -> np.ndarray:
    """Per pixel, the smallest max-channel difference to any reference pixel of its 3x3 neighbourhood."""
    h, w = reference.shape[:2]
    padded = np.pad(reference, ((1, 1), (1, 1), (0, 0)), mode="edge")
    best = np.full((h, w), np.inf)
    for dy in range(3):
        for dx in range(3):
            best = np.minimum(best, np.abs(image - padded[dy:dy + h, dx:dx + w]).max(axis=-1))
    return best


def compare_with_mesa(key, shading, mesa, scene_cache, artifacts, figures, oracle: str):
    """Assert Mesa's image ``mesa`` matches the reference ``shading`` render of scene ``key``."""
    flat = shading == "flat"
    scene = scene_cache.scene(key)
    reference = scene_cache.reference(key, shading)
    probe = scene_cache.probe(key)

    # Mesa's own deviations must all be inside the per-vertex don't-care set.
    for obj, vs in zip(scene.objects, scene_cache.vertex_shading(key)):
        outside = mesa_deviations(vs, scene.lighting, obj.material) & ~vs.near_boundary
        assert not outside.any(), (f"{scene.name}: object {obj.name!r} has {int(outside.sum())} corners where "
                                   "Mesa may deviate but the oracle's decision variables do not say so")

    covered = reference.coverage
    mesa_covered = mesa.depth < 1.0
    silhouette = neighbourhood(probe.object_id, np.max) != neighbourhood(probe.object_id, np.min)
    coverage_diff = mesa_covered != covered
    dont_care, reasons = scene_cache.triangle_dont_care(key, flat)
    both = covered & mesa_covered
    compared = both & ~dont_care
    band = edge_band(probe.object_id, probe.primitive_id)
    error = np.abs(mesa.colour.astype(np.float64) - reference.colour).max(axis=-1)
    error[~both] = 0.0
    relieved = np.where(band, np.minimum(error, neighbourhood_error(mesa.colour, reference.colour)), error)
    worst = float(error[compared].max()) if compared.any() else 0.0
    worst_relieved = float(relieved[compared].max()) if compared.any() else 0.0
    needed_band = int((compared & (error > TOLERANCE) & (relieved <= TOLERANCE)).sum())
    depth_diff = float(np.abs(mesa.depth - reference.depth)[both].max()) if both.any() else 0.0
    figures(oracle, scene.name, max_diff=worst,
            max_diff_incl_dont_care=float(error[both].max()) if both.any() else 0.0,
            max_window_depth_diff=depth_diff, coverage_diff=int(coverage_diff.sum()),
            band_pixels_needing_3x3=needed_band, compared=int(compared.sum()),
            dont_care=int((dont_care & both).sum()), **{f"dc_{k}": v for k, v in reasons.items()})

    artifacts.add("reference", reference.colour)
    artifacts.add("mesa_fixed_function", mesa.colour)
    artifacts.error_image("error", relieved, TOLERANCE, compared)
    artifacts.add("dont_care", dont_care.astype(np.float32))
    assert not (coverage_diff & ~silhouette).any(), (
        f"{scene.name} ({shading}): Mesa and the reference cover different pixels off the silhouette band "
        f"({int((coverage_diff & ~silhouette).sum())} pixels); images in {artifacts.folder}")
    y, x = np.unravel_index(np.argmax(np.where(compared, relieved, -1.0)), error.shape)
    assert worst_relieved <= TOLERANCE, (
        f"{scene.name} ({shading}): Mesa's fixed function ({mesa.renderer}) differs from the reference by up "
        f"to {worst_relieved:.3g} (> 1/255) on {int((relieved[compared] > TOLERANCE).sum())} of "
        f"{int(compared.sum())} compared pixels; worst at (x={x}, y={y}): reference "
        f"{reference.colour[y, x].tolist()} Mesa {mesa.colour[y, x].tolist()}; images in {artifacts.folder}")


# -- the scene files -------------------------------------------------------------
@pytest.mark.parametrize("shading", SHADINGS)
def test_fixed_function_matches_reference(scene_path, shading, scene_cache, fixed_function_images,
                                          artifacts, figures):
    scene = scene_cache.scene(scene_path)
    reason = unsupported_reason(scene)
    if reason:
        pytest.skip(f"fixed function cannot draw {scene.name}: {reason}")
    if isinstance(fixed_function_images, Exception):
        raise fixed_function_images
    compare_with_mesa(scene_path, shading, fixed_function_images[(scene_path, shading)], scene_cache,
                      artifacts, figures, f"fixed-function-{shading}")


# -- in-memory variants for the equation's corners ------------------------------------
def _variants(scene_cache) -> dict[str, object]:
    lecture = load_materials()["lecture_default"]  # specular 1, shininess 0
    multi = scene_cache.scene(scenes_dir() / "multi-light.toml")
    ball = scene_cache.scene(scenes_dir() / "sphere-directional.toml")
    # A spot with exponent 0 and cutoff 90 whose cone boundary (the plane through the
    # light perpendicular to its direction) passes through the ball's centre.
    spot = next(i for i, light in enumerate(multi.lighting.lights) if light.kind == "spot")
    lights = list(multi.lighting.lights)
    at = np.asarray(lights[spot].position[:3])
    centre = (matrices.view_matrix(multi.camera) @ [0.0, 0.0, 0.0, 1.0])[:3]
    direction = np.cross(centre - at, [1.0, 0.0, 0.0])
    lights[spot] = dataclasses.replace(lights[spot], spot_exponent=0.0, spot_cutoff=90.0,
                                       spot_direction=tuple(float(c) for c in direction))
    return {
        "multi-light+shininess0": dataclasses.replace(
            multi, name="multi-light+shininess0",
            objects=tuple(dataclasses.replace(o, material=lecture) for o in multi.objects)),
        "sphere-directional+shininess0": dataclasses.replace(
            ball, name="sphere-directional+shininess0",
            objects=tuple(dataclasses.replace(o, material=lecture) for o in ball.objects)),
        "multi-light+spot-exponent0-cutoff90": dataclasses.replace(
            multi, name="multi-light+spot-exponent0-cutoff90",
            lighting=dataclasses.replace(multi.lighting, lights=tuple(lights))),
    }


VARIANTS = ("multi-light+shininess0", "sphere-directional+shininess0", "multi-light+spot-exponent0-cutoff90")
BUG_VARIANT = "multi-light+shininess0"


@pytest.fixture(scope="module")
def variant_images(scene_cache):
    """{(variant, shading): image} with the workaround, plus (BUG_VARIANT, "no-workaround"), one child."""
    variants = {key: scene_cache.register(f"variant:{key}", scene) for key, scene in _variants(scene_cache).items()}
    keys = [(k, s) for k in VARIANTS for s in SHADINGS] + [(BUG_VARIANT, "no-workaround")]
    jobs = [(scene_cache.scene(variants[k]), s, True) for k in VARIANTS for s in SHADINGS]
    jobs.append((scene_cache.scene(variants[BUG_VARIANT]), "gouraud", False))
    return variants, dict(zip(keys, render_many(jobs)))


@pytest.mark.parametrize("shading", SHADINGS)
@pytest.mark.parametrize("variant", VARIANTS)
def test_fixed_function_matches_reference_on_variants(variant, shading, scene_cache, variant_images,
                                                      artifacts, figures):
    keys, images = variant_images
    compare_with_mesa(keys[variant], shading, images[(variant, shading)], scene_cache, artifacts, figures,
                      f"fixed-function-{shading}")


def test_mesa_zero_shininess_workaround_is_needed(scene_cache, variant_images, figures):
    """Without the workaround Mesa's specular is (n.l)^(n.l) under attenuated and spot lights."""
    keys, images = variant_images
    key = keys[BUG_VARIANT]
    scene = scene_cache.scene(key)
    assert any(mesa_zero_shininess_bug(o.material, scene.lighting) for o in scene.objects)
    reference = scene_cache.reference(key, "gouraud")
    dont_care, _ = scene_cache.triangle_dont_care(key, flat=False)
    mesa = images[(BUG_VARIANT, "no-workaround")]
    compared = reference.coverage & (mesa.depth < 1.0) & ~dont_care
    error = np.abs(mesa.colour.astype(np.float64) - reference.colour).max(axis=-1)
    worst = float(error[compared].max())
    figures("mesa-zero-shininess-bug", scene.name, max_diff_without_workaround=worst,
            pixels_over_1_255=int((error[compared] > TOLERANCE).sum()), renderer=mesa.renderer)
    if worst <= TOLERANCE:
        pytest.skip(f"{mesa.renderer} no longer shows the shininess-0 bug (max diff {worst:.3g}); "
                    "the workaround in tests/oracles/fixed_function.py can go")
    assert float((mesa.colour - reference.colour)[compared][:, :3].max()) <= TOLERANCE, \
        "the bug only ever darkens: (n.l)^(n.l) <= 1"
