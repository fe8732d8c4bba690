"""The scene's matrices in float64, column-vector convention (as GLSL).

One place computes view, projection, model and normal matrices so that the
renderer, the NumPy oracle and the fixed-function oracle all use the same
numbers.  Arrays are (4, 4) float64, row-major in NumPy (M[row, col]); the
renderer transposes when it uploads them to GLSL's column-major uniforms.
"""
from __future__ import annotations

import math

import numpy as np

from .scene import Camera, Transform


def look_at(eye, target, up) -> np.ndarray:
    """View matrix of gluLookAt: world space -> eye space (camera looks down -z)."""
    eye = np.asarray(eye, dtype=np.float64)
    f = np.asarray(target, dtype=np.float64) - eye
    f /= np.linalg.norm(f)
    s = np.cross(f, np.asarray(up, dtype=np.float64))
    s /= np.linalg.norm(s)
    u = np.cross(s, f)
    m = np.eye(4)
    m[0, :3], m[1, :3], m[2, :3] = s, u, -f
    m[:3, 3] = -m[:3, :3] @ eye
    return m


def perspective(fovy_deg: float, aspect: float, near: float, far: float) -> np.ndarray:
    """Projection matrix of gluPerspective."""
    f = 1.0 / math.tan(math.radians(fovy_deg) / 2.0)
    m = np.zeros((4, 4))
    m[0, 0] = f / aspect
    m[1, 1] = f
    m[2, 2] = (far + near) / (near - far)
    m[2, 3] = 2.0 * far * near / (near - far)
    m[3, 2] = -1.0
    return m


def rotation(axis, degrees: float) -> np.ndarray:
    """Rotation about ``axis`` by ``degrees`` (right-handed, as glRotate)."""
    a = np.asarray(axis, dtype=np.float64)
    x, y, z = a / np.linalg.norm(a)
    c, s = math.cos(math.radians(degrees)), math.sin(math.radians(degrees))
    C = 1.0 - c
    m = np.eye(4)
    m[:3, :3] = [
        [x * x * C + c, x * y * C - z * s, x * z * C + y * s],
        [y * x * C + z * s, y * y * C + c, y * z * C - x * s],
        [z * x * C - y * s, z * y * C + x * s, z * z * C + c],
    ]
    return m


def model_matrix(t: Transform) -> np.ndarray:
    """T * R_n * ... * R_1 * S: scale first, rotations in order, translation last."""
    m = np.eye(4)
    m[:3, 3] = t.translate
    for axis, deg in reversed(t.rotations):
        m = m @ rotation(axis, deg)
    return m @ np.diag([*t.scale, 1.0])


def view_matrix(camera: Camera) -> np.ndarray:
    return look_at(camera.eye, camera.target, camera.up)


def projection_matrix(camera: Camera, aspect: float) -> np.ndarray:
    return perspective(camera.fovy, aspect, camera.near, camera.far)


def normal_matrix(vm: np.ndarray) -> np.ndarray:
    """transpose(inverse(mat3(VM))): the (3, 3) matrix that keeps normals perpendicular."""
    return np.linalg.inv(vm[:3, :3]).T
