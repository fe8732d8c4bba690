"""The ``[[lights]]`` of a scene file: read, moved into eye space, and the undefined cases warned.

OpenGL 2.1 (section 2.14.1) defines the defaults: only light 0 is white, every
light unattenuated (kc = 1); a directional light has a direction and no cone.
"""
from __future__ import annotations

import math
from typing import Any

import numpy as np

from ..model.scene import Light, Lighting, SceneObject
from .scene_table import SceneTable, floats

ATTENUATION = ("constant_attenuation", "linear_attenuation", "quadratic_attenuation")
_LIGHT_BASE = ("type", "space", "ambient", "diffuse", "specular")
LIGHT_KEYS = {
    "directional": (*_LIGHT_BASE, "direction", *ATTENUATION),  # stored, but OpenGL ignores it
    "point": (*_LIGHT_BASE, "position", *ATTENUATION),
    "spot": (*_LIGHT_BASE, "position", *ATTENUATION, "spot_direction", "spot_exponent", "spot_cutoff",
             "spot_inner_cutoff"),
}
FIXED_FUNCTION_MAX = 128.0  # OpenGL rejects shininess and spot_exponent above this
BLACK = (0.0, 0.0, 0.0, 1.0)
WHITE = (1.0, 1.0, 1.0, 1.0)


def read_light(t: SceneTable, index: int, view: np.ndarray) -> Light:
    every = {k for keys in LIGHT_KEYS.values() for k in keys}
    t.only(every)
    kind = t.string("type", choices=LIGHT_KEYS)
    t.only(LIGHT_KEYS[kind], {k: f"not used by a {kind} light (only by "
                              + " and ".join(n for n, ks in LIGHT_KEYS.items() if k in ks)
                              + " lights)" for k in every})
    m = np.eye(4) if t.string("space", "world", choices=("world", "eye")) == "eye" else view
    on = WHITE if index == 0 else BLACK  # Table 2.10: only light 0 is white by default
    kw: dict[str, Any] = dict(ambient=t.colour("ambient", BLACK), diffuse=t.colour("diffuse", on),
                              specular=t.colour("specular", on))
    for k, default in zip(ATTENUATION, (1.0, 0.0, 0.0)):
        kw[k] = t.number(k, default, lo=0.0)
    if kind == "directional":
        if t.has("direction"):
            kw["position"] = floats(m @ (*t.vec("direction", 3, nonzero=True), 0.0))
        return Light(**kw)
    p = t.vec("position", (3, 4))
    if len(p) == 4:
        if p[3] == 0.0:
            t.fail("position", 'w = 0 makes a directional light; use type = "directional" and direction')
        p = tuple(x / p[3] for x in p[:3])
    kw["position"] = floats(m @ (*p, 1.0))
    if not any(kw[k] for k in ATTENUATION):
        t.warn("constant_attenuation", "all attenuation coefficients are 0: OpenGL divides by zero")
    if kind == "spot":
        if t.has("spot_direction"):
            kw["spot_direction"] = floats(m[:3, :3] @ t.vec("spot_direction", 3, nonzero=True))
        kw["spot_exponent"] = t.number("spot_exponent", 0.0, lo=0.0)
        if kw["spot_exponent"] > FIXED_FUNCTION_MAX:
            t.warn("spot_exponent", "> 128: OpenGL's fixed function rejects it (GL_INVALID_VALUE)")
        cutoff = t.number("spot_cutoff")
        if 90.0 < cutoff < 180.0:
            t.fail("spot_cutoff", f"{cutoff:g}: cutoff in (90,180) is not allowed by OpenGL")
        if not (0.0 <= cutoff <= 90.0 or cutoff == 180.0):
            t.fail("spot_cutoff", f"must be in [0, 90] (or 180 for no cone), got {cutoff:g}")
        kw["spot_cutoff"] = cutoff
        if t.has("spot_inner_cutoff"):
            # The inner cone of a course whose spot fades between two cones (model/spots.py):
            # OpenGL's spot never reads it.  Inside the cutoff, or the fade would divide by zero.
            inner = t.number("spot_inner_cutoff", lo=0.0)
            if cutoff == 180.0:
                t.fail("spot_inner_cutoff", "spot_cutoff 180 is no cone, so there is no inner cone inside it")
            if not inner < cutoff:
                t.fail("spot_inner_cutoff", f"must be below spot_cutoff ({cutoff:g}), got {inner:g}")
            kw["spot_inner_cutoff"] = inner
    return Light(**kw)


def warn_half_vector(t: SceneTable, light: Light, local_viewer: bool) -> None:
    """A directional light straight behind the scene, seen by an infinite viewer: l + v = 0."""
    if light.position[3] != 0.0 or local_viewer:
        return
    l = np.asarray(light.position[:3]) / np.linalg.norm(light.position[:3])
    if np.linalg.norm(l + (0.0, 0.0, 1.0)) < 1e-9:
        t.warn("direction", "points exactly away from the infinite viewer (eye-space (0, 0, -1)): "
                            "l + v = 0, so the half vector normalize(l + v) is undefined wherever "
                            "a surface faces this light")


CONE_VERTEX_EPS = 1e-6  # |s - cos(cutoff)| within float32 rounding (a few ulps of 1)


def warn_cone_through_vertices(tables: list[SceneTable], lighting: Lighting, objects: list[SceneObject],
                                view: np.ndarray) -> None:
    """A spot cone whose edge passes exactly through mesh vertices: rounding decides if they are lit."""
    from ..model.matrices import model_matrix
    from .meshes import build_mesh

    for t, light in zip(tables, lighting.lights):
        if light.kind != "spot":
            continue
        axis = np.asarray(light.spot_direction) / np.linalg.norm(light.spot_direction)
        cos_cut = math.cos(math.radians(light.spot_cutoff))
        for k, obj in enumerate(objects):
            vm = view @ model_matrix(obj.transform)
            corners = np.asarray(build_mesh(obj).positions, dtype=np.float64)
            P = corners @ vm[:3, :3].T + vm[:3, 3]
            to_light = np.asarray(light.position[:3]) - P
            d = np.linalg.norm(to_light, axis=1)
            with np.errstate(invalid="ignore", divide="ignore"):
                s = -(to_light @ axis) / d
            on_edge = np.abs(s - cos_cut) < CONE_VERTEX_EPS
            if on_edge.any():
                n = len(np.unique(corners[on_edge], axis=0))
                t.warn("spot_cutoff", f"the cone edge passes through {n} vert{'ex' if n == 1 else 'ices'} of objects[{k}] "
                                      f"({obj.name!r}): float rounding decides whether they are lit, so "
                                      "per-vertex shading lights or darkens whole triangles there")
