"""The reference pipeline's geometry vs pyrender's (docs/oracles.md).

pyrender builds its own scene graph from the same trimesh meshes (each
object's model matrix as its node pose, the camera as a PerspectiveCamera
whose pose is the inverse view matrix), so its coverage and depth check the
matrices of grader.model.matrices, the mesh building and the renderer's
vertex transform from outside.

pyrender needs its own GL context (PYOPENGL_PLATFORM=egl), so it runs in a
spawned child process, which draws every scene in one go; the depths come
back as NumPy arrays and are cached for the session.

Three things pyrender does differently, and how they are handled:

- It renders with 4x MSAA and resolves depth by blitting, so a pixel's depth
  is one sample's, up to half a pixel from the centre (relative depth errors
  of 1e-2 on curved surfaces, 0.6 at self-occlusion edges, coverage
  differences on every silhouette).  The child gives its multisample
  renderbuffers 0 samples, so pyrender samples pixel centres as the grader does.
- Its Node keeps a pose as translation, quaternion and scale, which cannot
  hold a mirror (negative determinant): such an object's mesh is mirrored in
  x and its pose is ``model @ diag(-1, 1, 1, 1)``, the same placement.
- It culls back faces unless the material is doubleSided, and always in its
  depth-only pass; the grader never culls, and a mirrored object's visible
  triangles wind clockwise.  The child renders colour and depth with
  doubleSided materials.
"""
from __future__ import annotations

import os

import numpy as np
import pytest

from grader.compare.masks import neighbourhood
from fixed_function import run_in_child
from grader.io.scenes import list_scenes

RELATIVE_DEPTH_TOLERANCE = 5e-5  # 24-bit depth buffers on both sides; measured maxima ~1.3e-5
OCCLUSION_JUMP = 0.05  # a 3x3 eye-depth range above 5% of the depth marks a self-occlusion edge


def _pyrender_child(scenes):
    """In the spawned child: {scene source: pyrender linear depth (H, W), 0 where empty}."""
    os.environ["PYOPENGL_PLATFORM"] = "egl"
    import pyrender
    import pyrender.renderer

    from grader.io.meshes import build_mesh
    from grader.model import matrices

    storage = pyrender.renderer.glRenderbufferStorageMultisample  # star-imported from OpenGL.GL
    pyrender.renderer.glRenderbufferStorageMultisample = (
        lambda target, samples, fmt, width, height: storage(target, 0, fmt, width, height))
    out, renderer = {}, None
    try:
        for scene in scenes:
            if renderer is None or (renderer.viewport_width, renderer.viewport_height) != (scene.width, scene.height):
                if renderer is not None:
                    renderer.delete()
                renderer = pyrender.OffscreenRenderer(scene.width, scene.height)
            graph = pyrender.Scene(bg_color=np.zeros(4), ambient_light=np.zeros(3))
            for obj in scene.objects:
                soup = build_mesh(obj)
                pose = matrices.model_matrix(obj.transform)
                mesh = soup.mesh
                if np.linalg.det(pose[:3, :3]) < 0.0:
                    mesh = mesh.copy()
                    mesh.vertices = np.asarray(mesh.vertices) * [-1.0, 1.0, 1.0]
                    pose = pose @ np.diag([-1.0, 1.0, 1.0, 1.0])
                material = pyrender.MetallicRoughnessMaterial(doubleSided=True)
                node = graph.add(pyrender.Mesh.from_trimesh(mesh, material=material,
                                                            smooth=obj.mesh.normals == "smooth"), pose=pose)
                if not np.allclose(node.matrix, pose, atol=1e-9):
                    raise ValueError(f"{scene.name}: pyrender cannot hold the pose of {obj.name!r}")
            camera = pyrender.PerspectiveCamera(yfov=np.radians(scene.camera.fovy), znear=scene.camera.near,
                                                zfar=scene.camera.far, aspectRatio=scene.aspect)
            graph.add(camera, pose=np.linalg.inv(matrices.view_matrix(scene.camera)))
            _, depth = renderer.render(graph)
            out[scene.source] = np.array(depth, dtype=np.float32)
    finally:
        if renderer is not None:
            renderer.delete()
    return out


@pytest.fixture(scope="module")
def pyrender_depths(scene_cache):
    """{scene path: depth} for every scene that loads, from one spawned child (or the child's error)."""
    scenes = []
    for path in list_scenes():  # the list the tests are parametrised with
        try:
            scenes.append(scene_cache.scene(path))
        except Exception:
            continue
    try:
        return run_in_child(_pyrender_child, scenes, timeout=300.0)
    except Exception as exc:
        return exc


def eye_depth(window_depth: np.ndarray, near: float, far: float) -> np.ndarray:
    """Linear eye depth (distance along -z) of gluPerspective window depth in [0, 1]."""
    d = window_depth.astype(np.float64)
    return 2.0 * near * far / ((far + near) - (2.0 * d - 1.0) * (far - near))


def test_pyrender_geometry_matches_reference(scene_path, scene_cache, pyrender_depths, artifacts, figures):
    scene = scene_cache.scene(scene_path)
    if isinstance(pyrender_depths, Exception):
        raise pyrender_depths
    theirs = pyrender_depths[scene.source].astype(np.float64)
    probe = scene_cache.probe(scene_path)
    reference = scene_cache.reference(scene_path, "phong")
    covered = reference.coverage
    ours = np.where(covered, eye_depth(reference.depth, scene.camera.near, scene.camera.far), 0.0)
    theirs_covered = theirs > 0.0

    silhouette = neighbourhood(probe.object_id, np.max) != neighbourhood(probe.object_id, np.min)
    coverage_diff = theirs_covered != covered
    off_band = coverage_diff & ~silhouette

    both = covered & theirs_covered
    jump = (neighbourhood(np.where(covered, ours, -np.inf), np.max)
            - neighbourhood(np.where(covered, ours, np.inf), np.min)) > OCCLUSION_JUMP * ours
    interior = both & ~silhouette & ~jump
    relative = np.zeros_like(ours)
    relative[both] = np.abs(theirs[both] - ours[both]) / ours[both]
    worst = float(relative[interior].max()) if interior.any() else 0.0
    figures("pyrender-geometry", scene.name, max_rel_depth=worst,
            max_rel_depth_incl_bands=float(relative[both].max()) if both.any() else 0.0,
            coverage_diff=int(coverage_diff.sum()), coverage_diff_off_band=int(off_band.sum()),
            interior=int(interior.sum()), occlusion_band=int((both & jump & ~silhouette).sum()))

    artifacts.add("reference_eye_depth", ours / max(float(ours.max()), 1e-9))
    artifacts.add("pyrender_eye_depth", theirs / max(float(ours.max()), 1e-9))
    artifacts.add("coverage_diff", coverage_diff.astype(np.float32))
    artifacts.error_image("relative_depth_error", relative, RELATIVE_DEPTH_TOLERANCE, interior)
    assert not off_band.any(), (
        f"{scene.name}: pyrender and the reference cover different pixels off the 1-pixel silhouette band "
        f"({int(off_band.sum())} pixels); images in {artifacts.folder}")
    assert interior.sum() > 0.5 * covered.sum(), f"{scene.name}: too few interior pixels to compare"
    y, x = np.unravel_index(np.argmax(np.where(interior, relative, -1.0)), relative.shape)
    assert worst <= RELATIVE_DEPTH_TOLERANCE, (
        f"{scene.name}: pyrender's eye depth differs from the reference's by up to {worst:.3g} relative "
        f"(> {RELATIVE_DEPTH_TOLERANCE:g}) at (x={x}, y={y}): reference {ours[y, x]:.6g}, pyrender "
        f"{theirs[y, x]:.6g}; images in {artifacts.folder}")
