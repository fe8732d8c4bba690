"""What a scene needs for grading, computed once and kept warm.

For one scene: its GL objects, the geometry probe, and per (reference
program, term) the reference render and the comparison masks.  Mutant
renders are cached here too, so a worker that grades a class renders each
mutant at most once per configuration.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Optional

import numpy as np

from ..compare.masks import CompareMasks, edge_band, triangle_values
from ..compare.oracle import as_uploaded, shade
from ..compare.probe_oracle import degenerate_by_object, eye_corners, probe_dont_care, shade_probe
from ..gl.render import GeometryProbe, RenderedImage, SceneRenderer
from ..model import matrices
from ..model.scene import Scene
from ..model.message import N_, Message, joined, say
from ..model.terms import isolate_term
from . import warm_cache

PER_VERTEX = {"gouraud", "flat"}

# likely_nan_cause() looks for a length that is zero in float32 terms.  A unit
# normal's length is 1, so one under ZERO_LENGTH is a zero (or collapsed) normal;
# a distance is "zero" when it is under ZERO_LENGTH times the scene's size, the
# largest coordinate seen (TINY_SCALE only keeps that size from being 0 itself).
ZERO_LENGTH = 1e-3
TINY_SCALE = 1e-30
# A cause is named only when it explains most of the NaN pixels, not a few.
MOST_PIXELS = 0.5


@dataclass
class SceneState:
    scene: Scene
    renderer: SceneRenderer
    probe: GeometryProbe
    # What identifies this state among a session's (scene name, varied parts, seed):
    # a cache key that stays valid, unlike id(), which Python reuses after a release.
    key: tuple = ()
    references: dict[tuple[str, str], RenderedImage] = field(default_factory=dict)
    masks: dict[tuple[str, str], CompareMasks] = field(default_factory=dict)
    mutants: dict[tuple[str, str, str], RenderedImage] = field(default_factory=dict)
    # (program or mutant, term, probe id) -> its colour under that probe; and the check's
    # uploaded scene per term (grading/behaviour.py)
    probes: dict[tuple[str, str, str], object] = field(default_factory=dict)
    pictures: dict[tuple[int, int, str], bytes] = field(default_factory=dict)  # PNGs shared by every student
    cache_key: Optional[str] = None  # warm_cache.scene_key: this state's entries on disk (None: not cached)
    # Per pixel of the probe, what describe_difference's regions are made of (_region_terms):
    # the same for every student, so worked out once, not once per failing check.
    region_terms: Optional[dict[str, np.ndarray]] = None

    @classmethod
    def create(cls, ctx, scene: Scene, key: tuple = (), cache_key: Optional[str] = None) -> "SceneState":
        """The scene's GL objects and probe; with ``cache_key``, the probe, masks and renders come from
        the disk cache where a process before this one computed them (warm_cache.py)."""
        renderer = SceneRenderer(ctx, scene)
        probe = warm_cache.load_probe(cache_key, scene)
        if probe is None:
            probe = renderer.probe()
            warm_cache.store_probe(cache_key, probe)
        return cls(scene, renderer, probe, key, cache_key=cache_key)

    def materials(self, term: str):
        return [o.material for o in isolate_term(self.scene, term).objects]

    def mask(self, program: str, term: str) -> CompareMasks:
        key = (program, term)
        if key not in self.masks:
            masks = warm_cache.load_masks(self.cache_key, self.scene, program, term)
            if masks is None:
                masks = self._build_masks(program, term)
                warm_cache.store_masks(self.cache_key, program, term, masks)
            self.masks[key] = masks
        return self.masks[key]

    def _build_masks(self, program: str, term: str) -> CompareMasks:
        probe = self.probe
        # The oracle sees the uniforms as the shader does, rounded to float32.
        scene = as_uploaded(isolate_term(self.scene, term))
        degenerate = degenerate_by_object(self.renderer.meshes, self.renderer.view_model)
        if program in PER_VERTEX:
            dont_care, reasons = self._per_vertex_dont_care(scene, degenerate)
        else:
            # What phong.frag receives: normals normalised per vertex, then interpolated.
            shading = shade_probe(probe, scene, degenerate)
            dont_care, reasons = shading.dont_care, shading.reasons
        faceted = [i for i, o in enumerate(scene.objects) if program == "flat" or o.mesh.normals == "faceted"]
        band = edge_band(probe.object_id, probe.primitive_id, faceted)
        return CompareMasks(probe.coverage, band, dont_care, reasons)

    def _per_vertex_dont_care(self, scene: Scene, degenerate) -> tuple[np.ndarray, dict[str, int]]:
        """The decisions are taken at the vertices: a triangle with any corner near a
        boundary is don't-care as a whole (then dilated like the per-pixel decisions)."""
        probe = self.probe
        per_object: list[list[np.ndarray]] = [[], [], [], []]  # terminator, cone edge, undefined, near-undefined
        for i, (obj, mesh, vm) in enumerate(zip(scene.objects, self.renderer.meshes, self.renderer.view_model)):
            if not (probe.object_id == i).any():
                for values in per_object:
                    values.append(np.zeros(0))
                continue
            P = eye_corners(mesh.positions, vm)
            N = mesh.normals.astype(np.float64) @ matrices.normal_matrix(vm).T
            s = shade(P, N, scene.lighting, obj.material)
            for values, corners, reduce in zip(per_object, (s.terminator, s.cone_edge, s.undefined, s.near_undefined),
                                               (np.min, np.min, np.any, np.min)):
                values.append(reduce(np.asarray(corners).reshape(-1, 3), axis=1))
        ids = probe.object_id, probe.primitive_id
        terminator, cone, near = (triangle_values(*ids, per_object[k], fill=np.inf) for k in (0, 1, 3))
        undefined = triangle_values(*ids, per_object[2], fill=False).astype(bool)
        return probe_dont_care(probe, terminator, cone, undefined, near, degenerate)

    def release(self) -> None:
        self.renderer.release()


def likely_nan_cause(state: SceneState, pixels: np.ndarray) -> Message:
    """A guess, from the scene's geometry at the NaN ``pixels``, of what divided by zero."""
    probe, lights = state.probe, state.scene.lighting.lights
    P = probe.position[pixels].astype(np.float64)
    scale = max(float(np.abs(P).max()), TINY_SCALE)
    if (np.linalg.norm(probe.normal[pixels], axis=-1) < ZERO_LENGTH).mean() > MOST_PIXELS:
        return say("the normal is (nearly) zero there, so normalize() of it is undefined: guard it or normalise "
                   "per vertex")
    for i, light in enumerate(lights):
        pos = np.asarray(light.position, dtype=np.float64)
        if pos[3] == 0.0:
            continue
        d = np.linalg.norm(pos[:3] / pos[3] - P, axis=-1)
        if d.min() < ZERO_LENGTH * scale:
            return say("light {i} sits on the surface (distance 0), so normalize(L - P) and the attenuation 1/d "
                       "divide by zero", i=i)
        if light.constant_attenuation == light.linear_attenuation == light.quadratic_attenuation == 0.0:
            return say("light {i} has kc = kl = kq = 0, so its attenuation divides by zero", i=i)
    if state.scene.lighting.local_viewer and float(np.linalg.norm(P, axis=-1).min()) < ZERO_LENGTH * scale:
        return say("the point is at the eye, so normalize(-P) is undefined")
    return say("a division by a zero length, normalize() of a zero vector (is l + v zero?) or pow() of a negative base")


# A failing pixel is said to lie on a decision boundary of the reference when its
# distance to it is below these (the don't-care set ends at 2e-3; see masks.py).
NEAR_TERMINATOR = 0.05  # |n.l|, about 3 degrees from grazing
NEAR_CONE_EDGE = 0.02  # |s - cos(cutoff)|


def describe_places(state: SceneState, program: str, term: str, pixels: np.ndarray, band: np.ndarray) -> list[dict]:
    """Where each of a few failing pixels lies: its x, y (from the top left) and a place,
    "the shadow terminator", "the spot cone's edge", "an edge or silhouette", or "" (none of these).

    Evaluates the float64 oracle at those pixels only, so it is cheap for a handful.
    """
    ys, xs = np.nonzero(pixels)
    out = [{"x": int(x), "y": int(y), "place": ""} for y, x in zip(ys, xs)]
    if not out:
        return out
    probe = state.probe
    scene = isolate_term(state.scene, term)
    for k, (y, x) in enumerate(zip(ys, xs)):
        i = int(probe.object_id[y, x])
        if i >= 0 and program not in PER_VERTEX:
            s = shade(probe.position[y, x][None], probe.normal[y, x][None], scene.lighting,
                      scene.objects[i].material, interpolated_normals=True)
            if float(s.terminator[0]) < NEAR_TERMINATOR:
                out[k]["place"] = N_("the shadow terminator")
                continue
            if float(s.cone_edge[0]) < NEAR_CONE_EDGE:
                out[k]["place"] = N_("the spot cone's edge")
                continue
        if band[y, x]:
            out[k]["place"] = N_("an edge or silhouette")
    return out


# How a picture that differs on many pixels differs, measured on the reference's geometry
# (describe_difference).  The regions are the places a lecture names, tried in this order
# (a pixel belongs to the first that holds it):
HIGHLIGHT_SHARE = 0.25  # the reference's isolated specular at least this share of its brightest
TERMINATOR_DOT = 0.1  # |n . l| below this for a light that lights the object: about 6 degrees from grazing
RIM_DOT = 0.25  # |n . v| below this: the surface turns away from the eye (about 75 degrees)
LIT_SHARE = 0.02  # the reference's isolated diffuse at least this share of its brightest
MOSTLY = 0.6  # "mostly on X": at least this share of the differing pixels
EVERYWHERE = 0.8  # "everywhere": the differing pixels are at least this share of the compared ones
SAME_SIGN = 0.8  # "brighter": at least this share of the differing pixels are brighter
CHANNEL_SHARE = 0.35  # a channel is named when its mean difference is this share of the largest one's
CHANNEL_NAMES = (N_("red"), N_("green"), N_("blue"))


def _region_terms(state: SceneState) -> dict[str, np.ndarray]:
    """Per pixel of the probe (every pixel, background included): the reference's isolated
    specular and diffuse (their largest channel; 0 off the objects), the smallest |n . l| over
    the lights that light anything, and |n . v|.  Elementwise, so a pixel's values are those a
    computation over any subset of the pixels gives."""
    if state.region_terms is not None:
        return state.region_terms
    probe = state.probe
    shape = probe.object_id.shape
    P = probe.position.reshape(-1, 3).astype(np.float64)
    N = probe.normal.reshape(-1, 3).astype(np.float64)
    n = N / np.maximum(np.linalg.norm(N, axis=-1, keepdims=True), 1e-12)
    v = -P / np.maximum(np.linalg.norm(P, axis=-1, keepdims=True), 1e-12)
    objects = probe.object_id.reshape(-1)
    specular, diffuse = np.zeros(len(P)), np.zeros(len(P))
    for term, out in (("specular", specular), ("diffuse", diffuse)):
        scene = isolate_term(state.scene, term)
        for i in np.unique(objects):
            at = objects == i
            if i < 0:
                continue
            out[at] = shade(P[at], N[at], scene.lighting, scene.objects[int(i)].material).colour[..., :3].max(axis=-1)
    terminator = np.full(len(P), np.inf)
    for light in state.scene.lighting.lights:
        if not np.any(np.asarray(light.diffuse[:3]) > 0.0):
            continue  # a light that lights nothing has no terminator to speak of
        pos = np.asarray(light.position, dtype=np.float64)
        l = pos[:3] / pos[3] - P if pos[3] != 0.0 else np.broadcast_to(pos[:3], P.shape)
        l = l / np.maximum(np.linalg.norm(l, axis=-1, keepdims=True), 1e-12)
        terminator = np.minimum(terminator, np.abs(np.einsum("ij,ij->i", n, l)))
    facing = np.abs(np.einsum("ij,ij->i", n, v))
    state.region_terms = {name: a.reshape(shape) for name, a in
                          (("specular", specular), ("diffuse", diffuse), ("terminator", terminator),
                           ("facing", facing))}
    return state.region_terms


def _regions(state: SceneState, pixels: np.ndarray) -> tuple[list[str], np.ndarray]:
    """The region names and, per pixel of ``pixels`` (a boolean image), the index of its
    region: from the probe's eye-space positions and normals and the scene's lights.  The
    highlight and the lit side are relative to the brightest of ``pixels``."""
    terms = _region_terms(state)
    specular, diffuse, terminator, facing = (terms[k][pixels] for k in ("specular", "diffuse", "terminator",
                                                                         "facing"))
    count = len(specular)
    names = [N_("the highlight"), N_("the shadow terminator"), N_("the rim"),
             N_("the lit side"), N_("the unlit side")]
    conditions = [
        specular >= HIGHLIGHT_SHARE * specular.max() if specular.max() > 0.0 else np.zeros(count, bool),
        terminator < TERMINATOR_DOT,
        facing < RIM_DOT,
        diffuse >= LIT_SHARE * diffuse.max() if diffuse.max() > 0.0 else np.zeros(count, bool),
    ]
    region = np.full(count, len(names) - 1)
    for k in reversed(range(len(conditions))):  # the first condition that holds wins
        region[conditions[k]] = k
    return names, region


def _channels(names: list) -> Message:
    """ "red, green and blue": each name a template (N_) or a message."""
    said = [n if isinstance(n, Message) else say(n) for n in names]
    if len(said) == 1:
        return said[0]
    return say("{some} and {last}", some=joined(said[:-1], ", "), last=said[-1])


def describe_difference(state: SceneState, student_rgb: np.ndarray, reference_rgb: np.ndarray,
                        compared: np.ndarray, bad: np.ndarray, pixel: float) -> Optional[Message]:
    """How the student's picture differs from the reference where it does: brighter or darker,
    in which channels, and where on the reference's geometry ("mostly on the highlight"), as
    a clause that ends the difference sentence (None when there is nothing to say).

    ``bad``: the pixels over the per-pixel threshold; when there are none (a check failed on
    its mean error), the pixels that differ by more than a fifth of ``pixel`` are described.
    """
    where = bad & compared
    if not where.any():
        delta = np.abs(student_rgb - reference_rgb).max(axis=-1)
        where = compared & np.isfinite(delta) & (delta > pixel / 5)
    if not where.any():
        return None
    d = (student_rgb[where] - reference_rgb[where]).astype(np.float64)
    if not np.isfinite(d).all():
        return None
    # Per pixel, the sign of its largest channel difference; per channel, the mean difference.
    strongest = d[np.arange(len(d)), np.abs(d).argmax(axis=-1)]
    brighter = float((strongest > 0).mean())
    mean = d.mean(axis=0)
    named = [c for c in range(3) if abs(mean[c]) >= CHANNEL_SHARE * np.abs(mean).max()]
    up = [CHANNEL_NAMES[c] for c in named if mean[c] > 0]
    down = [CHANNEL_NAMES[c] for c in named if mean[c] < 0]
    if up and down:
        how = say("a different colour: more {up}, less {down}", up=_channels(up), down=_channels(down))
    else:
        channels = say("in red, green and blue alike") if len(named) == 3 else say("in {channels}",
                                                                                   channels=_channels(up or down))
        others = [c for c in range(3) if c not in named]
        if others and np.abs(mean[others]).max() > pixel / 10:  # the other channels differ a little too
            channels = say("mostly {channels}", channels=channels)
        if brighter >= SAME_SIGN:
            how = say("brighter {channels}", channels=channels)
        elif brighter <= 1 - SAME_SIGN:
            how = say("darker {channels}", channels=channels)
        else:
            how = say("brighter on {share:.0%} of those pixels and darker on the rest", share=brighter)
    names, region = _regions(state, where)
    share = np.bincount(region, minlength=len(names)) / len(region)
    if where.sum() >= EVERYWHERE * compared.sum():
        place = say("nearly everywhere")
    else:
        order = [int(k) for k in np.argsort(-share) if share[k] > 0]
        if share[order[0]] >= MOSTLY:
            place = say("mostly on {region} ({share:.0%} of them)", region=say(names[order[0]]),
                        share=float(share[order[0]]))
        else:
            shown = [k for k in order if share[k] >= 0.1][:3]
            shares = [say("{region} ({share:.0%})", region=say(names[k]), share=float(share[k])) for k in shown]
            place = say("spread over {regions}", regions=_channels(shares))
    return say("yours is {how}, {place}", how=how, place=place)
