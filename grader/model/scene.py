"""Scenes as plain data: camera, objects, materials and lights.

Every value is already resolved (defaults applied, presets expanded, light
positions in eye space), so a renderer or an oracle never needs to know how
the scene file was written.  Defaults are OpenGL 2.1's (section 2.14.1,
Table 2.10), not the lecture's; see docs/scenes.md for where they differ.
"""
from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Optional

from .spots import REFERENCE_FALLOFF

Vec3 = tuple[float, float, float]
Vec4 = tuple[float, float, float, float]

MAX_LIGHTS = 8


@dataclass(frozen=True)
class Camera:
    eye: Vec3 = (0.0, 0.0, 5.0)
    target: Vec3 = (0.0, 0.0, 0.0)
    up: Vec3 = (0.0, 1.0, 0.0)
    fovy: float = 45.0  # degrees, full vertical field of view
    near: float = 0.1
    far: float = 100.0


@dataclass(frozen=True)
class Material:
    """OpenGL material (glMaterial); defaults from Table 2.10."""

    ambient: Vec4 = (0.2, 0.2, 0.2, 1.0)
    diffuse: Vec4 = (0.8, 0.8, 0.8, 1.0)
    specular: Vec4 = (0.0, 0.0, 0.0, 1.0)
    emission: Vec4 = (0.0, 0.0, 0.0, 1.0)
    shininess: float = 0.0


@dataclass(frozen=True)
class Light:
    """One OpenGL light (glLight), already in eye space.

    ``position.w == 0`` makes a directional light whose xyz points towards the
    light; ``spot_cutoff == 180`` means "not a spotlight".  ``spot_falloff`` names
    how a spot fades (model/spots.py: OpenGL's pow(s, exponent) inside a hard cone,
    unless a course's fade is drawn), ``spot_inner_cutoff`` the inner cone in degrees
    of a fade between two cones (None: the scene gives none).
    """

    ambient: Vec4 = (0.0, 0.0, 0.0, 1.0)
    diffuse: Vec4 = (0.0, 0.0, 0.0, 1.0)
    specular: Vec4 = (0.0, 0.0, 0.0, 1.0)
    position: Vec4 = (0.0, 0.0, 1.0, 0.0)
    spot_direction: Vec3 = (0.0, 0.0, -1.0)
    spot_exponent: float = 0.0
    spot_cutoff: float = 180.0
    constant_attenuation: float = 1.0
    linear_attenuation: float = 0.0
    quadratic_attenuation: float = 0.0
    spot_inner_cutoff: Optional[float] = None
    spot_falloff: str = REFERENCE_FALLOFF

    @property
    def kind(self) -> str:
        if self.position[3] == 0.0:
            return "directional"
        return "point" if self.spot_cutoff == 180.0 else "spot"


@dataclass(frozen=True)
class Transform:
    """Model transform applied as T * R * S (scale first, then rotate, then translate).

    ``rotations`` is a list of (axis, degrees) applied in order, the first one
    innermost (nearest the object).  Scales may be non-uniform and negative.
    """

    translate: Vec3 = (0.0, 0.0, 0.0)
    rotations: tuple[tuple[Vec3, float], ...] = ()
    scale: Vec3 = (1.0, 1.0, 1.0)


@dataclass(frozen=True)
class MeshSpec:
    """How to make the object's triangles.

    ``primitive`` names a trimesh.creation function (icosphere, uv_sphere,
    torus, box, cylinder, capsule, cone, annulus) with its keyword
    ``params``; or ``file`` names a mesh file (relative paths are resolved by
    the loader).  ``normals`` is "smooth" (per-vertex normals of the mesh) or
    "faceted" (each triangle's corners carry the face normal, as flat shading
    needs) or "stored" (a PLY file's own per-vertex normals, for data no
    primitive gives: zero-length or cancelling normals).  ``normal_scale`` multiplies every normal (scenes that test
    renormalisation store deliberately non-unit normals).  ``normal_jitter``
    j in [0, 1) gives each vertex its own length factor in [1 - j, 1 + j]
    (a fixed seed, so the scene is the same every time): normals of unequal
    length pull the interpolated direction unless they are normalised per
    vertex.
    """

    primitive: Optional[str] = "icosphere"
    params: tuple[tuple[str, object], ...] = ()
    file: Optional[str] = None
    normals: str = "smooth"
    normal_scale: float = 1.0
    normal_jitter: float = 0.0


@dataclass(frozen=True)
class SceneObject:
    name: str
    mesh: MeshSpec
    transform: Transform = field(default_factory=Transform)
    material: Material = field(default_factory=Material)


@dataclass(frozen=True)
class Lighting:
    """Everything the lighting equation needs besides the material."""

    lights: tuple[Light, ...] = ()
    global_ambient: Vec4 = (0.2, 0.2, 0.2, 1.0)
    local_viewer: bool = False


@dataclass(frozen=True)
class Scene:
    name: str
    description: str
    camera: Camera
    width: int
    height: int
    objects: tuple[SceneObject, ...]
    lighting: Lighting
    background: Vec4 = (0.0, 0.0, 0.0, 0.0)
    source: Optional[str] = None  # the file it came from, for messages
    tags: tuple[str, ...] = ()

    @property
    def aspect(self) -> float:
        return self.width / self.height

    def with_size(self, width: int, height: int) -> "Scene":
        return replace(self, width=width, height=height)
