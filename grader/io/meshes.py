"""Scene objects -> triangle soups: per-corner positions and normals, built with trimesh.

The renderer draws ``GL_TRIANGLES`` straight from these arrays (no index
buffer), so flat shading can give every corner its face's normal.  Winding is
trimesh's: counter-clockwise seen from outside.

Normals come from the faces ("smooth", "faceted"), except for ``normals =
"stored"``: the per-vertex normals written in a PLY file (``nx ny nz``), used
exactly as written, zero-length ones included.  Extreme scenes use that for
zero-length normals and normals that cancel when interpolated, which no mesh
built from its faces has.
"""
from __future__ import annotations

import inspect
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path
from typing import Callable, Optional

import numpy as np
import trimesh
import trimesh.creation
import trimesh.exchange.ply

from ..model.scene import MeshSpec, SceneObject


def plane(size: float = 2.0, subdivisions: int = 1) -> trimesh.Trimesh:
    """A ``size`` x ``size`` square in the XZ plane (y = 0), centred, normal +y.

    It is split into ``subdivisions`` x ``subdivisions`` quads of two
    triangles each, so per-vertex lighting has vertices to work with.
    """
    n = int(subdivisions)
    if n < 1:
        raise ValueError("plane subdivisions must be >= 1")
    s = np.linspace(-size / 2.0, size / 2.0, n + 1)
    x, z = np.meshgrid(s, s)  # x varies along a row, z down the rows
    vertices = np.column_stack([x.ravel(), np.zeros(x.size), z.ravel()])
    idx = np.arange((n + 1) ** 2).reshape(n + 1, n + 1)
    a, b = idx[:-1, :-1].ravel(), idx[:-1, 1:].ravel()  # (x0, z0), (x1, z0)
    c, d = idx[1:, 1:].ravel(), idx[1:, :-1].ravel()  # (x1, z1), (x0, z1)
    faces = np.concatenate([np.column_stack([a, d, c]), np.column_stack([a, c, b])])
    return trimesh.Trimesh(vertices=vertices, faces=faces, process=False)


PRIMITIVES: dict[str, Callable[..., trimesh.Trimesh]] = {
    "icosphere": trimesh.creation.icosphere,
    "uv_sphere": trimesh.creation.uv_sphere,
    "torus": trimesh.creation.torus,
    "box": trimesh.creation.box,
    "cylinder": trimesh.creation.cylinder,
    "capsule": trimesh.creation.capsule,
    "cone": trimesh.creation.cone,
    "plane": plane,
}

# Keyword arguments a scene may not pass: the object's own transform does that job.
_RESERVED = {"transform"}


def primitive_parameters(name: str) -> dict[str, inspect.Parameter]:
    """The keyword parameters a scene file may give for primitive ``name``."""
    sig = inspect.signature(PRIMITIVES[name])
    return {
        p.name: p
        for p in sig.parameters.values()
        if p.kind in (p.POSITIONAL_OR_KEYWORD, p.KEYWORD_ONLY) and p.name not in _RESERVED
    }


@dataclass(frozen=True, eq=False)
class TriangleSoup:
    positions: np.ndarray  # (3n, 3) float32, object space, triangle corners in order
    normals: np.ndarray  # (3n, 3) float32, object space (times normal_scale)
    mesh: trimesh.Trimesh  # the source mesh (for pyrender / inspection); do not modify

    @property
    def triangle_count(self) -> int:
        return len(self.positions) // 3


NORMAL_MODES = ("smooth", "faceted", "stored")


@dataclass(frozen=True, eq=False)
class PlyData:
    vertices: np.ndarray  # (v, 3) float64, as written
    faces: np.ndarray  # (f, 3) int64
    normals: Optional[np.ndarray]  # (v, 3) float64 as written, or None if the file has none


def read_ply(path: str | Path) -> PlyData:
    """A PLY file's vertices, triangles and stored per-vertex normals, unaltered.

    ``trimesh.load`` recomputes normals from the faces; its PLY reader
    (``trimesh.exchange.ply.load_ply``) hands back the file's own ``nx ny nz``,
    which is what ``normals = "stored"`` needs.  Raises ValueError for a file
    without triangles or with polygons that are not triangles.
    """
    with open(path, "rb") as f:
        kw = trimesh.exchange.ply.load_ply(f)
    faces = kw.get("faces")
    if faces is None or len(faces) == 0:
        raise ValueError("the PLY file has no faces")
    faces = np.asarray(faces)
    if faces.ndim != 2 or faces.shape[1] != 3:
        raise ValueError("the PLY file's faces must all be triangles")
    normals = kw.get("vertex_normals")
    return PlyData(vertices=np.asarray(kw["vertices"], dtype=np.float64), faces=faces.astype(np.int64),
                   normals=None if normals is None else np.asarray(normals, dtype=np.float64))


def _resolve(spec: MeshSpec, base_dir: Optional[Path]) -> Path:
    path = Path(spec.file)
    if not path.is_absolute() and base_dir is not None:
        path = Path(base_dir) / path
    return path


def make_trimesh(spec: MeshSpec, base_dir: Optional[Path] = None) -> trimesh.Trimesh:
    """The source mesh of ``spec``: a primitive, or a mesh file's vertices and faces as written."""
    if spec.file is not None:
        path = _resolve(spec, base_dir)
        if spec.normals == "stored":
            ply = read_ply(path)
            return trimesh.Trimesh(vertices=ply.vertices, faces=ply.faces, process=False)
        loaded = trimesh.load(str(path), force="mesh", process=False)
        # Only positions and faces count: normals always come from the faces, as for primitives.
        return trimesh.Trimesh(vertices=loaded.vertices, faces=loaded.faces, process=False)
    if spec.primitive not in PRIMITIVES:
        raise ValueError(f"unknown primitive {spec.primitive!r}")
    return PRIMITIVES[spec.primitive](**dict(spec.params))


@lru_cache(maxsize=128)
def _soup(spec: MeshSpec, base_dir: Optional[Path]) -> TriangleSoup:
    mesh = make_trimesh(spec, base_dir)
    faces = np.asarray(mesh.faces)
    positions = np.asarray(mesh.vertices, dtype=np.float64)[faces].reshape(-1, 3)
    if spec.normals == "faceted":
        normals = np.repeat(np.asarray(mesh.face_normals, dtype=np.float64), 3, axis=0)
    elif spec.normals == "smooth":
        normals = np.asarray(mesh.vertex_normals, dtype=np.float64)[faces].reshape(-1, 3)
    elif spec.normals == "stored":
        if spec.file is None:
            raise ValueError('normals = "stored" needs a mesh file (PLY with nx, ny, nz)')
        stored = read_ply(_resolve(spec, base_dir)).normals
        if stored is None:
            raise ValueError(f"{spec.file}: the PLY file stores no vertex normals (nx, ny, nz)")
        normals = stored[faces].reshape(-1, 3)
    else:
        raise ValueError(f"unknown normals mode {spec.normals!r}")
    positions = positions.astype(np.float32)
    normals = normals * spec.normal_scale
    if spec.normal_jitter:
        # One length factor per mesh vertex (smooth) or per face (faceted), so a
        # vertex shared by triangles keeps one normal.
        rng = np.random.default_rng(0)
        if spec.normals in ("smooth", "stored"):
            factors = rng.uniform(1 - spec.normal_jitter, 1 + spec.normal_jitter, len(mesh.vertices))[faces].reshape(-1)
        else:
            factors = np.repeat(rng.uniform(1 - spec.normal_jitter, 1 + spec.normal_jitter, len(faces)), 3)
        normals = normals * factors[:, None]
    normals = normals.astype(np.float32)
    positions.setflags(write=False)
    normals.setflags(write=False)
    return TriangleSoup(positions=positions, normals=normals, mesh=mesh)


def build_mesh(obj: SceneObject, base_dir: Optional[Path] = None) -> TriangleSoup:
    """The triangles of ``obj`` (cached per MeshSpec and base_dir; arrays are read-only).

    ``base_dir`` resolves a relative ``mesh.file``; the scene loader already
    stores absolute paths, so it only matters for hand-made MeshSpecs.
    """
    return _soup(obj.mesh, None if base_dir is None else Path(base_dir))
