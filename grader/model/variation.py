"""Seeded variations of a scene for hidden checks.

A hidden check may vary its lights or materials from a seed recorded in the
result, so that a shader tuned to the visible scenes cannot pass by luck,
while the same seed always gives the same scene (results stay reproducible).
"""
from __future__ import annotations

from dataclasses import replace

import numpy as np

from . import matrices
from .scene import Light, Material, Scene

MAX_LIGHT_TURN_DEG = 30.0
COLOUR_JITTER = 0.25


def _rotation(rng) -> np.ndarray:
    """A rotation about a random axis by at most MAX_LIGHT_TURN_DEG."""
    axis = rng.normal(size=3)
    return matrices.rotation(axis, rng.uniform(-MAX_LIGHT_TURN_DEG, MAX_LIGHT_TURN_DEG))[:3, :3]


def _turn_light(light: Light, pivot: np.ndarray, rng) -> Light:
    r = _rotation(rng)
    pos = np.asarray(light.position, dtype=np.float64)
    if pos[3] == 0.0:
        new_pos = (*(r @ pos[:3]), 0.0)
    else:
        p = pos[:3] / pos[3]
        new_pos = (*(r @ (p - pivot) + pivot), 1.0)
    direction = r @ np.asarray(light.spot_direction, dtype=np.float64)
    return replace(light, position=tuple(float(x) for x in new_pos),
                   spot_direction=tuple(float(x) for x in direction))


def _jitter(c, rng):
    rgb = np.clip(np.asarray(c[:3]) * rng.uniform(1 - COLOUR_JITTER, 1 + COLOUR_JITTER, 3), 0.0, 1.0)
    return (*(float(x) for x in rgb), c[3])


def _vary_material(m: Material, rng) -> Material:
    varied = replace(
        m,
        ambient=_jitter(m.ambient, rng),
        diffuse=_jitter(m.diffuse, rng),
        specular=_jitter(m.specular, rng),
        emission=_jitter(m.emission, rng),
        shininess=float(m.shininess * rng.uniform(0.7, 1.4)) if m.shininess > 0 else 0.0,
    )
    if tuple(m.ambient[:3]) == tuple(m.diffuse[:3]):
        # One colour for both terms (a scene for a course whose materials have one: glgrade init
        # --profile writes them so) stays one; the draws above are the same either way, so every
        # other scene varies as before from its seed.
        varied = replace(varied, ambient=tuple(varied.diffuse[:3]) + (varied.ambient[3],))
    return varied


def vary_scene(scene: Scene, vary, seed: int) -> Scene:
    """The scene with its lights turned about the camera target and/or its materials jittered."""
    rng = np.random.default_rng(seed)
    if "lights" in vary:
        view = matrices.view_matrix(scene.camera)
        pivot = (view @ np.array([*scene.camera.target, 1.0]))[:3]
        lights = tuple(_turn_light(light, pivot, rng) for light in scene.lighting.lights)
        scene = replace(scene, lighting=replace(scene.lighting, lights=lights))
    if "material" in vary:
        objects = tuple(replace(o, material=_vary_material(o.material, rng)) for o in scene.objects)
        scene = replace(scene, objects=objects)
    return replace(scene, name=f"{scene.name}~{seed}")
