"""Scene files (TOML, format in docs/scenes.md) -> the frozen model of grader.model.scene.

Every value is checked as it is read; a mistake raises SceneError(file, dotted key, why),
e.g. ``lights[1].spot_cutoff``.  This module reads the camera, the objects (materials,
meshes, transforms) and the file as a whole, and finds scene files by name; the typed
table readers are scene_table.py's, the lights (moved into eye space) scene_lights.py's.
"""
from __future__ import annotations

import inspect
from functools import lru_cache
from pathlib import Path
from typing import Any, Optional

import numpy as np

from ..model.errors import SceneError
from ..model.matrices import view_matrix
from ..model.scene import MAX_LIGHTS, Camera, Lighting, Material, MeshSpec, Scene, SceneObject, Transform
from .locations import scenes_dir, scenes_dirs
from .meshes import NORMAL_MODES, PRIMITIVES, primitive_parameters, read_mesh_file
from .scene_lights import FIXED_FUNCTION_MAX, read_light, warn_cone_through_vertices, warn_half_vector
from .scene_table import (FLOAT32_MAX, FLOAT32_TINY, SceneTable, SceneWarning, closest, kind_name,  # noqa: F401
                          read_toml)  # SceneWarning: importers of scenes.py catch it from here

TOP_KEYS = ("name", "description", "tags", "camera", "image", "light_model", "lights", "objects")
CAMERA_KEYS = ("eye", "target", "up", "fovy", "near", "far")
COLOURS = ("ambient", "diffuse", "specular", "emission")
MATERIAL_KEYS = (*COLOURS, "shininess")


# -- sections --------------------------------------------------------------
def _camera(t: SceneTable) -> Camera:
    d = Camera()
    eye, target = t.vec("eye", 3, d.eye), t.vec("target", 3, d.target)
    up = t.vec("up", 3, d.up, nonzero=True)
    fovy, near, far = t.number("fovy", d.fovy), t.number("near", d.near), t.number("far", d.far)
    if not 0.0 < fovy < 180.0:
        t.fail("fovy", f"must be in (0, 180) degrees, got {fovy:g}")
    if near <= 0.0:
        t.fail("near", f"must be > 0 (the depth range is singular otherwise), got {near:g}")
    if far <= near:
        t.fail("far", f"must be greater than near ({near:g}), got {far:g}")
    forward = np.subtract(target, eye)
    if not forward.any():
        t.fail("target", "equals camera.eye: the view direction is undefined")
    side = np.cross(forward / np.linalg.norm(forward), np.divide(up, np.linalg.norm(up)))
    if np.linalg.norm(side) < 1e-6:
        t.fail("up", "is parallel to the view direction (target - eye): the camera is singular")
    return Camera(eye=eye, target=target, up=up, fovy=fovy, near=near, far=far)

def _material(t: SceneTable, base: Material) -> Material:
    kw: dict[str, Any] = {k: t.colour(k, getattr(base, k)) for k in COLOURS}
    kw["shininess"] = t.number("shininess", base.shininess, lo=0.0)
    if t.has("shininess") and kw["shininess"] > FIXED_FUNCTION_MAX:
        t.warn("shininess", "> 128: OpenGL's fixed function rejects it (GL_INVALID_VALUE)")
    return Material(**kw)


def _preset(t: SceneTable, k: str) -> Material:
    presets, name = load_materials(), t.raw(k)
    if not isinstance(name, str):
        t.fail(k, f"expected a preset name or a table, got {kind_name(name)}")
    if name not in presets:
        t.fail(k, f"unknown material preset {name!r}; " + closest(name, presets))
    return presets[name]


def _object_material(obj: SceneTable) -> Material:
    """``material = "brass"``, or a table of overrides on an optional preset (else OpenGL's)."""
    if not isinstance(obj.raw("material", None), dict):
        return _preset(obj, "material") if obj.has("material") else Material()
    t = obj.table("material", ("preset", *MATERIAL_KEYS))
    return _material(t, _preset(t, "preset") if t.has("preset") else Material())


def _param(t: SceneTable, prim: str, k: str, p: inspect.Parameter) -> Any:
    """One primitive keyword, typed by the annotation of the trimesh (or plane) function."""
    v, note = t.raw(k), str(p.annotation)
    if "int" in note and "float" not in note:  # subdivisions, sections: icospheres start at 0
        return t.integer(k, lo=0 if (prim, k) == ("icosphere", "subdivisions") else 1)
    if "float" in note:  # a scalar size (radius, height)
        x = t.number(k)
        if x <= 0.0:
            t.fail(k, f"must be > 0, got {x:g}")
        return x
    def frozen(x: Any) -> Any:  # array-likes (count, extents, segment) become nested tuples
        if isinstance(x, list):
            return tuple(frozen(y) for y in x)
        t._num(k, x, " (in the array)")
        return x
    return frozen(v) if isinstance(v, list) else t.number(k)


def _mesh(t: SceneTable, base_dir: Path) -> MeshSpec:
    if t.has("file") == t.has("primitive"):
        t.fail("primitive", "give exactly one of primitive = \"...\" or file = \"...\"")
    if t.has("file"):
        t.only(("file", "normals", "normal_scale", "normal_jitter"))
        path = (base_dir / t.string("file")).resolve()
        if not path.is_file():
            t.fail("file", f"mesh file not found: {path}")
        prim, params, file = None, (), str(path)
    else:
        prim, file = t.string("primitive", choices=PRIMITIVES), None
        sig = primitive_parameters(prim)
        t.only(("primitive", "normals", "normal_scale", "normal_jitter", *sig))
        params = []
        for k, p in sig.items():
            if t.has(k):
                params.append((k, _param(t, prim, k, p)))
            elif p.default is inspect.Parameter.empty:
                t.fail(k, f"required by primitive {prim!r}")
        params = tuple(params)
    normals = t.string("normals", "smooth", choices=NORMAL_MODES)
    if normals == "stored":
        if file is None:
            t.fail("normals", 'stored normals come from a mesh file: use file = "....ply" instead of a primitive')
        if Path(file).suffix.lower() != ".ply":
            t.fail("normals", f'"stored" reads the nx, ny, nz of a PLY file; {Path(file).name} is not one')
    if file is not None:
        _check_mesh_data(t, Path(file), normals)
    scale = t.number("normal_scale", 1.0)
    if scale <= 0.0:
        t.fail("normal_scale", f"must be > 0 (normals would vanish or point inwards), got {scale:g}")
    jitter = t.number("normal_jitter", 0.0)
    if not 0.0 <= jitter < 1.0:
        t.fail("normal_jitter", f"must be in [0, 1) (a length factor 1 - j must stay > 0), got {jitter:g}")
    return MeshSpec(primitive=prim, params=params, file=file, normals=normals, normal_scale=scale,
                    normal_jitter=jitter)


def _check_mesh_data(t: SceneTable, path: Path, normals: str) -> None:
    """What no renderer can draw in a mesh file (non-finite or out-of-range data) is an error;
    what GLSL leaves undefined (zero-length stored normals: normalize(0)) a warning."""
    try:
        data = read_mesh_file(path, stored_normals=normals == "stored")
        vertices, faces, stored = data.vertices, data.faces, data.normals
    except Exception as exc:  # trimesh raises many kinds for a broken file
        t.fail("file", f"cannot read mesh file {path.name}: {exc}")
    if len(faces) == 0:
        t.fail("file", f"{path.name} has no triangles")
    bad = ~np.isfinite(vertices).all(axis=1)
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        t.fail("file", f"{path.name}: vertex {i} has a non-finite coordinate {vertices[i].tolist()} "
                       f"({int(bad.sum())} such vertices)")
    if np.abs(vertices).max() > FLOAT32_MAX:
        t.fail("file", f"{path.name}: a vertex coordinate exceeds float32's range ({FLOAT32_MAX:.3g})")
    if faces.min() < 0 or faces.max() >= len(vertices):
        t.fail("file", f"{path.name}: a face refers to a vertex that does not exist "
                       f"(indices {int(faces.min())}..{int(faces.max())}, {len(vertices)} vertices)")
    if normals != "stored":
        return
    if stored is None:
        t.fail("normals", f'"stored": {path.name} has no vertex normals (nx, ny, nz properties)')
    bad = ~np.isfinite(stored).all(axis=1)
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        t.fail("file", f"{path.name}: the normal of vertex {i} is not finite {stored[i].tolist()}")
    used = np.unique(faces)
    zero = used[~np.any(stored[used] != 0.0, axis=1)]
    if len(zero):
        t.warn("normals", f"{path.name}: {len(zero)} vertex normal(s) have length 0 (vertex "
                          f"{', '.join(map(str, zero[:5].tolist()))}{', ...' if len(zero) > 5 else ''}): "
                          "GLSL's normalize(0) is undefined there")


def _transform(t: SceneTable) -> Transform:
    rot = t.raw("rotate", [])
    if isinstance(rot, list) and rot and not isinstance(rot[0], list):
        rot = [rot]  # a single [ax, ay, az, deg]
    if not isinstance(rot, list):
        t.fail("rotate", f"expected [[ax, ay, az, degrees], ...], got {kind_name(rot)}")
    rotations = []
    for i, r in enumerate(rot):
        item = SceneTable(t.source, t.prefix, {f"rotate[{i}]": r})
        ax, ay, az, deg = item.vec(f"rotate[{i}]", 4)
        if not (ax or ay or az):
            item.fail(f"rotate[{i}]", "the rotation axis must not be the zero vector")
        rotations.append(((ax, ay, az), deg))
    s = t.raw("scale", 1.0)
    scale = t.vec("scale", 3) if isinstance(s, list) else (t.number("scale", 1.0),) * 3
    if 0.0 in scale:
        t.fail("scale", f"a scale component is 0 (the object collapses, its normal matrix is "
                        f"singular): {list(scale)}")
    det = abs(scale[0] * scale[1] * scale[2])
    if not FLOAT32_TINY <= det <= FLOAT32_MAX:
        t.fail("scale", f"|sx * sy * sz| = {det:.3g} is outside float32's normal range "
                        f"[{FLOAT32_TINY:.3g}, {FLOAT32_MAX:.3g}]: the normal matrix "
                        "transpose(inverse(mat3(VMmatrix))) cannot be computed in a shader")
    return Transform(translate=t.vec("translate", 3, (0.0, 0.0, 0.0)), rotations=tuple(rotations),
                     scale=scale)


# -- public API ------------------------------------------------------------
def load_scene(path: str | Path) -> Scene:
    """Parse, validate and resolve one scene file (lights end up in eye space)."""
    path = Path(path)
    top = SceneTable(str(path), "", read_toml(path))
    top.only(TOP_KEYS)
    camera = _camera(top.table("camera", CAMERA_KEYS))
    image = top.table("image", ("width", "height", "background"))
    model = top.table("light_model", ("global_ambient", "local_viewer"))
    lights = top.tables("lights")
    if len(lights) > MAX_LIGHTS:
        top.fail("lights", f"{len(lights)} lights; at most MAX_LIGHTS = {MAX_LIGHTS}")
    view = view_matrix(camera)
    lighting = Lighting(
        lights=tuple(read_light(t, i, view) for i, t in enumerate(lights)),
        global_ambient=model.colour("global_ambient", (0.2, 0.2, 0.2, 1.0)),
        local_viewer=model.boolean("local_viewer", False),
    )
    for t, light in zip(lights, lighting.lights):
        warn_half_vector(t, light, lighting.local_viewer)
    objects: list[SceneObject] = []
    for t in top.tables("objects"):
        t.only(("name", "material", "mesh", "transform"))
        name = t.string("name", f"object{len(objects)}")
        if name in {o.name for o in objects}:
            t.fail("name", f"duplicate object name {name!r}")
        objects.append(SceneObject(name=name, mesh=_mesh(t.table("mesh"), path.parent),
                                   material=_object_material(t),
                                   transform=_transform(t.table("transform", ("translate", "rotate", "scale")))))
    if not objects:
        top.fail("objects", "a scene needs at least one [[objects]] table")
    warn_cone_through_vertices(lights, lighting, objects, view)
    tags = top.raw("tags", [])
    if not isinstance(tags, list) or not all(isinstance(x, str) for x in tags):
        top.fail("tags", "expected an array of strings")
    description = top.string("description")
    if not description.strip():
        top.fail("description", "must say what the scene exercises")
    return Scene(name=top.string("name", path.stem), description=description, camera=camera,
                 width=image.integer("width", 256), height=image.integer("height", 256),
                 objects=tuple(objects), lighting=lighting,
                 background=image.colour("background", (0.0, 0.0, 0.0, 0.0), hi=1.0),
                 source=str(path), tags=tuple(tags))


def list_scenes(subdir: Optional[str] = None) -> list[Path]:
    """Scene files sorted by name: the top level of each scenes/ folder (the course's
    first, shadowing built-in scenes of the same name), or one subfolder (never lib/)."""
    if subdir is not None and Path(subdir).parts[:1] == ("lib",):
        return []
    found: dict[str, Path] = {}
    for root in scenes_dirs():
        for p in sorted((root / subdir if subdir else root).glob("*.toml")):
            found.setdefault(p.name, p)
    return [found[k] for k in sorted(found)]


def _all_scenes(root: Path) -> list[Path]:
    return sorted(p for p in root.rglob("*.toml") if p.relative_to(root).parts[0] != "lib")


def scene_path(name: str) -> Path:
    """``<name>.toml`` under a scenes/ folder (the course's, then the built-in one; in each
    the top level first, then subfolders); or a path to a .toml."""
    given = Path(name)
    if given.suffix == ".toml" and given.is_file():
        return given
    rel = given if given.suffix == ".toml" else given.with_name(given.name + ".toml")
    roots = scenes_dirs()
    for root in roots:
        if (root / rel).is_file() and rel.parts[0] != "lib":
            return root / rel
        found = [p for p in _all_scenes(root) if p.name == rel.name]
        if len(found) == 1:
            return found[0]
        if found:
            raise SceneError(str(root), name, "ambiguous scene name: " + ", ".join(map(str, found)))
    known = {p.stem for root in roots for p in _all_scenes(root)}
    raise SceneError(str(roots[0] if roots else scenes_dir()), name, "no such scene; " + closest(given.stem, known))


def load_scene_by_name(name: str) -> Scene:
    return load_scene(scene_path(name))


@lru_cache(maxsize=8)
def _materials_in(path: Path) -> dict[str, Material]:
    top = SceneTable(str(path), "", read_toml(path))
    return {name: _material(top.table(name, MATERIAL_KEYS), Material()) for name in top.data}


def load_materials() -> dict[str, Material]:
    """The preset library lib/materials.toml (cached; the dict is a copy): the built-in
    presets, then a course's own of the same file name, which add to or replace them."""
    presets: dict[str, Material] = {}
    for root in reversed(scenes_dirs()):
        path = root / "lib" / "materials.toml"
        if path.is_file():
            presets.update(_materials_in(path))
    return presets
