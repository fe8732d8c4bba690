"""Scene objects -> triangle soups: per-corner positions and normals, built with trimesh.

trimesh is imported only when a soup is not in the geometry cache
(io/array_cache.py) or when its source mesh is asked for (``soup.mesh``);
the primitives' parameters a scene may give are data here (``PRIMITIVE_PARAMETERS``,
checked against trimesh's signatures by the tests), so loading a scene needs
no trimesh either.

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

import hashlib
import inspect
from dataclasses import dataclass
from functools import cached_property, lru_cache
from pathlib import Path
from typing import TYPE_CHECKING, Callable, Optional

import numpy as np

from ..model.scene import MeshSpec, SceneObject
from . import array_cache

if TYPE_CHECKING:  # pragma: no cover
    import trimesh


def plane(size: float = 2.0, subdivisions: int = 1) -> "trimesh.Trimesh":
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
    import trimesh

    return trimesh.Trimesh(vertices=vertices, faces=faces, process=False)


_REQUIRED = inspect.Parameter.empty
# The keyword parameters a scene file may give each primitive: (kind, default),
# kind "int", "float" or "array" (how the scene loader types the value), default
# _REQUIRED where the function has none.  This is trimesh.creation's signature
# written down (the object's own transform replaces trimesh's ``transform``);
# tests/test_array_cache.py compares it with the installed trimesh.
PRIMITIVE_PARAMETERS: dict[str, dict[str, tuple[str, object]]] = {
    "icosphere": {"subdivisions": ("int", 3), "radius": ("float", 1.0)},
    "uv_sphere": {"radius": ("float", 1.0), "count": ("array", None)},
    "torus": {"major_radius": ("float", _REQUIRED), "minor_radius": ("float", _REQUIRED),
              "major_sections": ("int", 32), "minor_sections": ("int", 32)},
    "box": {"extents": ("array", None), "bounds": ("array", None)},
    "cylinder": {"radius": ("float", _REQUIRED), "height": ("float", None), "sections": ("int", None),
                 "segment": ("array", None)},
    "capsule": {"height": ("float", 1.0), "radius": ("float", 1.0), "count": ("array", None)},
    "cone": {"radius": ("float", _REQUIRED), "height": ("float", _REQUIRED), "sections": ("int", None)},
    "plane": {"size": ("float", 2.0), "subdivisions": ("int", 1)},
}
PRIMITIVES = tuple(PRIMITIVE_PARAMETERS)


def primitive_function(name: str) -> Callable[..., "trimesh.Trimesh"]:
    """The function that builds primitive ``name`` (imports trimesh)."""
    if name == "plane":
        return plane
    if name not in PRIMITIVE_PARAMETERS:
        raise ValueError(f"unknown primitive {name!r}")
    import trimesh.creation

    return getattr(trimesh.creation, name)


def primitive_parameters(name: str) -> dict[str, inspect.Parameter]:
    """The keyword parameters a scene file may give for primitive ``name``, annotated by kind."""
    return {k: inspect.Parameter(k, inspect.Parameter.KEYWORD_ONLY, default=default, annotation=kind)
            for k, (kind, default) in PRIMITIVE_PARAMETERS[name].items()}


@dataclass(frozen=True, eq=False)
class TriangleSoup:
    positions: np.ndarray  # (3n, 3) float32, object space, triangle corners in order
    normals: np.ndarray  # (3n, 3) float32, object space (times normal_scale)
    spec: MeshSpec
    base_dir: Optional[Path] = None

    @property
    def triangle_count(self) -> int:
        return len(self.positions) // 3

    @cached_property
    def mesh(self) -> "trimesh.Trimesh":
        """The source mesh (for pyrender / inspection; built with trimesh on first use); do not modify."""
        return make_trimesh(self.spec, self.base_dir)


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
    import trimesh.exchange.ply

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


_RAW_SCHEMA = {"vertices": ("float64", (None, 3)), "faces": ("int64", (None, 3))}


def read_mesh_file(path: str | Path, stored_normals: bool) -> PlyData:
    """A mesh file's vertices and triangles as written (and, with ``stored_normals``, its PLY
    normals), through the geometry cache: trimesh reads the file only on a miss.

    Raises what trimesh or ``read_ply`` raise for a file they cannot read.
    """
    path = Path(path)
    key = hashlib.sha256("\n".join([array_cache.FORMAT, "raw", _builder_stamp(), str(stored_normals),
                                     path.suffix.lower(), array_cache.file_sha256(path)]).encode()).hexdigest()
    schema = {**_RAW_SCHEMA, **({"normals": ("float64", (None, 3))} if stored_normals else {})}
    cached = array_cache.load(key, schema)
    if cached is None and stored_normals:  # a PLY without normals is stored without them
        cached = array_cache.load(key, _RAW_SCHEMA)
    if cached is not None:
        return PlyData(cached["vertices"], cached["faces"], cached.get("normals"))
    if stored_normals:
        data = read_ply(path)
    else:
        import trimesh

        mesh = trimesh.load(str(path), force="mesh", process=False)
        data = PlyData(np.asarray(mesh.vertices, dtype=np.float64), np.asarray(mesh.faces, dtype=np.int64), None)
    arrays = {"vertices": data.vertices, "faces": data.faces}
    if data.normals is not None:
        arrays["normals"] = data.normals
    array_cache.store(key, arrays)
    return data


def _resolve(spec: MeshSpec, base_dir: Optional[Path]) -> Path:
    path = Path(spec.file)
    if not path.is_absolute() and base_dir is not None:
        path = Path(base_dir) / path
    return path


def make_trimesh(spec: MeshSpec, base_dir: Optional[Path] = None) -> "trimesh.Trimesh":
    """The source mesh of ``spec``: a primitive, or a mesh file's vertices and faces as written."""
    import trimesh

    if spec.file is not None:
        path = _resolve(spec, base_dir)
        if spec.normals == "stored":
            ply = read_ply(path)
            return trimesh.Trimesh(vertices=ply.vertices, faces=ply.faces, process=False)
        loaded = trimesh.load(str(path), force="mesh", process=False)
        # Only positions and faces count: normals always come from the faces, as for primitives.
        return trimesh.Trimesh(vertices=loaded.vertices, faces=loaded.faces, process=False)
    return primitive_function(spec.primitive)(**dict(spec.params))


@lru_cache(maxsize=1)
def _builder_stamp() -> str:
    """What, besides the spec and the file, decides a soup's arrays: this code, numpy, trimesh."""
    code = hashlib.sha256(Path(__file__).read_bytes()).hexdigest()
    return f"{code}|numpy {np.__version__}|{array_cache.distribution_stamp('trimesh')}"


def soup_key(spec: MeshSpec, base_dir: Optional[Path]) -> str:
    """The cache key of ``spec``'s arrays: every input hashed, a mesh file by its bytes."""
    parts = [array_cache.FORMAT, _builder_stamp(), repr((spec.primitive, spec.params, spec.normals,
                                                             float(spec.normal_scale), float(spec.normal_jitter)))]
    if spec.file is not None:
        path = _resolve(spec, base_dir)
        parts.append(f"{path.suffix.lower()}:{array_cache.file_sha256(path)}")
    return hashlib.sha256("\n".join(parts).encode()).hexdigest()


_SOUP_SCHEMA = {"positions": ("float32", (None, 3)), "normals": ("float32", (None, 3))}


@lru_cache(maxsize=128)
def _soup(spec: MeshSpec, base_dir: Optional[Path]) -> TriangleSoup:
    try:
        key = soup_key(spec, base_dir)
    except OSError:  # an unreadable mesh file: building it below says why
        key = None
    cached = array_cache.load(key, _SOUP_SCHEMA) if key else None
    if cached is not None and len(cached["positions"]) == len(cached["normals"]) \
            and len(cached["positions"]) % 3 == 0 and len(cached["positions"]):
        return TriangleSoup(cached["positions"], cached["normals"], spec, base_dir)
    soup = _build_soup(spec, base_dir)
    if key:
        array_cache.store(key, {"positions": soup.positions, "normals": soup.normals})
    return soup


def smooth_normals(mesh) -> np.ndarray:
    """trimesh's angle-weighted vertex normals, always by its loop: ``mesh.vertex_normals`` sums
    with scipy.sparse where scipy is importable and falls back to the loop (logging a traceback)
    where not, and the two differ in the last bits (3e-16).  A student's plain install has no
    scipy, a teacher's has: the loop gives both the same normals."""
    from trimesh import geometry

    return np.asarray(geometry.weighted_vertex_normals(len(mesh.vertices), mesh.faces, mesh.face_normals,
                                                       mesh.face_angles, use_loop=True), dtype=np.float64)


def _build_soup(spec: MeshSpec, base_dir: Optional[Path]) -> TriangleSoup:
    mesh = make_trimesh(spec, base_dir)
    faces = np.asarray(mesh.faces)
    positions = np.asarray(mesh.vertices, dtype=np.float64)[faces].reshape(-1, 3)
    if spec.normals == "faceted":
        normals = np.repeat(np.asarray(mesh.face_normals, dtype=np.float64), 3, axis=0)
    elif spec.normals == "smooth":
        normals = smooth_normals(mesh)[faces].reshape(-1, 3)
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
    soup = TriangleSoup(positions=positions, normals=normals, spec=spec, base_dir=base_dir)
    soup.__dict__["mesh"] = mesh  # already built: the cached property need not build it again
    return soup


def build_mesh(obj: SceneObject, base_dir: Optional[Path] = None) -> TriangleSoup:
    """The triangles of ``obj`` (cached per MeshSpec and base_dir; arrays are read-only).

    ``base_dir`` resolves a relative ``mesh.file``; the scene loader already
    stores absolute paths, so it only matters for hand-made MeshSpecs.
    """
    return _soup(obj.mesh, None if base_dir is None else Path(base_dir))
