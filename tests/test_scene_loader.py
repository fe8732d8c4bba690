"""Scene files, the material library and mesh building (pure: no GL)."""
from __future__ import annotations

import copy
import json
import math
import re
import tomllib
import warnings
from pathlib import Path

import numpy as np
import pytest

from grader.io.locations import scenes_dir
from grader.io.meshes import PRIMITIVES, build_mesh, plane
from grader.io.scenes import (SceneWarning, list_scenes, load_materials, load_scene,
                              load_scene_by_name, scene_path)
from grader.model.errors import SceneError
from grader.model.scene import MAX_LIGHTS, Camera, Light, Material, MeshSpec, SceneObject

SCENES = list_scenes()
REQUIRED_SCENES = {
    "sphere-directional", "sphere-point", "spotlight-plane", "two-lights-torus", "faceted-flat",
    "gouraud-lowpoly", "nonuniform-scale", "mirrored", "emission-glow", "multi-light",
    "unnormalized-normals",
}


# -- helpers -----------------------------------------------------------------
def independent_view(eye, target, up) -> np.ndarray:
    """World -> eye of gluLookAt, built from the camera basis (not via grader.model.matrices)."""
    eye, target, up = (np.asarray(v, dtype=float) for v in (eye, target, up))
    back = (eye - target) / np.linalg.norm(eye - target)  # eye space +z
    right = np.cross(up, back)
    right /= np.linalg.norm(right)
    true_up = np.cross(back, right)
    rot = np.stack([right, true_up, back])
    v = np.eye(4)
    v[:3, :3], v[:3, 3] = rot, -rot @ eye
    return v


def rgba(c, default):
    return tuple(default) if c is None else (tuple(c) if len(c) == 4 else (*c, 1.0))


def expected_light(raw: dict, index: int, view: np.ndarray) -> Light:
    """The eye-space light that OpenGL 2.1 (Table 2.10 defaults) would hold for ``raw``."""
    m = np.eye(4) if raw.get("space") == "eye" else view
    white = (1.0, 1.0, 1.0, 1.0) if index == 0 else (0.0, 0.0, 0.0, 1.0)
    kw = dict(ambient=rgba(raw.get("ambient"), (0, 0, 0, 1)), diffuse=rgba(raw.get("diffuse"), white),
              specular=rgba(raw.get("specular"), white))
    for k, d in (("constant_attenuation", 1.0), ("linear_attenuation", 0.0), ("quadratic_attenuation", 0.0)):
        kw[k] = raw.get(k, d)  # kept on directional lights too, where OpenGL ignores them
    if raw["type"] == "directional":
        if "direction" in raw:
            kw["position"] = tuple(m @ [*raw["direction"], 0.0])
        return Light(**kw)
    p = list(raw["position"])
    if len(p) == 4:
        p = [x / p[3] for x in p[:3]]
    kw["position"] = tuple(m @ [*p, 1.0])
    if raw["type"] == "spot":
        if "spot_direction" in raw:
            kw["spot_direction"] = tuple(m[:3, :3] @ raw["spot_direction"])
        kw["spot_exponent"] = raw.get("spot_exponent", 0.0)
        kw["spot_cutoff"] = raw["spot_cutoff"]
        kw["spot_inner_cutoff"] = raw.get("spot_inner_cutoff")
    return Light(**kw)


def assert_light_equal(got: Light, want: Light):
    for field in Light.__dataclass_fields__:
        a, b = getattr(got, field), getattr(want, field)
        if isinstance(b, str) or b is None:  # a fall-off's name; no inner cone
            assert a == b, field
        else:
            np.testing.assert_allclose(a, b, atol=1e-12, err_msg=field)


def toml_value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float) and not math.isfinite(v):
        return "nan" if math.isnan(v) else ("inf" if v > 0 else "-inf")
    if isinstance(v, (int, float)):
        return repr(v)
    if isinstance(v, str):
        return json.dumps(v)
    if isinstance(v, list):
        return "[" + ", ".join(toml_value(x) for x in v) + "]"
    return "{ " + ", ".join(f"{k} = {toml_value(x)}" for k, x in v.items()) + " }"


def write_scene(tmp_path: Path, data: dict, name: str = "case.toml") -> Path:
    """Write ``data`` as TOML (inline tables, one top-level key a line)."""
    path = tmp_path / name
    path.write_text("\n".join(f"{k} = {toml_value(v)}" for k, v in data.items()) + "\n")
    return path


BASE = {
    "description": "a valid scene that each validation case breaks in one place",
    "camera": {"eye": [0.0, 0.0, 4.0], "target": [0.0, 0.0, 0.0], "up": [0.0, 1.0, 0.0],
               "fovy": 45.0, "near": 0.1, "far": 50.0},
    "image": {"width": 64, "height": 48},
    "light_model": {"global_ambient": [0.2, 0.2, 0.2], "local_viewer": False},
    "lights": [
        {"type": "directional", "direction": [0.0, 1.0, 1.0]},
        {"type": "point", "position": [1.0, 2.0, 3.0], "diffuse": [1.0, 1.0, 1.0]},
        {"type": "spot", "position": [0.0, 3.0, 0.0], "spot_direction": [0.0, -1.0, 0.0],
         "spot_cutoff": 30.0, "spot_exponent": 5.0},
    ],
    "objects": [{"name": "ball", "material": "brass", "mesh": {"primitive": "icosphere", "subdivisions": 1},
                 "transform": {"translate": [0.0, 0.0, 0.0]}}],
}


def scene_with(tmp_path: Path, **changes) -> Path:
    """BASE with dotted-path changes, e.g. ``{"lights.1.position": [0, 0, 0, 0]}``; None deletes."""
    data = copy.deepcopy(BASE)
    for dotted, value in changes.items():
        *parents, last = dotted.split(".")
        node = data
        for p in parents:
            node = node[int(p)] if isinstance(node, list) else node[p]
        if isinstance(node, list):
            node[int(last)] = value
        elif value is None:
            del node[last]
        else:
            node[last] = value
    return write_scene(tmp_path, data)


# -- every shipped scene -----------------------------------------------------
def test_the_required_scenes_exist():
    names = {p.stem for p in SCENES}
    assert len(SCENES) >= 9
    assert REQUIRED_SCENES <= names, REQUIRED_SCENES - names


@pytest.mark.parametrize("path", SCENES, ids=lambda p: p.stem)
def test_scene_loads_with_lights_in_eye_space(path):
    with warnings.catch_warnings():
        warnings.simplefilter("error", SceneWarning)  # shipped top-level scenes are warning-free
        scene = load_scene(path)
    raw = tomllib.loads(path.read_text())
    assert scene.name == raw.get("name", path.stem) and scene.source == str(path)
    assert scene.description.strip() and scene.objects
    cam = raw.get("camera", {})
    d = Camera()
    view = independent_view(cam.get("eye", d.eye), cam.get("target", d.target), cam.get("up", d.up))
    assert len(scene.lighting.lights) == len(raw.get("lights", [])) <= MAX_LIGHTS
    for i, (got, want) in enumerate(zip(scene.lighting.lights, raw.get("lights", []))):
        assert_light_equal(got, expected_light(want, i, view))
    model = raw.get("light_model", {})
    assert scene.lighting.global_ambient == rgba(model.get("global_ambient"), (0.2, 0.2, 0.2, 1.0))
    assert scene.lighting.local_viewer == model.get("local_viewer", False)
    image = raw.get("image", {})
    assert (scene.width, scene.height) == (image.get("width", 256), image.get("height", 256))


@pytest.mark.parametrize("path", SCENES, ids=lambda p: p.stem)
def test_scene_objects_are_in_frame_and_fill_it(path):
    from grader.model import matrices

    scene = load_scene(path)
    view = matrices.view_matrix(scene.camera)
    proj = matrices.projection_matrix(scene.camera, scene.aspect)
    all_ndc = []
    for obj in scene.objects:
        soup = build_mesh(obj)
        pts = np.c_[soup.positions, np.ones(len(soup.positions))]
        clip = (proj @ view @ matrices.model_matrix(obj.transform) @ pts.T).T
        assert (clip[:, 3] > scene.camera.near).all(), f"{obj.name} reaches behind the camera"
        ndc = clip[:, :2] / clip[:, 3:4]
        inside = (np.abs(ndc) <= 1.0).all(axis=1).mean()
        assert inside > 0.5, f"{obj.name}: only {inside:.0%} of its vertices are in frame"
        all_ndc.append(ndc[(np.abs(ndc) <= 1.0).all(axis=1)])
    ndc = np.concatenate(all_ndc)
    extent = ndc.max(axis=0) - ndc.min(axis=0)
    # at least half the image one way and a quarter the other (NDC spans 2)
    assert extent.max() >= 1.0 and extent.min() >= 0.5, f"objects span only {extent / 2} of the image"


def _keys(node, prefix=""):
    if isinstance(node, dict):
        for k, v in node.items():
            yield f"{prefix}{k}"
            yield from _keys(v, f"{prefix}{k}.")
    elif isinstance(node, list) and node and all(isinstance(x, dict) for x in node):
        for x in node:
            yield from _keys(x, prefix)


def test_the_scenes_together_exercise_every_parameter():
    used, values = set(), set()
    for path in SCENES:
        raw = tomllib.loads(path.read_text())
        used |= set(_keys(raw))
        for light in raw.get("lights", []):
            values |= {("type", light["type"]), ("space", light.get("space", "world")),
                       ("position", len(light.get("position", ())))}
        for obj in raw["objects"]:
            mesh, mat = obj["mesh"], obj.get("material")
            values |= {("primitive", mesh.get("primitive")), ("normals", mesh.get("normals", "smooth")),
                       ("material", type(mat).__name__), ("scale", type(obj.get("transform", {}).get("scale")).__name__)}
            rot = obj.get("transform", {}).get("rotate")
            if rot:
                values.add(("rotate", "single" if not isinstance(rot[0], list) else "list"))
        values |= {("local_viewer", raw.get("light_model", {}).get("local_viewer", False)),
                   ("square", raw.get("image", {}).get("width", 256) == raw.get("image", {}).get("height", 256))}
    wanted = {"name", "description", "tags", *(f"camera.{k}" for k in ("eye", "target", "up", "fovy", "near", "far")),
              "image.width", "image.height", "image.background", "light_model.global_ambient",
              "light_model.local_viewer", "objects.name", "objects.material", "objects.material.preset",
              "objects.material.emission", "objects.material.shininess", "objects.mesh.file",
              "objects.mesh.normal_scale", "objects.transform.translate", "objects.transform.rotate",
              "objects.transform.scale",
              *(f"lights.{k}" for k in ("type", "space", "direction", "position", "ambient", "diffuse", "specular",
                                        "spot_direction", "spot_exponent", "spot_cutoff", "constant_attenuation",
                                        "linear_attenuation", "quadratic_attenuation"))}
    assert wanted <= used, wanted - used
    assert {("primitive", p) for p in PRIMITIVES} <= values
    assert {("type", "directional"), ("type", "point"), ("type", "spot"), ("space", "eye"), ("space", "world"),
            ("position", 3), ("position", 4), ("normals", "smooth"), ("normals", "faceted"),
            ("material", "str"), ("material", "dict"), ("scale", "list"), ("scale", "float"),
            ("rotate", "single"), ("rotate", "list"), ("local_viewer", True), ("local_viewer", False),
            ("square", True), ("square", False)} <= values


# -- defaults ----------------------------------------------------------------
def test_defaults_follow_opengl_table_2_10(tmp_path):
    path = write_scene(tmp_path, {
        "description": "defaults only",
        "camera": {"eye": [3.0, 2.0, 4.0]},
        "lights": [{"type": "directional"}, {"type": "point", "position": [1.0, 1.0, 1.0]},
                   {"type": "spot", "position": [0.0, 2.0, 0.0], "spot_cutoff": 45.0}],
        "objects": [{"mesh": {"primitive": "box"}}],
    })
    scene = load_scene(path)
    l0, l1, l2 = scene.lighting.lights
    white, black = (1.0, 1.0, 1.0, 1.0), (0.0, 0.0, 0.0, 1.0)
    assert (l0.ambient, l0.diffuse, l0.specular) == (black, white, white)
    assert l0.position == (0.0, 0.0, 1.0, 0.0)  # eye space, whatever the camera
    assert (l1.ambient, l1.diffuse, l1.specular) == (black, black, black)
    assert (l1.constant_attenuation, l1.linear_attenuation, l1.quadratic_attenuation) == (1.0, 0.0, 0.0)
    assert l1.spot_cutoff == 180.0 and l1.kind == "point"
    assert l2.spot_direction == (0.0, 0.0, -1.0) and l2.spot_exponent == 0.0 and l2.kind == "spot"
    assert scene.objects[0].material == Material((0.2, 0.2, 0.2, 1.0), (0.8, 0.8, 0.8, 1.0),
                                                 (0.0, 0.0, 0.0, 1.0), (0.0, 0.0, 0.0, 1.0), 0.0)
    assert scene.lighting.global_ambient == (0.2, 0.2, 0.2, 1.0) and scene.lighting.local_viewer is False
    assert (scene.width, scene.height, scene.background) == (256, 256, (0.0, 0.0, 0.0, 0.0))
    assert scene.name == "case" and scene.tags == ()
    assert scene.camera.target == (0.0, 0.0, 0.0) and scene.camera.fovy == 45.0
    obj = scene.objects[0]
    assert obj.name == "object0" and obj.mesh.normals == "smooth" and obj.mesh.normal_scale == 1.0
    assert obj.transform.scale == (1.0, 1.0, 1.0) and obj.transform.rotations == ()


def test_positions_directions_and_material_overrides_resolve(tmp_path):
    path = scene_with(tmp_path, **{
        "lights.1.position": [2.0, 4.0, 6.0, 2.0],
        "lights.2.space": "eye",
        "objects.0.material": {"preset": "gold", "emission": [0.1, 0.2, 0.3], "shininess": 7.5},
        "objects.0.transform": {"rotate": [0.0, 0.0, 1.0, 90.0], "scale": -2.0},
    })
    scene = load_scene(path)
    view = independent_view([0, 0, 4], [0, 0, 0], [0, 1, 0])
    np.testing.assert_allclose(scene.lighting.lights[1].position, view @ [1.0, 2.0, 3.0, 1.0])
    assert scene.lighting.lights[2].position == (0.0, 3.0, 0.0, 1.0)  # eye space: as written
    assert scene.lighting.lights[2].spot_direction == (0.0, -1.0, 0.0)
    m = scene.objects[0].material
    assert m.diffuse == load_materials()["gold"].diffuse and m.emission == (0.1, 0.2, 0.3, 1.0)
    assert m.shininess == 7.5
    t = scene.objects[0].transform
    assert t.rotations == (((0.0, 0.0, 1.0), 90.0),) and t.scale == (-2.0, -2.0, -2.0)


# -- validation --------------------------------------------------------------
NAN, INF = float("nan"), float("inf")
CASES = [
    # (id, changes to BASE, key, reason pattern)
    ("unknown top key", {"lihgts": []}, "lihgts", "did you mean 'lights'"),
    ("unknown camera key", {"camera.fov": 45.0}, "camera.fov", "did you mean 'fovy'"),
    ("unknown light key", {"lights.1.linear_atenuation": 0.1}, "lights[1].linear_atenuation",
     "did you mean 'linear_attenuation'"),
    ("key of another light type", {"lights.0.position": [1.0, 1.0, 1.0]}, "lights[0].position",
     "not used by a directional light"),
    ("spot key on a point light", {"lights.1.spot_cutoff": 20.0}, "lights[1].spot_cutoff",
     "not used by a point light"),
    ("unknown mesh parameter", {"objects.0.mesh": {"primitive": "icosphere", "subdivision": 2}},
     "objects[0].mesh.subdivision", "did you mean 'subdivisions'"),
    ("mesh transform kwarg", {"objects.0.mesh": {"primitive": "box", "transform": [1.0]}},
     "objects[0].mesh.transform", "unknown key"),
    ("unknown material key", {"objects.0.material": {"preset": "brass", "shinyness": 3.0}},
     "objects[0].material.shinyness", "did you mean 'shininess'"),
    ("unknown transform key", {"objects.0.transform": {"translation": [0.0, 0.0, 0.0]}},
     "objects[0].transform.translation", "did you mean 'translate'"),
    ("number as string", {"camera.fovy": "45"}, "camera.fovy", "expected a number, got a string"),
    ("bool as number", {"lights.1.linear_attenuation": True}, "lights[1].linear_attenuation",
     "expected a number, got a boolean"),
    ("float width", {"image.width": 64.5}, "image.width", "expected an integer"),
    ("bool flag", {"light_model.local_viewer": 1}, "light_model.local_viewer", "expected true or false"),
    ("table expected", {"camera": [0.0, 0.0, 4.0]}, "camera", "expected a table"),
    ("vector length", {"camera.eye": [0.0, 4.0]}, "camera.eye", "array of 3 numbers, got 2"),
    ("colour length", {"lights.0.diffuse": [1.0, 1.0]}, "lights[0].diffuse", "array of 3 or 4 numbers"),
    ("vector of strings", {"camera.up": ["0", "1", "0"]}, "camera.up", "expected a number"),
    ("nan", {"camera.eye": [NAN, 0.0, 4.0]}, "camera.eye", "not a finite number"),
    ("inf", {"lights.1.linear_attenuation": INF}, "lights[1].linear_attenuation", "not a finite number"),
    ("inf colour", {"lights.1.diffuse": [INF, 1.0, 1.0]}, "lights[1].diffuse", "not a finite number"),
    ("negative colour", {"lights.0.diffuse": [-0.5, 1.0, 1.0]}, "lights[0].diffuse", "must be >= 0"),
    ("negative material colour", {"objects.0.material": {"ambient": [0.1, -0.1, 0.0]}},
     "objects[0].material.ambient", "must be >= 0"),
    ("background above 1", {"image.background": [0.0, 0.0, 2.0, 1.0]}, "image.background", "<= 1"),
    ("cutoff between 90 and 180", {"lights.2.spot_cutoff": 120.0}, "lights[2].spot_cutoff",
     r"cutoff in \(90,180\) is not allowed by OpenGL"),
    ("negative cutoff", {"lights.2.spot_cutoff": -5.0}, "lights[2].spot_cutoff", r"\[0, 90\]"),
    ("cutoff above 180", {"lights.2.spot_cutoff": 200.0}, "lights[2].spot_cutoff", r"\[0, 90\]"),
    ("spot without cutoff", {"lights.2.spot_cutoff": None}, "lights[2].spot_cutoff", "required"),
    ("inner cone as wide as the cutoff", {"lights.2.spot_inner_cutoff": 30.0}, "lights[2].spot_inner_cutoff",
     r"must be below spot_cutoff \(30\), got 30"),
    ("negative inner cone", {"lights.2.spot_inner_cutoff": -1.0}, "lights[2].spot_inner_cutoff", "must be >= 0"),
    ("inner cone of no cone", {"lights.2.spot_cutoff": 180.0, "lights.2.spot_inner_cutoff": 10.0},
     "lights[2].spot_inner_cutoff", "180 is no cone"),
    ("inner cone on a point light", {"lights.1.spot_inner_cutoff": 10.0}, "lights[1].spot_inner_cutoff",
     "not used by a point light"),
    ("negative attenuation", {"lights.1.quadratic_attenuation": -0.1}, "lights[1].quadratic_attenuation",
     "must be >= 0"),
    ("negative shininess", {"objects.0.material": {"shininess": -1.0}}, "objects[0].material.shininess",
     "must be >= 0"),
    ("negative spot exponent", {"lights.2.spot_exponent": -2.0}, "lights[2].spot_exponent", "must be >= 0"),
    ("near zero", {"camera.near": 0.0}, "camera.near", "must be > 0"),
    ("near negative", {"camera.near": -1.0}, "camera.near", "must be > 0"),
    ("near beyond far", {"camera.near": 10.0, "camera.far": 5.0}, "camera.far", "greater than near"),
    ("near equals far", {"camera.near": 5.0, "camera.far": 5.0}, "camera.far", "greater than near"),
    ("fovy zero", {"camera.fovy": 0.0}, "camera.fovy", r"\(0, 180\)"),
    ("fovy 180", {"camera.fovy": 180.0}, "camera.fovy", r"\(0, 180\)"),
    ("eye equals target", {"camera.eye": [0.0, 0.0, 0.0]}, "camera.target", "equals camera.eye"),
    ("up parallel to view", {"camera.up": [0.0, 0.0, 2.0]}, "camera.up", "parallel to the view direction"),
    ("zero up", {"camera.up": [0.0, 0.0, 0.0]}, "camera.up", "zero vector"),
    ("too many lights", {"lights": [{"type": "directional"}] * (MAX_LIGHTS + 1)}, "lights", "at most"),
    ("unknown preset", {"objects.0.material": "bras"}, "objects[0].material", "did you mean 'brass'"),
    ("unknown preset in table", {"objects.0.material": {"preset": "gld"}}, "objects[0].material.preset",
     "did you mean 'gold'"),
    ("zero width", {"image.width": 0}, "image.width", "must be >= 1"),
    ("negative height", {"image.height": -3}, "image.height", "must be >= 1"),
    ("zero scale component", {"objects.0.transform": {"scale": [1.0, 0.0, 1.0]}}, "objects[0].transform.scale",
     "is 0"),
    ("zero uniform scale", {"objects.0.transform": {"scale": 0}}, "objects[0].transform.scale", "is 0"),
    ("rotation of 3 numbers", {"objects.0.transform": {"rotate": [[0.0, 1.0, 0.0]]}},
     "objects[0].transform.rotate[0]", "array of 4 numbers"),
    ("zero rotation axis", {"objects.0.transform": {"rotate": [0.0, 0.0, 0.0, 30.0]}},
     "objects[0].transform.rotate[0]", "zero vector"),
    ("unknown primitive", {"objects.0.mesh": {"primitive": "sphere"}}, "objects[0].mesh.primitive",
     "unknown value 'sphere'"),
    ("missing mesh file", {"objects.0.mesh": {"file": "meshes/nothere.obj"}}, "objects[0].mesh.file",
     "mesh file not found"),
    ("primitive and file", {"objects.0.mesh": {"primitive": "box", "file": "x.obj"}},
     "objects[0].mesh.primitive", "exactly one"),
    ("no mesh", {"objects.0.mesh": None}, "objects[0].mesh.primitive", "exactly one"),
    ("missing required parameter", {"objects.0.mesh": {"primitive": "torus", "major_radius": 1.0}},
     "objects[0].mesh.minor_radius", "required by primitive 'torus'"),
    ("negative radius", {"objects.0.mesh": {"primitive": "icosphere", "radius": -1.0}},
     "objects[0].mesh.radius", "must be > 0"),
    ("float subdivisions", {"objects.0.mesh": {"primitive": "icosphere", "subdivisions": 1.5}},
     "objects[0].mesh.subdivisions", "expected an integer"),
    ("bad normals mode", {"objects.0.mesh": {"primitive": "box", "normals": "flat"}},
     "objects[0].mesh.normals", "unknown value 'flat'"),
    ("zero normal scale", {"objects.0.mesh": {"primitive": "box", "normal_scale": 0.0}},
     "objects[0].mesh.normal_scale", "must be > 0"),
    ("directional position w = 0", {"lights.1.position": [1.0, 1.0, 1.0, 0.0]}, "lights[1].position",
     "directional"),
    ("zero direction", {"lights.0.direction": [0.0, 0.0, 0.0]}, "lights[0].direction", "zero vector"),
    ("zero spot direction", {"lights.2.spot_direction": [0.0, 0.0, 0.0]}, "lights[2].spot_direction",
     "zero vector"),
    ("unknown light type", {"lights.0.type": "spotlight"}, "lights[0].type", "did you mean 'spot'"),
    ("missing light type", {"lights.0.type": None}, "lights[0].type", "required"),
    ("unknown space", {"lights.0.space": "world_space"}, "lights[0].space", "did you mean 'world'"),
    ("point light without position", {"lights.1.position": None}, "lights[1].position", "required"),
    ("missing description", {"description": None}, "description", "required"),
    ("empty description", {"description": "  "}, "description", "what the scene exercises"),
    ("no objects", {"objects": []}, "objects", "at least one"),
    ("lights not an array of tables", {"lights": {"type": "point"}}, "lights", "array of tables"),
    ("tags not strings", {"tags": [1, 2]}, "tags", "array of strings"),
    ("duplicate object name", {"objects": [BASE["objects"][0], BASE["objects"][0]]}, "objects[1].name",
     "duplicate object name 'ball'"),
]


@pytest.mark.parametrize("changes,key,why", [c[1:] for c in CASES], ids=[c[0] for c in CASES])
def test_validation_names_file_key_and_reason(tmp_path, changes, key, why):
    path = scene_with(tmp_path, **changes)
    with pytest.raises(SceneError) as excinfo:
        load_scene(path)
    err = excinfo.value
    assert err.key == key
    assert err.source == str(path) and str(path) in str(err)
    assert key in str(err)
    assert re.search(why, err.why), err.why


def test_base_scene_of_the_validation_cases_is_valid(tmp_path):
    scene = load_scene(scene_with(tmp_path))
    assert len(scene.lighting.lights) == 3 and scene.objects[0].material == load_materials()["brass"]


def test_invalid_toml_and_missing_file(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text('description = "x"\n[camera\n')
    with pytest.raises(SceneError, match="not valid TOML") as excinfo:
        load_scene(bad)
    assert excinfo.value.key == "<toml>" and excinfo.value.source == str(bad)
    with pytest.raises(SceneError, match="file not found"):
        load_scene(tmp_path / "missing.toml")


@pytest.mark.parametrize("changes,key,why", [
    ({"lights.1.constant_attenuation": 0.0}, "lights[1].constant_attenuation", "all attenuation coefficients are 0"),
    ({"objects.0.material": {"shininess": 200.0}}, "objects[0].material.shininess", "> 128"),
    ({"lights.2.spot_exponent": 129.0}, "lights[2].spot_exponent", "> 128"),
], ids=["zero attenuation", "shininess above 128", "spot exponent above 128"])
def test_legal_but_doubtful_values_warn(tmp_path, changes, key, why):
    path = scene_with(tmp_path, **changes)
    with pytest.warns(SceneWarning, match=why) as record:
        scene = load_scene(path)
    assert any(key in str(w.message) and str(path) in str(w.message) for w in record)
    assert scene.objects  # it still loads


def test_zero_attenuation_warning_covers_all_three_coefficients(tmp_path):
    path = scene_with(tmp_path, **{"lights.2.constant_attenuation": 0.0, "lights.2.linear_attenuation": 0.0})
    with pytest.warns(SceneWarning, match="lights\\[2\\]"):
        assert load_scene(path).lighting.lights[2].constant_attenuation == 0.0
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        load_scene(scene_with(tmp_path, **{"lights.2.constant_attenuation": 0.0,
                                           "lights.2.linear_attenuation": 0.5}))


def test_spot_cutoff_boundaries_are_accepted(tmp_path):
    for cutoff in (0.0, 90.0, 180.0):
        light = load_scene(scene_with(tmp_path, **{"lights.2.spot_cutoff": cutoff})).lighting.lights[2]
        assert light.spot_cutoff == cutoff
    assert light.kind == "point"  # 180 is "no cone"


# -- lookup ------------------------------------------------------------------
def test_scene_lookup_by_name_and_path():
    assert scene_path("sphere-directional") == scenes_dir() / "sphere-directional.toml"
    direct = scenes_dir() / "multi-light.toml"
    assert scene_path(str(direct)) == direct
    assert load_scene_by_name("multi-light").name == "multi-light"
    with pytest.raises(SceneError, match="did you mean 'sphere-point'") as excinfo:
        scene_path("sphere-pont")
    assert excinfo.value.key == "sphere-pont"
    assert "materials" not in {p.stem for p in SCENES}


def test_subfolders_are_searched_but_lib_is_not(tmp_path, monkeypatch):
    root = tmp_path / "course"
    (root / "scenes" / "extreme").mkdir(parents=True)
    (root / "scenes" / "lib").mkdir()
    data = {k: v for k, v in BASE.items() if k != "objects"}
    data["objects"] = [{"mesh": {"primitive": "box"}}]
    write_scene(root / "scenes", data, "top.toml")
    write_scene(root / "scenes" / "extreme", data, "huge-shininess.toml")
    write_scene(root / "scenes" / "lib", data, "hidden.toml")
    monkeypatch.setenv("GLGRADE_ROOT", str(root))
    # A course's scenes come with the built-in ones, its own first where names are equal.
    assert "top.toml" in [p.name for p in list_scenes()]
    assert "sphere-directional.toml" in [p.name for p in list_scenes()]
    assert root / "scenes" / "extreme" / "huge-shininess.toml" in list_scenes("extreme")
    assert list_scenes("lib") == []
    assert scene_path("huge-shininess") == root / "scenes" / "extreme" / "huge-shininess.toml"
    assert scene_path("extreme/huge-shininess") == root / "scenes" / "extreme" / "huge-shininess.toml"
    assert load_scene_by_name("top").name == "top"
    with pytest.raises(SceneError, match="no such scene"):
        scene_path("hidden")


def test_list_scenes_is_sorted_toml_only():
    assert SCENES == sorted(SCENES) and all(p.suffix == ".toml" and p.parent == scenes_dir() for p in SCENES)


# -- materials ---------------------------------------------------------------
PRESETS = ["emerald", "jade", "obsidian", "pearl", "ruby", "turquoise", "brass", "bronze", "chrome", "copper",
           "gold", "silver", "black_plastic", "cyan_plastic", "green_plastic", "red_plastic", "white_plastic",
           "yellow_plastic", "black_rubber", "cyan_rubber", "green_rubber", "red_rubber", "white_rubber",
           "yellow_rubber", "opengl_default", "lecture_default"]


def test_every_preset_loads():
    presets = load_materials()
    assert set(PRESETS) == set(presets)
    for name, m in presets.items():
        assert isinstance(m, Material)
        assert all(c[3] == 1.0 for c in (m.ambient, m.diffuse, m.specular, m.emission)), name
        assert 0.0 <= m.shininess <= 128.0, name
    assert load_materials() is not load_materials()  # callers get a copy of the cached dict


def test_brass_and_gold_match_the_devernay_table():
    presets = load_materials()
    brass, gold = presets["brass"], presets["gold"]
    assert brass.ambient == (0.329412, 0.223529, 0.027451, 1.0)
    assert brass.diffuse == (0.780392, 0.568627, 0.113725, 1.0)
    assert brass.specular == (0.992157, 0.941176, 0.807843, 1.0)
    assert brass.shininess == pytest.approx(0.21794872 * 128)
    assert gold.ambient == (0.24725, 0.1995, 0.0745, 1.0)
    assert gold.diffuse == (0.75164, 0.60648, 0.22648, 1.0)
    assert gold.specular == (0.628281, 0.555802, 0.366065, 1.0)
    assert gold.shininess == pytest.approx(0.4 * 128)
    assert presets["red_rubber"].shininess == pytest.approx(0.078125 * 128)
    assert presets["opengl_default"] == Material()
    assert presets["lecture_default"].specular == (1.0, 1.0, 1.0, 1.0)
    assert presets["lecture_default"].ambient == Material().ambient


# -- meshes ------------------------------------------------------------------
def _obj(primitive="icosphere", normals="smooth", normal_scale=1.0, file=None, **params):
    spec = MeshSpec(primitive=None if file else primitive, params=tuple(sorted(params.items())), file=file,
                    normals=normals, normal_scale=normal_scale)
    return SceneObject(name="o", mesh=spec)


@pytest.mark.parametrize("subdivisions,faces", [(1, 80), (3, 1280), (4, 5120)])
def test_icosphere_face_counts(subdivisions, faces):
    soup = build_mesh(_obj(subdivisions=subdivisions))
    assert len(soup.mesh.faces) == faces and soup.triangle_count == faces
    assert soup.positions.shape == soup.normals.shape == (3 * faces, 3)
    assert soup.positions.dtype == soup.normals.dtype == np.float32


def _corner_cross(positions):
    tri = positions.astype(np.float64).reshape(-1, 3, 3)
    n = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    return n / np.linalg.norm(n, axis=1, keepdims=True), tri.mean(axis=1)


def test_faceted_normals_are_the_face_normals_and_wind_outwards():
    soup = build_mesh(_obj(normals="faceted", subdivisions=1))
    per_corner = soup.normals.reshape(-1, 3, 3)
    np.testing.assert_allclose(per_corner, np.repeat(soup.mesh.face_normals[:, None], 3, axis=1), atol=1e-6)
    cross, centre = _corner_cross(soup.positions)
    np.testing.assert_allclose(per_corner[:, 0], cross, atol=1e-5)  # CCW from outside
    assert (np.einsum("ij,ij->i", cross, centre) > 0).all()


@pytest.mark.parametrize("obj", [
    _obj(subdivisions=3), _obj("uv_sphere", count=(12, 12)), _obj("torus", major_radius=1.0, minor_radius=0.4),
    _obj("capsule"), _obj("plane", size=2.0, subdivisions=4),
], ids=["icosphere", "uv_sphere", "torus", "capsule", "plane"])
def test_smooth_normals_are_unit_vertex_normals(obj):
    soup = build_mesh(obj)
    np.testing.assert_allclose(np.linalg.norm(soup.normals, axis=1), 1.0, atol=1e-5)
    np.testing.assert_allclose(soup.normals, soup.mesh.vertex_normals[soup.mesh.faces].reshape(-1, 3), atol=1e-6)


def test_smooth_sphere_normals_are_radial():
    soup = build_mesh(_obj(subdivisions=4))
    radial = soup.positions / np.linalg.norm(soup.positions, axis=1, keepdims=True)
    assert np.einsum("ij,ij->i", soup.normals, radial).min() > 0.9999


@pytest.mark.parametrize("normals", ["smooth", "faceted"])
def test_normal_scale_multiplies_every_normal(normals):
    unit = build_mesh(_obj(normals=normals, subdivisions=2))
    scaled = build_mesh(_obj(normals=normals, normal_scale=2.5, subdivisions=2))
    np.testing.assert_allclose(np.linalg.norm(scaled.normals, axis=1), 2.5, rtol=1e-5)
    np.testing.assert_allclose(scaled.normals, 2.5 * unit.normals, rtol=1e-6)
    np.testing.assert_array_equal(scaled.positions, unit.positions)


def test_plane_is_a_subdivided_upward_square():
    mesh = plane(size=4.0, subdivisions=32)
    assert len(mesh.faces) == 2 * 32 * 32 and len(mesh.vertices) == 33 * 33
    np.testing.assert_allclose(mesh.bounds, [[-2.0, 0.0, -2.0], [2.0, 0.0, 2.0]])
    np.testing.assert_allclose(mesh.face_normals, np.tile([0.0, 1.0, 0.0], (len(mesh.faces), 1)), atol=1e-12)
    cross, _ = _corner_cross(build_mesh(_obj("plane", normals="faceted", size=4.0, subdivisions=32)).positions)
    assert (cross[:, 1] > 0.999).all()  # CCW seen from +y
    assert mesh.area == pytest.approx(16.0)


@pytest.mark.parametrize("name", [p for p in PRIMITIVES if p != "plane"])
def test_closed_primitives_wind_outwards(name):
    required = {"torus": dict(major_radius=1.0, minor_radius=0.3), "cylinder": dict(radius=0.5, height=1.0),
                "cone": dict(radius=0.5, height=1.0)}
    mesh = build_mesh(_obj(name, **required.get(name, {}))).mesh
    assert mesh.is_winding_consistent and mesh.is_watertight and mesh.volume > 0


def test_mesh_file_relative_to_base_dir_and_absolute():
    soup = build_mesh(_obj(file="meshes/blob.obj"), base_dir=scenes_dir())
    assert soup.triangle_count == 1280 and len(soup.mesh.vertices) == 642
    scene = load_scene_by_name("obj-blob")
    assert Path(scene.objects[0].mesh.file).is_absolute()
    np.testing.assert_array_equal(build_mesh(scene.objects[0]).positions, soup.positions)


def test_build_mesh_is_cached_and_read_only():
    a, b = build_mesh(_obj(subdivisions=2)), build_mesh(_obj(subdivisions=2))
    assert a is b
    with pytest.raises(ValueError):
        a.positions[0, 0] = 1.0


def test_mesh_file_normals_come_from_the_faces_and_paths_are_relative_to_the_scene(tmp_path):
    (tmp_path / "meshes").mkdir()
    (tmp_path / "meshes" / "tri.obj").write_text(
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0.6 0 0.8\nvn 0.6 0 0.8\nvn 0.6 0 0.8\nf 1//1 2//2 3//3\n")
    path = scene_with(tmp_path, **{"objects.0.mesh": {"file": "meshes/tri.obj", "normal_scale": 2.0}})
    obj = load_scene(path).objects[0]
    assert obj.mesh.file == str((tmp_path / "meshes" / "tri.obj").resolve()) and obj.mesh.primitive is None
    soup = build_mesh(obj)
    np.testing.assert_allclose(soup.normals, np.tile([0.0, 0.0, 2.0], (3, 1)), atol=1e-6)  # not the vn


def test_array_parameters_are_kept_hashable(tmp_path):
    path = scene_with(tmp_path, **{"objects.0.mesh": {"primitive": "cylinder", "radius": 0.5,
                                                      "segment": [[0.0, 0.0, -1.0], [0.0, 0.0, 1.0]]}})
    spec = load_scene(path).objects[0].mesh
    assert dict(spec.params)["segment"] == ((0.0, 0.0, -1.0), (0.0, 0.0, 1.0))
    hash(spec)
    assert build_mesh(load_scene(path).objects[0]).mesh.bounds[1][2] == pytest.approx(1.0)


def test_directional_attenuation_is_kept_without_warning(tmp_path):
    path = scene_with(tmp_path, **{"lights.0.constant_attenuation": 0.0, "lights.0.linear_attenuation": 0.5})
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        light = load_scene(path).lighting.lights[0]
    assert (light.constant_attenuation, light.linear_attenuation, light.kind) == (0.0, 0.5, "directional")


# -- extreme values: what no renderer can draw, and what OpenGL leaves undefined ----------
PLY_HEADER = """ply
format ascii 1.0
element vertex {nv}
property float x
property float y
property float z
{normals}element face {nf}
property list uchar int vertex_indices
end_header
"""
NORMAL_PROPS = "property float nx\nproperty float ny\nproperty float nz\n"


def write_ply(folder: Path, name: str, vertices, faces, normals=None) -> Path:
    text = PLY_HEADER.format(nv=len(vertices), nf=len(faces), normals=NORMAL_PROPS if normals is not None else "")
    for i, v in enumerate(vertices):
        text += " ".join(map(str, (*v, *(normals[i] if normals is not None else ())))) + "\n"
    text += "".join("3 " + " ".join(map(str, f)) + "\n" for f in faces)
    path = folder / name
    path.write_text(text)
    return path


QUAD = [(0.0, 0.0, 0.0), (1.0, 0.0, 0.0), (1.0, 1.0, 0.0), (0.0, 1.0, 0.0)]
QUAD_FACES = [(0, 1, 2), (0, 2, 3)]


def test_stored_normals_are_used_exactly_as_written(tmp_path):
    normals = [(0.0, 0.0, 1.0), (0.0, 0.0, 2.0), (0.0, 0.0, 0.0), (0.6, 0.0, -0.8)]
    write_ply(tmp_path, "quad.ply", QUAD, QUAD_FACES, normals)
    with pytest.warns(SceneWarning, match=r"1 vertex normal\(s\) have length 0 \(vertex 2\)"):
        scene = load_scene(scene_with(tmp_path, **{"objects.0.mesh": {"file": "quad.ply", "normals": "stored"}}))
    soup = build_mesh(scene.objects[0])
    np.testing.assert_array_equal(soup.normals, np.asarray(normals, dtype=np.float32)[np.ravel(QUAD_FACES)])
    np.testing.assert_array_equal(soup.positions, np.asarray(QUAD, dtype=np.float32)[np.ravel(QUAD_FACES)])
    # normal_scale still multiplies them
    spec = MeshSpec(primitive=None, file=str(tmp_path / "quad.ply"), normals="stored", normal_scale=3.0)
    soup3 = build_mesh(SceneObject("q", spec))
    np.testing.assert_allclose(soup3.normals, 3.0 * soup.normals)


def test_degenerate_triangles_load_and_keep_finite_normals(tmp_path):
    faces = QUAD_FACES + [(0, 0, 1), (0, 1, 1), (3, 3, 3)]
    write_ply(tmp_path, "degenerate.ply", QUAD, faces)
    for mode in ("smooth", "faceted"):
        scene = load_scene(scene_with(tmp_path, **{"objects.0.mesh": {"file": "degenerate.ply", "normals": mode}}))
        soup = build_mesh(scene.objects[0])
        assert soup.triangle_count == 5 and np.isfinite(soup.normals).all()


MESH_CASES = [
    ("nan vertex", [(0.0, 0.0, 0.0), (1.0, float("nan"), 0.0), (1.0, 1.0, 0.0), (0.0, 1.0, 0.0)], QUAD_FACES,
     None, "smooth", "objects[0].mesh.file", r"vertex 1 has a non-finite coordinate"),
    ("face out of range", QUAD, [(0, 1, 2), (0, 2, 7)], None, "smooth", "objects[0].mesh.file",
     "refers to a vertex that does not exist"),
    ("huge vertex", [(0.0, 0.0, 0.0), (1e39, 0.0, 0.0), (1.0, 1.0, 0.0), (0.0, 1.0, 0.0)], QUAD_FACES, None,
     "smooth", "objects[0].mesh.file", "non-finite coordinate"),  # PLY floats are float32: 1e39 reads as inf
    ("stored without normals", QUAD, QUAD_FACES, None, "stored", "objects[0].mesh.normals", "has no vertex normals"),
    ("nan stored normal", QUAD, QUAD_FACES, [(0.0, 0.0, 1.0)] * 3 + [(float("nan"), 0.0, 1.0)], "stored",
     "objects[0].mesh.file", "normal of vertex 3 is not finite"),
]


@pytest.mark.filterwarnings("ignore:overflow encountered:RuntimeWarning")
@pytest.mark.parametrize("vertices,faces,normals,mode,key,why", [c[1:] for c in MESH_CASES],
                         ids=[c[0] for c in MESH_CASES])
def test_mesh_data_no_renderer_can_draw_is_rejected(tmp_path, vertices, faces, normals, mode, key, why):
    write_ply(tmp_path, "bad.ply", vertices, faces, normals)
    path = scene_with(tmp_path, **{"objects.0.mesh": {"file": "bad.ply", "normals": mode}})
    with pytest.raises(SceneError) as excinfo:
        load_scene(path)
    assert excinfo.value.key == key and re.search(why, excinfo.value.why), excinfo.value


def test_an_obj_vertex_beyond_float32_is_rejected(tmp_path):
    (tmp_path / "big.obj").write_text("v 0 0 0\nv 1e39 0 0\nv 0 1 0\nf 1 2 3\n")
    with pytest.raises(SceneError, match="exceeds float32's range") as excinfo:
        load_scene(scene_with(tmp_path, **{"objects.0.mesh": {"file": "big.obj"}}))
    assert excinfo.value.key == "objects[0].mesh.file"


EXTREME_CASES = [
    ("number beyond float32", {"lights.1.diffuse": [1e39, 1.0, 1.0]}, "lights[1].diffuse", "outside float32's range"),
    ("huge attenuation beyond float32", {"lights.1.quadratic_attenuation": 1e40},
     "lights[1].quadratic_attenuation", "outside float32's range"),
    ("scale too small for float32", {"objects.0.transform": {"scale": [1e-20, 1e-20, 1.0]}},
     "objects[0].transform.scale", "normal range"),
    ("scale too large for float32", {"objects.0.transform": {"scale": 1e13}}, "objects[0].transform.scale",
     "normal range"),
    ("stored normals of a primitive", {"objects.0.mesh": {"primitive": "box", "normals": "stored"}},
     "objects[0].mesh.normals", "come from a mesh file"),
    ("stored normals of an OBJ", {"objects.0.mesh": {"file": "blob.obj", "normals": "stored"}},
     "objects[0].mesh.normals", "not one"),
]


@pytest.mark.parametrize("changes,key,why", [c[1:] for c in EXTREME_CASES], ids=[c[0] for c in EXTREME_CASES])
def test_extreme_values_no_renderer_can_draw_are_rejected(tmp_path, changes, key, why):
    (tmp_path / "blob.obj").write_text((scenes_dir() / "meshes" / "blob.obj").read_text())
    with pytest.raises(SceneError) as excinfo:
        load_scene(scene_with(tmp_path, **changes))
    assert excinfo.value.key == key and re.search(why, excinfo.value.why), excinfo.value.why


def test_extreme_but_drawable_values_load(tmp_path):
    """Non-uniform 1e-4 : 1 : 1e4, mirroring and tiny/huge coefficients are legal."""
    with warnings.catch_warnings():
        warnings.simplefilter("error", SceneWarning)
        scene = load_scene(scene_with(tmp_path, **{
            "objects.0.transform": {"scale": [-1e-4, 1.0, 1e4]},
            "lights.1.quadratic_attenuation": 1e6, "lights.2.constant_attenuation": 1e-6,
            "lights.1.diffuse": [1000.0, 1000.0, 1000.0]}))
    assert scene.objects[0].transform.scale == (-1e-4, 1.0, 1e4)


def test_half_vector_warning_for_a_light_opposite_the_infinite_viewer(tmp_path):
    opposite = {"lights.0.space": "eye", "lights.0.direction": [0.0, 0.0, -2.0]}
    with pytest.warns(SceneWarning, match=r"lights\[0\]\.direction: .*l \+ v = 0"):
        load_scene(scene_with(tmp_path, **opposite))
    # a local viewer's v = normalize(-P) is not opposite everywhere: no warning
    with warnings.catch_warnings():
        warnings.simplefilter("error", SceneWarning)
        load_scene(scene_with(tmp_path, **opposite, **{"light_model.local_viewer": True}))
        load_scene(scene_with(tmp_path, **{"lights.0.space": "eye", "lights.0.direction": [0.0, 0.01, -1.0]}))


def test_cone_edge_through_vertices_warns(tmp_path):
    """A spot 1 above a plane vertex, cutoff 45: the vertices at distance 1 sit exactly on the edge."""
    edge = {"lights.2.position": [0.0, 1.0, 0.0], "lights.2.spot_direction": [0.0, -1.0, 0.0],
            "lights.2.spot_cutoff": 45.0,
            "objects.0.mesh": {"primitive": "plane", "size": 4.0, "subdivisions": 8}}
    with pytest.warns(SceneWarning, match=r"lights\[2\]\.spot_cutoff: the cone edge passes through 4 vertices"):
        load_scene(scene_with(tmp_path, **edge))
    with warnings.catch_warnings():
        warnings.simplefilter("error", SceneWarning)
        load_scene(scene_with(tmp_path, **{**edge, "lights.2.spot_cutoff": 44.0}))
