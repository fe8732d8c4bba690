"""The lighting equation in float64 NumPy, with its decision variables.

This is the independent oracle the reference shaders are tested against,
and the source of the grader's don't-care set: wherever the equation makes a
decision (light in front of or behind the surface, inside or outside a spot
cone) or is undefined (pow(0, 0), normalize of a zero vector), a tiny
difference in the inputs may change the answer, so those pixels cannot be
held against anyone.  The decision variables are returned next to the colour.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..model.scene import Lighting, Material


@dataclass
class Shading:
    colour: np.ndarray  # (..., 4) float64, clamped, alpha = diffuse alpha
    unclamped: np.ndarray  # (..., 3) float64 before the final clamp
    # Distances to the equation's decision boundaries (inf where a boundary does not apply):
    terminator: np.ndarray  # min over lights of |n . l| where the light's specular term is on
    cone_edge: np.ndarray  # min over spotlights of |s - cos(cutoff)|
    undefined: np.ndarray  # bool: pow(0, 0) or normalize(0) decided the value


def _normalize(v: np.ndarray):
    length = np.linalg.norm(v, axis=-1, keepdims=True)
    with np.errstate(invalid="ignore", divide="ignore"):
        return v / length, length[..., 0]


def _rgb(c) -> np.ndarray:
    return np.asarray(c[:3], dtype=np.float64)


def shade(P: np.ndarray, N: np.ndarray, lighting: Lighting, material: Material) -> Shading:
    """Evaluate the spec's equation at eye-space points P with normals N (both (..., 3)).

    N need not be unit length: it is normalised here, as the references do.
    """
    P = np.asarray(P, dtype=np.float64)
    n, n_len = _normalize(np.asarray(N, dtype=np.float64))
    shape = P.shape[:-1]
    undefined = n_len < 1e-12
    if lighting.local_viewer:
        v, v_len = _normalize(-P)
        undefined |= v_len < 1e-12
    else:
        v = np.broadcast_to(np.array([0.0, 0.0, 1.0]), P.shape)
    colour = np.broadcast_to(_rgb(material.emission) + _rgb(material.ambient) * _rgb(lighting.global_ambient), shape + (3,)).copy()
    terminator = np.full(shape, np.inf)
    cone_edge = np.full(shape, np.inf)
    m_amb, m_dif, m_spe = _rgb(material.ambient), _rgb(material.diffuse), _rgb(material.specular)
    for light in lighting.lights:
        pos = np.asarray(light.position, dtype=np.float64)
        if pos[3] != 0.0:
            to_light = pos[:3] / pos[3] - P
            l, d = _normalize(to_light)
            undefined |= d < 1e-12
            with np.errstate(divide="ignore"):
                att = 1.0 / (light.constant_attenuation + light.linear_attenuation * d + light.quadratic_attenuation * d * d)
        else:
            l = np.broadcast_to(pos[:3] / np.linalg.norm(pos[:3]), P.shape)
            att = np.ones(shape)
        spot = np.ones(shape)
        if light.spot_cutoff != 180.0:
            sd = np.asarray(light.spot_direction, dtype=np.float64)
            s = np.einsum("...i,i->...", -l, sd / np.linalg.norm(sd))
            cos_cut = np.cos(np.radians(light.spot_cutoff))
            with np.errstate(invalid="ignore", divide="ignore"):
                powed = np.power(np.maximum(s, 0.0), light.spot_exponent)
            spot = np.where(s < cos_cut, 0.0, powed)
            cone_edge = np.minimum(cone_edge, np.abs(s - cos_cut))
            if light.spot_exponent == 0.0:
                undefined |= (s >= cos_cut) & (s <= 0.0)
        n_dot_l = np.einsum("...i,...i->...", n, l)
        h, h_len = _normalize(l + v)
        n_dot_h = np.maximum(np.einsum("...i,...i->...", n, h), 0.0)
        facing = n_dot_l > 0.0
        with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
            spec_pow = np.power(n_dot_h, material.shininess)
        spec_colour = m_spe * _rgb(light.specular)
        if np.any(spec_colour > 0.0):
            terminator = np.minimum(terminator, np.abs(n_dot_l))
            specular_on = facing & (att * spot > 0.0)
            undefined |= specular_on & (h_len < 1e-6)
            if material.shininess == 0.0:
                undefined |= specular_on & (n_dot_h <= 0.0)
        term = (
            m_amb * _rgb(light.ambient)
            + np.maximum(n_dot_l, 0.0)[..., None] * (m_dif * _rgb(light.diffuse))
            + np.where(facing, spec_pow, 0.0)[..., None] * spec_colour
        )
        colour = colour + (att * spot)[..., None] * term
    alpha = np.full(shape + (1,), float(material.diffuse[3]))
    return Shading(
        colour=np.concatenate([np.clip(colour, 0.0, 1.0), alpha], axis=-1),
        unclamped=colour,
        terminator=terminator,
        cone_edge=cone_edge,
        undefined=undefined,
    )
