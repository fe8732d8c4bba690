"""The lighting equation in float64 NumPy, with its decision variables.

This is the independent oracle the reference shaders are tested against,
and the source of the grader's don't-care set: wherever the equation makes a
decision (light in front of or behind the surface, inside or outside a spot
cone with a hard edge; a spot's fade is its light's model, model/spots.py) or
is undefined (pow(0, 0), normalize of a zero vector, 1 / 0), a tiny
difference in the inputs may change the answer, so those pixels cannot be
held against anyone.  The decision variables are returned next to the colour.

Near-undefined values (docs/extreme.md): every normalize() of the equation is
ill-conditioned when its argument is short compared with the quantities it was
computed from (a relative input error e becomes a direction error of about
e / that ratio), and pow(x, 0) jumps at x = 0.  ``near_undefined`` is the
smallest such ratio at each point:

- the normal: |N| when N is an interpolation of unit corner normals
  (``interpolated_normals=True``, Phong shading); an exact normalize(N) of a
  per-vertex normal is well-conditioned at any non-zero length;
- the light vector of a positional light: d / (|L| + |P|), d = |L - P|
  (L - P loses the digits that L and P share);
- the half vector: |l + v| times the light vector's own ratio (capped at 1);
- pow(0, 0): |n . h| where shininess is 0 and the highlight is on; |s| where
  the spot exponent is 0 inside the cone.

It is 0 where the value is exactly undefined, inf where nothing applies, and
only counted where the light can change the pixel.  ``undefined`` is the exact
set OR near_undefined < masks.NEAR_UNDEFINED_EPS, so that callers that know
only the three original decision variables already leave those points out.
"""
from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from ..model.scene import Lighting, Material, Scene
from ..model.spots import SPOT_FALLOFFS, spot_factor
from .masks import NEAR_UNDEFINED_EPS

# Lengths below which float32's normalize() returns garbage or NaN (|x|^2 ~ 1e-24
# is far above float32's underflow at 1e-38, so 1e-12 errs on the safe side).
ZERO_LENGTH = 1e-12
# |l + v| below this is a vanished half vector (cancellation in float32 leaves ~1e-7).
ZERO_HALF_VECTOR = 1e-6
FLOAT32_MAX = float(np.finfo(np.float32).max)


@dataclass
class Shading:
    colour: np.ndarray  # (..., 4) float64, clamped, alpha = diffuse alpha
    unclamped: np.ndarray  # (..., 3) float64 before the final clamp
    # Distances to the equation's decision boundaries (inf where a boundary does not apply):
    terminator: np.ndarray  # min over lights of |n . l| where the light's specular term is on
    cone_edge: np.ndarray  # min over spotlights of |s - cos(cutoff)|
    undefined: np.ndarray  # bool: pow(0, 0), normalize(0) or 1/0 decided the value, or nearly (see above)
    near_undefined: np.ndarray = None  # float: distance to undefined pow/normalize (0 = exactly undefined)


def _f32(value):
    if isinstance(value, tuple):
        return tuple(_f32(v) for v in value)
    return float(np.float32(value)) if isinstance(value, float) else value


def as_uploaded(scene: Scene) -> Scene:
    """The scene with every light and material number rounded to float32, as the shaders receive them.

    Evaluated at these inputs, the oracle differs from a reference only by the
    shader's float32 arithmetic.  (It matters: a light in a floor's plane,
    rounded to float32, sits 2e-7 off it, and with attenuation 1/d^2 that alone
    changes the diffuse term by 1e-4 near the light.)
    """
    lights = tuple(replace(light, **{f: _f32(getattr(light, f)) for f in light.__dataclass_fields__})
                   for light in scene.lighting.lights)
    lighting = replace(scene.lighting, lights=lights, global_ambient=_f32(scene.lighting.global_ambient))
    objects = tuple(replace(o, material=replace(o.material, **{f: _f32(getattr(o.material, f))
                                                              for f in o.material.__dataclass_fields__}))
                    for o in scene.objects)
    return replace(scene, lighting=lighting, objects=objects)


def _normalize(v: np.ndarray):
    length = np.linalg.norm(v, axis=-1, keepdims=True)
    with np.errstate(invalid="ignore", divide="ignore"):
        return v / length, length[..., 0]


def _rgb(c) -> np.ndarray:
    return np.asarray(c[:3], dtype=np.float64)


def shade(P: np.ndarray, N: np.ndarray, lighting: Lighting, material: Material,
          interpolated_normals: bool = False) -> Shading:
    """Evaluate the spec's equation at eye-space points P with normals N (both (..., 3)).

    N need not be unit length: it is normalised here, as the references do.
    ``interpolated_normals``: N is the rasteriser's interpolation of unit
    corner normals (what phong.frag receives), so a short N is a cancellation
    and counts towards ``near_undefined``.
    """
    P = np.asarray(P, dtype=np.float64)
    n, n_len = _normalize(np.asarray(N, dtype=np.float64))
    shape = P.shape[:-1]
    near = np.full(shape, np.inf)
    exact = ~(n_len >= ZERO_LENGTH)  # also catches NaN normals (normalize(0) upstream)
    if interpolated_normals:
        near = np.minimum(near, n_len)
    if lighting.local_viewer:
        v, v_len = _normalize(-P)
        exact |= ~(v_len >= ZERO_LENGTH)
    else:
        v = np.broadcast_to(np.array([0.0, 0.0, 1.0]), P.shape)
    colour = np.broadcast_to(_rgb(material.emission) + _rgb(material.ambient) * _rgb(lighting.global_ambient), shape + (3,)).copy()
    terminator = np.full(shape, np.inf)
    cone_edge = np.full(shape, np.inf)
    m_amb, m_dif, m_spe = _rgb(material.ambient), _rgb(material.diffuse), _rgb(material.specular)
    p_len = np.linalg.norm(P, axis=-1)
    for light in lighting.lights:
        pos = np.asarray(light.position, dtype=np.float64)
        amb_colour = m_amb * _rgb(light.ambient)
        dif_colour = m_dif * _rgb(light.diffuse)
        spec_colour = m_spe * _rgb(light.specular)
        spotlight = light.spot_cutoff != 180.0
        contributes = bool(np.any(amb_colour + dif_colour + spec_colour > 0.0))
        uses_l = bool(np.any(dif_colour + spec_colour > 0.0)) or (spotlight and contributes)
        cond_l = np.ones(shape)
        if pos[3] != 0.0:
            light_pos = pos[:3] / pos[3]
            to_light = light_pos - P
            l, d = _normalize(to_light)
            denominator = (light.constant_attenuation + light.linear_attenuation * d
                           + light.quadratic_attenuation * d * d)
            with np.errstate(divide="ignore"):
                att = 1.0 / denominator
            if contributes:
                # 1/0, or an attenuation float32 cannot hold: inf * 0 = NaN in the shader.
                exact |= ~(denominator * FLOAT32_MAX > 1.0)
            if uses_l:
                exact |= ~(d >= ZERO_LENGTH)
                with np.errstate(invalid="ignore", divide="ignore"):
                    cond_l = np.minimum(d / (np.linalg.norm(light_pos) + p_len), 1.0)
                near = np.minimum(near, cond_l)
        else:
            l = np.broadcast_to(pos[:3] / np.linalg.norm(pos[:3]), P.shape)
            att = np.ones(shape)
        spot = np.ones(shape)
        if spotlight:
            sd = np.asarray(light.spot_direction, dtype=np.float64)
            s = np.einsum("...i,i->...", -l, sd / np.linalg.norm(sd))
            cos_cut = np.cos(np.radians(light.spot_cutoff))
            falloff = SPOT_FALLOFFS[light.spot_falloff]
            spot = spot_factor(light, s)
            if falloff.hard_edge:  # a fade between two cones is continuous at both
                cone_edge = np.minimum(cone_edge, np.abs(s - cos_cut))
            if falloff.reference and light.spot_exponent == 0.0 and contributes:
                inside = s >= cos_cut
                exact |= inside & (s <= 0.0)
                near = np.minimum(near, np.where(inside, np.abs(s), np.inf))
        n_dot_l = np.einsum("...i,...i->...", n, l)
        h, h_len = _normalize(l + v)
        n_dot_h = np.maximum(np.einsum("...i,...i->...", n, h), 0.0)
        facing = n_dot_l > 0.0
        with np.errstate(invalid="ignore", divide="ignore", over="ignore"):
            spec_pow = np.power(n_dot_h, material.shininess)
        if np.any(spec_colour > 0.0):
            terminator = np.minimum(terminator, np.abs(n_dot_l))
            specular_on = facing & (att * spot > 0.0)
            exact |= specular_on & ~(h_len >= ZERO_HALF_VECTOR)
            near = np.minimum(near, np.where(specular_on, h_len * cond_l, np.inf))
            if material.shininess == 0.0:
                exact |= specular_on & (n_dot_h <= 0.0)
                near = np.minimum(near, np.where(specular_on, n_dot_h, np.inf))
        term = (
            amb_colour
            + np.maximum(n_dot_l, 0.0)[..., None] * dif_colour
            + np.where(facing, spec_pow, 0.0)[..., None] * spec_colour
        )
        with np.errstate(invalid="ignore", over="ignore"):
            colour = colour + (att * spot)[..., None] * term
    exact |= ~np.isfinite(colour).all(axis=-1)
    near = np.where(exact, 0.0, near)
    alpha = np.full(shape + (1,), float(material.diffuse[3]))
    return Shading(
        colour=np.concatenate([np.clip(colour, 0.0, 1.0), alpha], axis=-1),
        unclamped=colour,
        terminator=terminator,
        cone_edge=cone_edge,
        undefined=exact | (near < NEAR_UNDEFINED_EPS),
        near_undefined=near,
    )
