"""Uploading the lighting equation's quantities to a program, through an interface profile.

The small API everything that draws goes through (the renderer, term
isolation, sensitivity probing)::

    values = scene_values(lighting, material, model, view, projection, camera_eye)
    values["light[0].diffuse"] = (0.5, 0.5, 0.5, 1.0)      # perturb one quantity
    bind(program, profile, values)                           # upload what the program has

Keys are quantity names (``material.diffuse``, ``matrix.view``,
``light_model.global_ambient``) and, per light, ``light[i].<field>``
(``light[2].position``).  Values are always the scene's own: eye space,
OpenGL's encodings, vec4 colours.  ``bind`` converts them to what the
profile says the program reads (world space, vec3 colours, a vec3 point or
direction, a cutoff's cosine) and writes only the uniforms the program
actually has, so a compiler that removed an unused one is never an error.
Built-in state (gl-compat) is not a uniform: compat.py sets it.
"""
from __future__ import annotations

import math
import struct
from dataclasses import dataclass
from functools import lru_cache
from typing import Mapping, Optional

import numpy as np

from ..model import matrices
from ..model.interface import InterfaceProfile, lighting_lights, light_values, material_colours
from ..model.scene import Lighting, Material
from ..model.spots import FADE_UNIFORMS


def _member(program, name: str):
    """The program's uniform or attribute ``name``, or None (a dict lookup: ``in`` walks them all)."""
    get = getattr(program, "get", None)
    return get(name, None) if get is not None else (program[name] if name in program else None)


def unbound_uniforms(program, profile: InterfaceProfile) -> list[str]:
    """The program's active uniforms that ``profile`` never uploads (they stay zero), in the
    program's order; samplers and the like included, since nothing binds them either."""
    import moderngl

    return [name for name in program
            if isinstance(program[name], moderngl.Uniform) and not profile.binds_uniform(name)]


def _write(u, value) -> None:
    if isinstance(value, np.ndarray) and value.ndim == 2:
        # GLSL matrices are column-major: upload the transpose of a row-major array.
        u.write(np.ascontiguousarray(value.T, dtype=np.float32).tobytes())
    elif isinstance(value, bool):
        u.value = int(value)
    else:
        u.value = tuple(value) if isinstance(value, (list, tuple, np.ndarray)) else value


def set_uniform(program, name: str, value) -> bool:
    """Write a uniform if the program has it; return whether it did."""
    u = _member(program, name)
    if u is None:
        return False
    _write(u, value)
    return True


@lru_cache(maxsize=None)
def default_profile() -> InterfaceProfile:
    """glgrade's own interface (labs/interfaces/glgrade.toml): what the references read."""
    from ..io.profiles import load_profile

    return load_profile("glgrade")


_GL_TYPES = {"float": {0x1406}, "int": {0x1404, 0x8B56}, "bool": {0x8B56, 0x1404}, "vec3": {0x8B51},
             "vec4": {0x8B52}, "mat3": {0x8B5B}, "mat4": {0x8B5C}}


def _upload(program, name: str, typ: str, value) -> bool:
    """set_uniform, unless the program declares ``name`` with another type (then it stays unset:
    the interface report names the mismatch; writing it would raise or scramble it)."""
    u = _member(program, name)
    if u is None or getattr(u, "gl_type", None) not in _GL_TYPES[typ]:
        return False
    _write(u, _as_type(value, typ))
    return True


def _upload_array(program, base: str, typ: str, values: list) -> bool:
    u = _member(program, base)
    if u is None or getattr(u, "gl_type", None) not in _GL_TYPES[typ]:
        return False
    length = max(int(getattr(u, "array_length", 1)), 1)
    zero = _as_type((0.0, 0.0, 0.0, 0.0) if typ in ("vec3", "vec4") else 0.0, typ)
    items = [_as_type(v, typ) for v in values[:length]] + [zero] * max(0, length - len(values))
    if length == 1:
        u.value = items[0]
    else:
        u.value = items
    return True


def light_key(index: int, field: str) -> str:
    return f"light[{index}].{field}"


def scene_values(profile: InterfaceProfile, lighting: Lighting, material: Material, model: np.ndarray,
                 view: np.ndarray, projection: np.ndarray, camera_eye, provide_nmatrix: bool = True) -> dict:
    """Every quantity of one object's draw, in the scene's eye space (see the module docstring)."""
    values = matrix_values(profile, model, view, projection, camera_eye, provide_nmatrix)
    values.update(lighting_values(profile, lighting, material))
    return values


def matrix_values(profile: InterfaceProfile, model: np.ndarray, view: np.ndarray, projection: np.ndarray,
                  camera_eye, provide_nmatrix: bool = True) -> dict:
    """The quantities of a draw that the object's place and the camera decide (the matrices,
    the camera): the same for every draw of that object, whatever its lighting."""
    model_view = view @ model
    values: dict[str, object] = {
        "matrix.model": model, "matrix.view": view, "matrix.projection": projection,
        "matrix.model_view": model_view, "matrix.view_projection": projection @ view,
        "matrix.model_view_projection": projection @ model_view,
        "camera.position": tuple(float(x) for x in camera_eye),
    }
    if provide_nmatrix:
        values["matrix.normal"] = matrices.normal_matrix(model if profile.space == "world" else model_view)
    return values


def lighting_values(profile: InterfaceProfile, lighting: Lighting, material: Material) -> dict:
    """The quantities of a draw that its lighting and material decide."""
    material = material_colours(profile, material)
    values: dict[str, object] = {
        "light_model.global_ambient": lighting.global_ambient,
        "light_model.local_viewer": bool(lighting.local_viewer),
        "light_model.light_count": len(lighting.lights),
    }
    for name in ("ambient", "diffuse", "specular", "emission", "shininess"):
        values[f"material.{name}"] = getattr(material, name)
    for i, light in enumerate(lighting_lights(profile, lighting)):
        for quantity, value in light_values(light, material).items():
            values[light_key(i, quantity.split(".", 1)[1])] = value
    return values


def _as_type(value, typ: str):
    if typ in ("vec3", "vec4"):
        v = tuple(float(x) for x in value)
        return v[:3] if typ == "vec3" else (v + (1.0,) * 4)[:4]
    if typ == "mat3":
        return np.asarray(value, dtype=np.float64)[:3, :3]
    if typ == "mat4":
        m = np.asarray(value, dtype=np.float64)
        if m.shape == (3, 3):
            out = np.eye(4)
            out[:3, :3] = m
            return out
        return m
    if typ == "bool":
        return bool(value)
    if typ == "int":
        return int(value)
    return float(value)


def _light_value(profile: InterfaceProfile, field: str, value, encoding, view: np.ndarray, numbers=()):
    """A light quantity from eye space and OpenGL's encoding to the profile's (``numbers``:
    light.type's (kind, number) pairs)."""
    world = profile.space == "world"
    if field == "position":
        p = np.asarray(value, dtype=np.float64)
        if world:
            p = np.linalg.inv(view) @ p
        if encoding == "homogeneous":
            return tuple(p)
        if encoding in ("point", "typed"):
            # typed: a directional light's vec3 is the direction towards it, light.type says so
            return tuple(p[:3] / p[3]) if p[3] != 0.0 else tuple(p[:3])
        return tuple(p[:3]) if encoding == "towards" else tuple(-p[:3])
    if field in ("spot_direction", "shine_direction") and world:
        return tuple(np.linalg.inv(view)[:3, :3] @ np.asarray(value, dtype=np.float64))
    if field in ("spot_cutoff", "spot_inner_cutoff") and encoding == "cosine":
        return -1.0 if float(value) == 180.0 else math.cos(math.radians(float(value)))
    if field in ("spot_cutoff", "spot_inner_cutoff") and encoding == "radians":
        return math.radians(float(value))  # 180 degrees (no spot) is pi: a cone that holds every direction
    if field == "type":
        table = dict(numbers)
        # A padding light (black, fixed_lights) may be of a kind the course does not number: it adds nothing.
        return table.get(value, numbers[0][1] if numbers else 0)
    return value


@dataclass(frozen=True)
class _LightBinding:
    field: str
    type: str
    encoding: Optional[str]
    keys: tuple[str, ...]  # light_key(i, field) for each light the profile has room for
    names: tuple[str, ...]  # the GLSL name of each
    array: Optional[str]  # the base name of an array of a basic type (lightPos[{i}]), written whole
    numbers: tuple[tuple[str, int], ...] = ()  # light.type: the course's number of each kind


@dataclass(frozen=True)
class _PlainBinding:
    quantity: str
    name: str
    type: str
    as_point: bool  # the camera's position as a vec4 point


def _plan_of(profile: InterfaceProfile) -> tuple:
    """A profile's bindings with their names worked out, in the profile's order: what bind()
    walks on every draw."""
    steps = []
    for b in profile.bindings:
        if b.builtin or b.quantity.startswith("attribute."):
            continue
        if b.per_light:
            field = b.quantity.split(".", 1)[1]
            array = b.name[:-5] if b.name.endswith("[{i}]") and "{i}" not in b.name[:-5] else None
            steps.append(_LightBinding(field, b.type, b.encoding,
                                       tuple(light_key(i, field) for i in range(profile.max_lights)),
                                       tuple(b.glsl_name(i) for i in range(profile.max_lights)), array,
                                       b.values))
        else:
            steps.append(_PlainBinding(b.quantity, b.name, b.type,
                                       b.quantity == "camera.position" and b.type == "vec4"))
    return tuple(steps)


_PLANS: dict[int, tuple[InterfaceProfile, tuple]] = {}


def _plan(profile: InterfaceProfile) -> tuple:
    """The profile's plan, made on its first draw (by identity: hashing a profile costs more)."""
    return _per_profile(_PLANS, profile, _plan_of)


def _per_profile(cache: dict, profile: InterfaceProfile, make):
    """``make(profile)``, kept in ``cache`` by the profile's identity (the profile is kept with it,
    so a reused id is not mistaken for it); at most 64 profiles are kept."""
    got = cache.get(id(profile))
    if got is None or got[0] is not profile:
        if len(cache) > 64:
            cache.clear()
        got = cache[id(profile)] = (profile, make(profile))
    return got[1]


def bind(program, profile: InterfaceProfile, values: Mapping[str, object]) -> list[str]:
    """Write every value the program has a uniform for; return the GLSL names written."""
    written = []
    view = np.asarray(values.get("matrix.view", np.eye(4)))
    for b in _plan(profile):
        if isinstance(b, _PlainBinding):
            if b.quantity not in values:
                continue
            value = values[b.quantity]
            if b.as_point:
                value = tuple(value) + (1.0,)
            if _upload(program, b.name, b.type, value):
                written.append(b.name)
            continue
        lights = []
        for key in b.keys:
            if key not in values:
                break
            lights.append(_light_value(profile, b.field, values[key], b.encoding, view, b.numbers))
        if b.array is not None:
            # An array of a basic type (lightPos[{i}]): GL names it by its base and it is
            # written whole, the elements past the scene's lights zero.
            if _upload_array(program, b.array, b.type, lights):
                written.append(b.array)
            continue
        for name, v in zip(b.names, lights):
            if _upload(program, name, b.type, v):
                written.append(name)
    if profile.is_default:
        written += _bind_fades(program, values)
    for key, value in profile.constants:
        # A name with {i} is a field of every light (lights[{i}].enabled).
        names = [key.replace("{i}", str(i)) for i in range(profile.max_lights)] if "{i}" in key else [key]
        for name in names:
            u = _member(program, name)
            if u is not None:
                # The course's own switches (enablelighting = true): written as the program declares them.
                try:
                    u.value = int(value) if isinstance(value, bool) else value
                except (struct.error, TypeError, ValueError):
                    continue  # declared with another type: glgrade interface shows it
                written.append(name)
    return written


def _bind_fades(program, values: Mapping[str, object]) -> list[str]:
    """The reference's own uniforms of each light's fade (model/spots.py): which model, and the
    inner cone in degrees.  glgrade's interface only: no course's student is given them."""
    written = []
    for field, name, typ in FADE_UNIFORMS:
        lights = []
        while light_key(len(lights), field) in values:
            lights.append(values[light_key(len(lights), field)])
        if _upload_array(program, name, typ, lights):
            written.append(name)
    return written


_ATTRIBUTES: dict[int, tuple[InterfaceProfile, dict]] = {}


def attribute_names(profile: InterfaceProfile) -> dict[str, str]:
    """Buffer -> the attribute name the program reads it by: "position", "normal" (or
    "normal4", the normals with w = 0, for a vec4 normal), and "const:<values>" for an
    input every vertex is fed the same value of (a vertex colour, texture coordinates).
    Worked out once per profile (by identity, as _plan): every draw asks.  The dict is
    shared: callers read it only."""
    return _per_profile(_ATTRIBUTES, profile, _attribute_names)


def _attribute_names(profile: InterfaceProfile) -> dict[str, str]:
    from ..model.interface import ATTRIBUTE_DEFAULTS

    out = {}
    for field in ("position", "normal"):
        b = profile.binding(f"attribute.{field}")
        key = "normal4" if field == "normal" and b is not None and b.type == "vec4" else field
        out[key] = b.name if b is not None else field
    for quantity, default in ATTRIBUTE_DEFAULTS.items():
        b = profile.binding(quantity)
        if b is not None:
            value = tuple(b.value if b.value is not None else default)
            width = {"vec2": 2, "vec3": 3, "vec4": 4}[b.type]
            value = (value + (1.0,) * 4)[:width] if len(value) < width else value[:width]
            out["const:" + ",".join(f"{float(x)!r}" for x in value)] = b.name
    return out
