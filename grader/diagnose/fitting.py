"""Fitting the student's picture to shading models on the reference's geometry.

The grader knows, for every pixel, what the reference pipeline rasterised
(eye-space position and normal, from the geometry probe), the scene's lights
and the materials.  From those it computes each light's per-pixel vectors
(l, v, h, r, the distance d) and asks which *model* of a term reproduces the
student's picture:

- the highlight: ``A * (n . h)^k`` (Blinn-Phong) or ``A * (r . v)^k`` (Phong),
  with k and the amplitude A fitted, one k for every light;
- a light's attenuation: ``1 / (c + l d + q d^2)`` with c, l, q fitted, or a
  constant factor (what a directional light gets when it is attenuated "at
  distance 1").

Every fit keeps the rest of the equation as the reference computes it and
fits only the one part, so a fit *explains* the picture only where the rest is
right.  A fit is reported only when its prediction is within ``EXPLAINS_MEAN``
of the student's picture on average (and ``EXPLAINS_P95`` on 95 % of the
pixels) and at most ``CLOSER_RATIO`` of the reference's own distance to it:
a model that does not reproduce the picture is no evidence of anything.

Pure NumPy, float64.  Pixels where the student's or the reference's colour is
clamped (a channel at or above ``CLAMPED``) are left out: there the clamp,
not the model, decides the value.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Optional

import numpy as np

from ..compare.metrics import channel_max
from ..model.message import Message
from ..model.scene import Lighting, Material
from ..model.spots import spot_factor

CLAMPED = 0.995


def _coefficient(x: float) -> str:
    return f"{x:.3g}"


def polynomial(coefficients, variable: str = "d") -> str:
    """``c0 + c1 d + c2 d² ...`` written as maths: zero terms left out, a negative one
    subtracted ("1 + 0.21 d - 1.44e-06 d²", never "+ -1.44e-06 d^2"), a unit factor
    unwritten ("1 + d"); "0" when every coefficient is zero."""
    powers = {2: "²", 3: "³"}
    terms = []
    for k, c in enumerate(coefficients):
        text = _coefficient(abs(c))
        if text == "0":
            continue
        power = "" if k == 0 else variable if k == 1 else variable + powers.get(k, f"^{k}")
        body = text if k == 0 else power if text == "1" else f"{text} {power}"
        if not terms:
            terms.append(("-" if c < 0 else "") + body)
        else:
            terms.append(("- " if c < 0 else "+ ") + body)
    return " ".join(terms) or "0"


def attenuation_formula(c: float, l: float, q: float) -> Message:
    """``attenuation_text`` as a message whose coefficients are numbers, so that a report writes
    them in its language's digits (``1 / (1 + 0,15 d)`` in Czech).  The formula has no words: its
    template is the maths itself, said as it is in every language."""
    params, terms = {}, []
    for k, value in enumerate((c, l, q)):
        text = _coefficient(abs(value))
        if text == "0":
            continue
        power = "" if k == 0 else "d" if k == 1 else "d²"
        name = f"c{k}"
        params[name] = abs(value)
        body = ("{" + name + ":.3g}") if k == 0 else power if text == "1" else ("{" + name + ":.3g} " + power)
        terms.append((("-" if value < 0 else "") if not terms else ("- " if value < 0 else "+ ")) + body)
    denominator = " ".join(terms) or "0"
    if attenuation_text(c, l, q) == "1":
        return Message("1")
    template = f"1 / {denominator}" if " " not in denominator else f"1 / ({denominator})"
    return Message(template, params)


def attenuation_text(c: float, l: float, q: float) -> str:
    """The attenuation factor 1 / (c + l d + q d²) as maths; "1" when it is 1."""
    denominator = polynomial((c, l, q))
    if denominator == "1":
        return "1"
    return f"1 / {denominator}" if " " not in denominator else f"1 / ({denominator})"
# A fitted model explains the picture when its mean error over the fitted pixels is at
# most 1.5/255 and 95 % of them are within 6/255 (the grading pixel tolerance is 4/255:
# the fit is a least-squares model, so a little more spread than a correct shader's is
# allowed), and it is at most a quarter of the reference's mean error on the same pixels
# (a model four times closer than the reference).  Calibrated on tests/submissions/corpus (docs/diagnosis.md).
EXPLAINS_MEAN = 1.5 / 255.0
EXPLAINS_P95 = 6.0 / 255.0
CLOSER_RATIO = 0.25
# A fit this close (mean error) leaves no room for another viewer to explain the picture better.
NEAR_PERFECT = 0.2 / 255.0
# A highlight fit is judged on the pixels where a highlight (the student's or the
# reference's) is brighter than this.
HIGHLIGHT_VISIBLE = 2.0 / 255.0
# A fit this close (mean error) leaves no room for another viewer to explain the picture better.
NEAR_PERFECT = 0.2 / 255.0
# A highlight fit is judged on at least MIN_VISIBLE pixels where a highlight shows unclamped
# (a clamped highlight leaves only its fringe), and only when the student's picture has a
# highlight at least HIGHLIGHT_PRESENT bright (clamped pixels included).
MIN_VISIBLE = 20
HIGHLIGHT_PRESENT = 16.0 / 255.0
# At most this many pixels are fitted (spread evenly over the compared ones).
FIT_PIXELS = 1000
# An attenuation fit with a coefficient below -NEGATIVE_COEFFICIENT times the largest is
# no attenuation a shader writes, and is not reported.
NEGATIVE_COEFFICIENT = 0.02
# At least this many unclamped pixels where the fitted part is visible.
MIN_PIXELS = 50
# Exponents searched on log-spaced grids, each finer around the last minimum, on at
# most SEARCH_PIXELS pixels spread evenly over the fitted ones (the final error uses all).
K_RANGE = (0.05, 20000.0)
SEARCH_PIXELS = 300


@dataclass(frozen=True)
class PixelGeometry:
    """What the equation needs at the compared pixels, gathered once (all float64)."""

    P: np.ndarray  # (n, 3) eye-space positions
    n: np.ndarray  # (n, 3) unit normals
    v: np.ndarray  # (n, 3) unit vectors towards the eye
    ambient: np.ndarray  # (n, 3) material colours per pixel
    diffuse: np.ndarray
    specular: np.ndarray
    emission: np.ndarray
    shininess: np.ndarray  # (n,)


@dataclass(frozen=True)
class LightAtPixels:
    """One light's per-pixel quantities, as the reference computes them."""

    kind: str  # "directional", "point", "spot"
    l: np.ndarray  # (n, 3)
    distance: np.ndarray  # (n,) |L - P| for positional lights, |position.xyz - P| for directional ones
    attenuation: np.ndarray  # (n,) the reference's factor (1 for directional lights)
    spot: np.ndarray  # (n,)
    n_dot_l: np.ndarray
    n_dot_h: np.ndarray  # max(n . h, 0)
    r_dot_v: np.ndarray  # max(reflect(-l, n) . v, 0)
    ambient: np.ndarray  # (n, 3) material x light colours
    diffuse: np.ndarray  # (n, 3) max(n.l, 0) * material diffuse * light diffuse
    specular_colour: np.ndarray  # (n, 3) material specular * light specular, before the highlight
    coefficients: tuple[float, float, float]  # the light's kc, kl, kq


def fit_pixels(pixels: np.ndarray, student: np.ndarray, reference: np.ndarray, limit: int = FIT_PIXELS) -> np.ndarray:
    """Flat indices of at most ``limit`` of the selected pixels (deterministic).

    Half of them are where the student's picture differs from the reference's
    (a small highlight must not be thinned away), half spread over the rest.
    """
    index = np.flatnonzero(pixels)
    if len(index) <= limit:
        return index
    s = np.take(student.reshape(-1, student.shape[-1]), index, axis=0)[:, :3]
    r = np.take(reference.reshape(-1, reference.shape[-1]), index, axis=0)[:, :3]
    differs = channel_max(np.abs(s - r)) > 1.0 / 255.0
    spread = lambda idx, n: idx[np.unique(np.linspace(0, len(idx) - 1, n).astype(int))] if len(idx) > n else idx  # noqa: E731
    a = spread(index[differs], limit // 2)
    b = spread(index[~differs], limit - len(a))
    return np.sort(np.concatenate([a, b]))


def gather_geometry(position, normal, object_id, index, lighting: Lighting, materials) -> PixelGeometry:
    """The probe's geometry and each pixel's material at the flat pixel indices ``index``."""
    P = position.reshape(-1, 3)[index].astype(np.float64)
    N = normal.reshape(-1, 3)[index].astype(np.float64)
    with np.errstate(invalid="ignore", divide="ignore"):
        n = N / np.linalg.norm(N, axis=-1, keepdims=True)
    if lighting.local_viewer:
        with np.errstate(invalid="ignore", divide="ignore"):
            v = -P / np.linalg.norm(P, axis=-1, keepdims=True)
    else:
        v = np.broadcast_to(np.array([0.0, 0.0, 1.0]), P.shape).copy()
    ids = object_id.reshape(-1)[index]
    table = lambda f: np.array([np.asarray(getattr(m, f), dtype=np.float64)[:3] for m in materials])[ids]  # noqa: E731
    shin = np.array([float(m.shininess) for m in materials])[ids]
    return PixelGeometry(P, n, v, table("ambient"), table("diffuse"), table("specular"), table("emission"), shin)


def lights_at(g: PixelGeometry, lighting: Lighting) -> list[LightAtPixels]:
    out = []
    for light in lighting.lights:
        pos = np.asarray(light.position, dtype=np.float64)
        coeffs = (float(light.constant_attenuation), float(light.linear_attenuation),
                  float(light.quadratic_attenuation))
        if pos[3] != 0.0:
            to_light = pos[:3] / pos[3] - g.P
            d = np.linalg.norm(to_light, axis=-1)
            with np.errstate(invalid="ignore", divide="ignore"):
                l = to_light / d[:, None]
                att = 1.0 / (coeffs[0] + coeffs[1] * d + coeffs[2] * d * d)
        else:
            l = np.broadcast_to(pos[:3] / np.linalg.norm(pos[:3]), g.P.shape)
            d = np.linalg.norm(pos[:3] - g.P, axis=-1)
            att = np.ones(len(g.P))
        spot = np.ones(len(g.P))
        if light.spot_cutoff != 180.0:
            sd = np.asarray(light.spot_direction, dtype=np.float64)
            s = -l @ (sd / np.linalg.norm(sd))
            spot = spot_factor(light, s)  # the fade the reference draws the light with
        n_dot_l = np.einsum("ij,ij->i", g.n, l)
        with np.errstate(invalid="ignore", divide="ignore"):
            h = (l + g.v) / np.linalg.norm(l + g.v, axis=-1, keepdims=True)
        r = 2.0 * n_dot_l[:, None] * g.n - l
        lc = lambda c: np.asarray(c, dtype=np.float64)[:3]  # noqa: E731
        out.append(LightAtPixels(
            kind=light.kind, l=l, distance=d, attenuation=att, spot=spot, n_dot_l=n_dot_l,
            n_dot_h=np.maximum(np.einsum("ij,ij->i", g.n, h), 0.0),
            r_dot_v=np.maximum(np.einsum("ij,ij->i", r, g.v), 0.0),
            ambient=g.ambient * lc(light.ambient),
            diffuse=np.maximum(n_dot_l, 0.0)[:, None] * g.diffuse * lc(light.diffuse),
            specular_colour=g.specular * lc(light.specular), coefficients=coeffs))
    return out


def _global(g: PixelGeometry, lighting: Lighting) -> np.ndarray:
    return g.emission + g.ambient * np.asarray(lighting.global_ambient, dtype=np.float64)[:3]


def _highlight(light: LightAtPixels, g: PixelGeometry, base: np.ndarray) -> np.ndarray:
    facing = light.n_dot_l > 0.0
    with np.errstate(invalid="ignore", over="ignore"):
        return np.where(facing, np.power(base, g.shininess), 0.0)


def _contribution(light: LightAtPixels, highlight: np.ndarray, att: np.ndarray) -> np.ndarray:
    term = light.ambient + light.diffuse + highlight[:, None] * light.specular_colour
    return (att * light.spot)[:, None] * term


def reference_colour(g: PixelGeometry, lights: list[LightAtPixels], lighting: Lighting) -> np.ndarray:
    """The reference's unclamped colour at the pixels (what the shader computes, in float64)."""
    colour = _global(g, lighting)
    for light in lights:
        colour = colour + _contribution(light, _highlight(light, g, light.n_dot_h), light.attenuation)
    return colour


@dataclass(frozen=True)
class Fit:
    """A fitted model of one part of the equation and how well it reproduces the picture."""

    part: str  # "highlight" or "attenuation"
    model: str  # "blinn" / "phong" for the highlight; "inverse-quadratic" / "constant" for attenuation
    parameters: tuple[tuple[str, float], ...]  # e.g. (("k", 32.0), ("scale", 1.0))
    error: float  # mean channel-max error of the prediction on the fitted pixels
    p95: float  # its 95th percentile
    reference_error: float  # the reference's mean error on the same pixels
    pixels: int
    light: Optional[int] = None  # which light, for attenuation
    viewer: Optional[str] = None  # "local" or "infinite": the viewer a highlight was fitted with

    def value(self, name: str) -> float:
        return dict(self.parameters)[name]

    @property
    def explains(self) -> bool:
        enough = MIN_VISIBLE if self.part == "highlight" else MIN_PIXELS
        return (self.pixels >= enough and self.error <= EXPLAINS_MEAN and self.p95 <= EXPLAINS_P95
                and self.error <= CLOSER_RATIO * max(self.reference_error, 1e-12))


def _errors(pred: np.ndarray, y: np.ndarray, where: Optional[np.ndarray] = None) -> tuple[float, float]:
    e = channel_max(np.abs(np.clip(pred, 0.0, 1.0) - y))
    if where is not None:
        e = e[where]
    return _order_stats(e)


def _order_stats(e: np.ndarray) -> tuple[float, float]:
    """The mean and the 95th percentile (lower) of per-pixel errors ``e``."""
    if not len(e):
        return 0.0, 0.0
    k = int(0.95 * (len(e) - 1))  # the 95th percentile (lower), without np.percentile's overhead
    return float(e.mean()), float(np.partition(e, k)[k])


def _bases(g: PixelGeometry, light: LightAtPixels, v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """max(n . h, 0) and max(r . v, 0) for the viewer direction ``v``."""
    with np.errstate(invalid="ignore", divide="ignore"):
        h = (light.l + v) / np.linalg.norm(light.l + v, axis=-1, keepdims=True)
    r = 2.0 * light.n_dot_l[:, None] * g.n - light.l
    return (np.maximum(np.einsum("ij,ij->i", g.n, h), 0.0), np.maximum(np.einsum("ij,ij->i", r, v), 0.0))


def fit_highlight(student: np.ndarray, g: PixelGeometry, lights: list[LightAtPixels],
                  lighting: Lighting) -> list[Fit]:
    """Fit the student's highlight as A (n.h)^k and as A (r.v)^k (one k for every light).

    ``student`` is the student's colour (n, 3) at the pixels of ``g``.  The
    rest of the equation (global and light ambient, diffuse, attenuation,
    spot) is the reference's; only pixels of the object with the most
    highlight-carrying pixels are fitted, so one exponent applies.  Each
    model is fitted with the scene's viewer and with the other one (local
    and infinite swapped): a highlight seen from the wrong viewer must not
    pass for a wrong exponent.
    """
    spec_lights = [li for li in lights if np.any(li.specular_colour > 0.0)]
    if not spec_lights:
        return []
    rest = _global(g, lighting)
    for li in lights:
        rest = rest + _contribution(li, np.zeros(len(g.P)), li.attenuation)
    ref = reference_colour(g, lights, lighting)
    keep = (np.all(student < CLAMPED, axis=-1) & np.all(ref < CLAMPED, axis=-1)
            & np.all(np.isfinite(student), axis=-1) & np.all(np.isfinite(ref), axis=-1))
    # One material (one shininess) for the fit: the most common among the kept pixels.
    shin = g.shininess[keep]
    if len(shin) < MIN_PIXELS:
        return []
    values, counts = np.unique(shin, return_counts=True)
    shininess = float(values[np.argmax(counts)])
    keep &= g.shininess == shininess
    if keep.sum() < MIN_PIXELS:
        return []
    y, rest_k = student[keep], rest[keep]
    target = y - rest_k  # what the highlight must supply
    # Judged where a highlight is visible in the student's picture or the reference's: a
    # highlight is a small part of the picture, and an error there must not be averaged away.
    visible = (channel_max(np.abs(target)) > HIGHLIGHT_VISIBLE) | (channel_max(ref[keep] - rest_k) > HIGHLIGHT_VISIBLE)
    finite = np.all(np.isfinite(student), axis=-1)
    present = float(np.abs(student[finite] - rest[finite]).max()) if finite.any() else 0.0
    if visible.sum() < MIN_VISIBLE or present < HIGHLIGHT_PRESENT:
        # No highlight in the student's picture: a vanishing one (k huge, or A = 0) would
        # "explain" it, and that is no evidence about the exponent.
        return []
    ref_err, _ = _errors(ref[keep], y, visible)
    weights = np.stack([(li.attenuation * li.spot)[keep][:, None] * li.specular_colour[keep] for li in spec_lights])
    if _no_highlight_explains(rest_k, y, visible, weights, ref_err):
        return []
    search = np.unique(np.linspace(0, len(y) - 1, min(len(y), SEARCH_PIXELS)).astype(int))
    facing = np.stack([(li.n_dot_l > 0.0)[keep] for li in spec_lights])
    scene_viewer = "local" if lighting.local_viewer else "infinite"
    with np.errstate(invalid="ignore", divide="ignore"):
        other_v = (np.broadcast_to(np.array([0.0, 0.0, 1.0]), g.P.shape) if lighting.local_viewer
                   else -g.P / np.linalg.norm(g.P, axis=-1, keepdims=True))
    fits = []
    for viewer, v in ((scene_viewer, g.v), ("infinite" if lighting.local_viewer else "local", other_v)):
        if viewer != scene_viewer and any(f.explains and (f.error <= NEAR_PERFECT or (
                shininess > 0 and abs(f.value("k") / shininess - 1.0) <= 0.1)) for f in fits):
            break  # the scene's viewer explains it (almost exactly, or with the material's own exponent)
        per_light = [_bases(g, li, v) for li in spec_lights]
        for m, model in enumerate(("blinn", "phong")):
            # log of the base, -inf where the light is behind the surface (its highlight is 0).
            with np.errstate(divide="ignore"):
                logs = np.where(facing, np.log(np.stack([b[m][keep] for b in per_light])), -np.inf)
            fits.append(_fit_power(model, viewer, logs, weights, target, rest_k, y, visible, search,
                                   shininess, ref_err))
    return fits


def _no_highlight_explains(rest: np.ndarray, y: np.ndarray, visible: np.ndarray, weights: np.ndarray,
                           ref_err: float) -> bool:
    """Whether no highlight model, whatever its exponent, amplitude and viewer, can explain ``y``.

    Every model predicts rest + A * x with x >= 0 (non-negative weights times powers of
    bases in [0, 1]) and one amplitude A per fit.  With A >= 0 the prediction, clipped, is
    never below clip(rest), so a pixel where the student's picture is darker than that in
    some channel keeps at least that error; with A <= 0 likewise where it is brighter.  With
    one light x is, at each pixel, a multiple of that light's weights: a picture whose
    difference from rest has another colour keeps an error whatever the multiple
    (``_off_the_line``).  If those errors alone, over the judged pixels, are past what
    ``Fit.explains`` allows (mean or 95th percentile), no fit can explain the picture and
    none need be searched (fits that explain nothing are never reported).  Exact: bounds,
    not estimates.
    """
    if not np.all(weights >= 0.0):
        return False  # a negative colour: x may be negative, and the bounds do not hold
    floor = np.clip(rest, 0.0, 1.0)
    limit = min(EXPLAINS_MEAN, CLOSER_RATIO * max(ref_err, 1e-12))
    line = _off_the_line(rest, y, weights[0]) if len(weights) == 1 else 0.0
    for below in (channel_max(np.maximum(floor - y, 0.0)), channel_max(np.maximum(y - floor, 0.0))):
        mean, p95 = _order_stats(np.maximum(below, line)[visible])
        if mean <= limit and p95 <= EXPLAINS_P95:
            return False  # a fit with this sign of A might explain it: search
    return True


# What the floating-point arithmetic of a prediction may add to or take from the exact line
# rest + t * w (a few roundings of values near 1): the bound below gives this much away.
_ROUNDING = 1e-12


def _off_the_line(rest: np.ndarray, y: np.ndarray, w: np.ndarray) -> np.ndarray:
    """(n,) a lower bound, per pixel, on max_c |clip(rest_c + t w_c) - y_c| over every real t.

    For two channels a, b the best t leaves |w_b (y_a - r_a) - w_a (y_b - r_b)| / (w_a + w_b)
    in the worse of them, unless clipping cuts a channel's error short; clipping brings a
    channel no closer to y than y's distance to 0 or 1 (d).  So each pair gives
    min(that, d_a, d_b), and a channel without weight its fixed error.
    """
    d = np.minimum(np.abs(y), np.abs(1.0 - y))
    r = y - rest
    out = np.zeros(len(y))
    for a, b in ((0, 1), (0, 2), (1, 2)):
        wa, wb = w[:, a], w[:, b]
        total = wa + wb
        with np.errstate(invalid="ignore", divide="ignore"):
            pair = np.where(total > 0.0, np.abs(wb * r[:, a] - wa * r[:, b]) / total,
                            np.maximum(np.abs(r[:, a]), np.abs(r[:, b])))
        out = np.maximum(out, np.minimum(np.minimum(pair - _ROUNDING, d[:, a]), d[:, b]))
    fixed = np.abs(np.clip(rest, 0.0, 1.0) - y)  # a channel the light does not reach
    return np.maximum(out, channel_max(np.where(w > 0.0, 0.0, fixed)))


def _fit_power(model, viewer, logs, weights, target, rest_k, y, visible, search, shininess, ref_err) -> Fit:
    """k (and the amplitude, in closed form) minimising the squared error of rest + A * sum_i w_i base_i^k."""
    t = target[search]
    lg, w = logs[:, search], weights[:, search]

    def costs(logks: np.ndarray) -> np.ndarray:
        with np.errstate(invalid="ignore", over="ignore"):
            x = np.einsum("kmn,mnc->knc", np.exp(np.exp(logks)[:, None, None] * lg[None]), w)
        xx = (x * x).sum(axis=(1, 2))
        xt = (x * t[None]).sum(axis=(1, 2))
        scale = np.where(xx > 0, xt / np.where(xx > 0, xx, 1.0), 0.0)
        return ((scale[:, None, None] * x - t[None]) ** 2).sum(axis=(1, 2))

    # Four vectorised passes over log k, each a finer grid around the last minimum (the last
    # step is about 0.7 % of k).
    lo, hi = np.log(K_RANGE[0]), np.log(K_RANGE[1])
    for _ in range(4):
        grid = np.linspace(lo, hi, 12)
        i = int(np.nanargmin(costs(grid)))
        lo, hi = grid[max(i - 1, 0)], grid[min(i + 1, len(grid) - 1)]
    logk = (lo + hi) / 2.0
    with np.errstate(invalid="ignore", over="ignore"):
        x = np.einsum("mn,mnc->nc", np.exp(np.exp(logk) * logs), weights)
    denom = float((x * x).sum())
    scale = float((x * target).sum()) / denom if denom > 0 else 0.0
    err, p95 = _errors(rest_k + scale * x, y, visible)
    return Fit("highlight", model, (("k", float(np.exp(logk))), ("scale", scale), ("shininess", shininess)),
               err, p95, ref_err, int(visible.sum()), viewer=viewer)


def fit_attenuation(student: np.ndarray, g: PixelGeometry, lights: list[LightAtPixels],
                    lighting: Lighting) -> list[Fit]:
    """For each light, fit its attenuation factor with every other part as the reference has it.

    Per pixel the factor is a = (student - rest) . B / (B . B), B the light's
    unattenuated contribution; then 1/a = c + l d + q d^2 by least squares
    (weighted by a^2, so that the errors are in the picture's units) and
    a = constant.  Directional lights use d = |position.xyz - P|, which is
    what a shader that treats their position as a point computes.
    """
    ref = reference_colour(g, lights, lighting)
    base_keep = (np.all(student < CLAMPED, axis=-1) & np.all(ref < CLAMPED, axis=-1)
                 & np.all(np.isfinite(student), axis=-1) & np.all(np.isfinite(ref), axis=-1))
    fits = []
    for i, li in enumerate(lights):
        B = _contribution(li, _highlight(li, g, li.n_dot_h), np.ones(len(g.P)))
        others = ref - li.attenuation[:, None] * B
        strength = np.linalg.norm(B, axis=-1)
        keep = base_keep & (strength > 0.05) & np.isfinite(li.distance)
        if keep.sum() < MIN_PIXELS:
            continue
        y, Bk, Ok, d = student[keep], B[keep], others[keep], li.distance[keep]
        a = np.einsum("ij,ij->i", y - Ok, Bk) / np.einsum("ij,ij->i", Bk, Bk)
        ref_err, _ = _errors(ref[keep], y)
        # a = constant (least squares in the picture's units).
        const = float(np.einsum("ij,ij->", y - Ok, Bk) / np.einsum("ij,ij->", Bk, Bk))
        err, p95 = _errors(Ok + const * Bk, y)
        fits.append(Fit("attenuation", "constant", (("a", const),), err, p95, ref_err, int(keep.sum()), light=i))
        good = a > 1e-3
        if good.sum() >= MIN_PIXELS and np.ptp(d[good]) > 1e-3:
            w = a[good] ** 2
            X = np.stack([np.ones(good.sum()), d[good], d[good] ** 2], axis=-1)
            coef, *_ = np.linalg.lstsq(X * w[:, None], (1.0 / a[good]) * w, rcond=None)
            with np.errstate(divide="ignore", invalid="ignore"):
                pred_a = 1.0 / (coef[0] + coef[1] * d + coef[2] * d * d)
            # A quadratic in d over the narrow range of distances a scene spans bends to fit
            # almost anything; only the models a shader writes (no negative coefficient) count.
            plausible = bool(np.all(coef >= -NEGATIVE_COEFFICIENT * np.abs(coef).max()))
            if plausible and np.all(np.isfinite(pred_a)):
                err, p95 = _errors(Ok + pred_a[:, None] * Bk, y)
                fits.append(Fit("attenuation", "inverse-quadratic",
                                (("c", float(coef[0])), ("l", float(coef[1])), ("q", float(coef[2]))),
                                err, p95, ref_err, int(keep.sum()), light=i))
    return fits
