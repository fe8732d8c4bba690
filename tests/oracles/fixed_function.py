"""Mesa's own fixed-function lighting, as an oracle for the reference shaders.

OpenGL 2.1's lighting equation (section 2.14.1) is what the references and
shared/spec/shader-interface.md implement; Mesa still ships it as the
compatibility profile's fixed-function pipeline (``glLight``/``glMaterial``).
Drawing a scene that way gives an implementation of the equation that
nobody on this project wrote.

The fixed-function context is a *compatibility-profile* context made through
PyOpenGL's EGL binding, while the grader's renderer is a moderngl core
context.  Two EGL contexts made current by two libraries in one process step
on each other, so the drawing happens in a child process started with the
"spawn" method (a fresh interpreter: nothing GL-related is inherited) and
only NumPy arrays come back.  Importing this module has no side effects: it
neither imports OpenGL nor touches ``PYOPENGL_PLATFORM``.

Usage::

    colour, depth = render_fixed_function(scene, "gouraud")      # one child per call
    images = render_many([(scene_a, "gouraud"), (scene_a, "flat"), ...])  # one child

Differences between Mesa's fixed function and the references that are *not*
bugs (the oracle tests treat these pixels as don't-care, see docs/oracles.md):

- 0^0: Mesa's LIT-based specular and its spot factor give 1 for pow(0, 0)
  (shininess 0 where n.h <= 0, spot exponent 0); llvmpipe's GLSL pow(0, y)
  returns 0.  GLSL leaves pow(0, 0) undefined, so the contract does too.
- Spot cone: Mesa keeps a point when s > cos(cutoff) (strict) and clamps the
  cutoff cosine at 0; the references keep s >= cos(cutoff).  Only points on
  the cone's edge can differ.
- Shininess and spot exponent above 128 are GL_INVALID_VALUE in fixed
  function: such scenes cannot be drawn here (``unsupported_reason``).

And one Mesa bug, worked around here (``zero_shininess_workaround``):
Mesa's fixed-function vertex program (src/mesa/main/ffvertex_prog.c,
build_lighting) skips the half vector when the material's shininess is 0 and
computes ``dots = DP3(normal, VPpli)`` into all four components, so the
exponent that LIT reads from ``dots.w`` is n.l instead of 0.  For a light that
is attenuated (kc != 1, kl != 0 or kq != 0) or a spotlight, LIT then gives the
specular factor (n.l)^(n.l) instead of 1 (measured on Mesa 22.3.6 llvmpipe to
1.2e-7; up to 0.23 too dark).  Non-attenuated lights take another path
("degenerate LIT") and are right.  The workaround draws such materials with
shininess ZERO_SHININESS_STANDIN (1e-30): Mesa then takes its general path,
pow(max(n.h, 0), 1e-30), which is 1 for n.h > 0 to float precision and 0 at
n.h = 0, where pow(0, 0) is undefined anyway.
"""
from __future__ import annotations

import os
import sys
from dataclasses import dataclass
from typing import Optional, Sequence

import numpy as np

from grader.model import matrices
from grader.model.scene import Lighting, Material, Scene

FIXED_FUNCTION_MAX = 128.0  # glMaterial(GL_SHININESS) and glLight(GL_SPOT_EXPONENT) limit
SHADINGS = ("gouraud", "flat")
ZERO_SHININESS_STANDIN = 1e-30  # see the module docstring: Mesa's shininess-0 bug


class ChildGLError(RuntimeError):
    """A spawned child process failed, died or ran out of time; the message has its traceback."""


class FixedFunctionError(ChildGLError):
    """The compatibility context could not be made, or drawing raised a GL error."""


@dataclass
class FixedFunctionImage:
    colour: np.ndarray  # (H, W, 4) float32, top row first
    depth: np.ndarray  # (H, W) float32 window depth, 1.0 where nothing was drawn
    renderer: str  # GL_RENDERER / GL_VERSION of the context that drew it


def unsupported_reason(scene: Scene) -> Optional[str]:
    """Why fixed function cannot draw ``scene`` (shininess/spot exponent > 128), or None."""
    for obj in scene.objects:
        if obj.material.shininess > FIXED_FUNCTION_MAX:
            return (f"object {obj.name!r} has shininess {obj.material.shininess:g} > 128, "
                    "which fixed-function OpenGL rejects (GL_INVALID_VALUE)")
    for i, light in enumerate(scene.lighting.lights):
        if light.spot_exponent > FIXED_FUNCTION_MAX:
            return (f"light {i} has spot_exponent {light.spot_exponent:g} > 128, "
                    "which fixed-function OpenGL rejects (GL_INVALID_VALUE)")
    return None


def mesa_zero_shininess_bug(material: Material, lighting: Lighting) -> bool:
    """Whether Mesa's shininess-0 bug (module docstring) would change this material's lighting."""
    if material.shininess != 0.0 or not any(c > 0.0 for c in material.specular[:3]):
        return False
    return any(light.spot_cutoff != 180.0 or (light.constant_attenuation, light.linear_attenuation,
                                              light.quadratic_attenuation) != (1.0, 0.0, 0.0)
               for light in lighting.lights)


# -- the parent's side -------------------------------------------------------
def render_many(jobs: Sequence[tuple], timeout: float = 300.0,
                zero_shininess_workaround: bool = True) -> list[FixedFunctionImage]:
    """Draw every (scene, shading) job with Mesa's fixed function, all in one spawned child.

    ``zero_shininess_workaround`` avoids a Mesa bug (module docstring); turn
    it off only to see the bug.  A job may be (scene, shading, workaround) to
    choose per job.  Raises FixedFunctionError (with the child's message) if
    the child fails, ValueError for an unsupported scene or an unknown shading.
    """
    jobs = [(job[0], job[1], job[2] if len(job) > 2 else zero_shininess_workaround) for job in jobs]
    for scene, shading, _ in jobs:
        if shading not in SHADINGS:
            raise ValueError(f"shading must be one of {SHADINGS}, got {shading!r}")
        reason = unsupported_reason(scene)
        if reason:
            raise ValueError(f"{scene.name}: {reason}")
    if not jobs:
        return []
    return [FixedFunctionImage(*r) for r in run_in_child(_child_main, jobs, timeout=timeout,
                                                         error=FixedFunctionError)]


def run_in_child(function, *args, timeout: float = 300.0, error=ChildGLError):
    """``function(*args)`` in a fresh "spawn" child process; its (picklable) result comes back.

    For GL work that must not share a process with the grader's moderngl
    context (another library's EGL context).  ``function`` must be importable
    by name.  A failure in the child raises ``error`` with the child's
    traceback; a child that hangs is killed after ``timeout`` seconds.
    """
    import multiprocessing

    spawn = multiprocessing.get_context("spawn")
    receive, send = spawn.Pipe(duplex=False)
    child = spawn.Process(target=_child_entry, args=(send, function, args), name="glgrade-gl-child", daemon=True)
    child.start()
    send.close()
    try:
        if not receive.poll(timeout):
            raise error(f"the child process did not finish in {timeout:g} s")
        try:
            status, payload = receive.recv()
        except EOFError:
            child.join(5.0)
            raise error(f"the child process died (exit code {child.exitcode})") from None
    finally:
        receive.close()
        if child.is_alive():
            child.join(5.0)
        if child.is_alive():
            child.kill()
            child.join()
    if status != "ok":
        raise error(f"the child process failed:\n{payload}")
    return payload


def render_fixed_function(scene: Scene, shading: str,
                          zero_shininess_workaround: bool = True) -> tuple[np.ndarray, np.ndarray]:
    """(colour (H, W, 4) float32 top row first, window depth (H, W)) drawn in a spawned child."""
    image = render_many([(scene, shading)], zero_shininess_workaround=zero_shininess_workaround)[0]
    return image.colour, image.depth


# -- the child's side --------------------------------------------------------
def _child_entry(send, function, args):
    """The spawned child's main: run, then send ("ok", result) or ("error", traceback)."""
    import traceback

    try:
        message = ("ok", function(*args))
    except BaseException:  # the parent reports it; the child has nothing else to do
        message = ("error", traceback.format_exc())
    send.send(message)
    send.close()


def _child_main(jobs):
    """One context, every (scene, shading, workaround) job, plain arrays back."""
    gl = FixedFunctionContext()
    try:
        out = []
        for scene, shading, workaround in jobs:
            colour, depth = gl.render(scene, shading, workaround)
            out.append((colour, depth, gl.renderer))
        return out
    finally:
        gl.release()


def _import_gl():
    """PyOpenGL on its EGL platform; only ever called in a process of our own."""
    current = os.environ.get("PYOPENGL_PLATFORM")
    if "OpenGL" in sys.modules and current != "egl":
        raise FixedFunctionError("PyOpenGL was imported before PYOPENGL_PLATFORM=egl was set; "
                                 "run the fixed-function oracle through render_many()")
    os.environ["PYOPENGL_PLATFORM"] = "egl"
    from OpenGL import EGL, GL  # noqa: F401  (EGL first: it installs the platform)

    return EGL, GL


class FixedFunctionContext:
    """A compatibility-profile EGL context with a float framebuffer.

    Make it only in a process where no other library has a GL context (the
    child of ``render_many``): it makes its own context current.
    """

    def __init__(self):
        from grader.gl.compat import CompatEGLContext
        from grader.model.errors import GLUnavailableError

        EGL, GL = _import_gl()
        self.EGL, self.GL = EGL, GL
        try:
            self._egl = CompatEGLContext(EGL, GL)
        except GLUnavailableError as exc:
            raise FixedFunctionError(str(exc)) from None
        version = GL.glGetString(GL.GL_VERSION).decode()
        self.renderer = f"{GL.glGetString(GL.GL_RENDERER).decode()} / OpenGL {version}"
        self._fbo = None
        self._size = None

    # -- framebuffer ----------------------------------------------------------
    def _framebuffer(self, width: int, height: int):
        GL = self.GL
        if self._size == (width, height):
            GL.glBindFramebuffer(GL.GL_FRAMEBUFFER, self._fbo)
            return
        self._release_framebuffer()
        colour, depth = GL.glGenRenderbuffers(2)
        GL.glBindRenderbuffer(GL.GL_RENDERBUFFER, colour)
        GL.glRenderbufferStorage(GL.GL_RENDERBUFFER, GL.GL_RGBA32F, width, height)
        GL.glBindRenderbuffer(GL.GL_RENDERBUFFER, depth)
        GL.glRenderbufferStorage(GL.GL_RENDERBUFFER, GL.GL_DEPTH_COMPONENT24, width, height)
        fbo = GL.glGenFramebuffers(1)
        GL.glBindFramebuffer(GL.GL_FRAMEBUFFER, fbo)
        GL.glFramebufferRenderbuffer(GL.GL_FRAMEBUFFER, GL.GL_COLOR_ATTACHMENT0, GL.GL_RENDERBUFFER, colour)
        GL.glFramebufferRenderbuffer(GL.GL_FRAMEBUFFER, GL.GL_DEPTH_ATTACHMENT, GL.GL_RENDERBUFFER, depth)
        status = GL.glCheckFramebufferStatus(GL.GL_FRAMEBUFFER)
        if status != GL.GL_FRAMEBUFFER_COMPLETE:
            raise FixedFunctionError(f"float framebuffer incomplete (0x{int(status):x})")
        self._fbo, self._renderbuffers, self._size = fbo, (colour, depth), (width, height)

    def _release_framebuffer(self):
        if self._fbo is not None:
            GL = self.GL
            GL.glBindFramebuffer(GL.GL_FRAMEBUFFER, 0)
            GL.glDeleteFramebuffers(1, [self._fbo])
            GL.glDeleteRenderbuffers(2, list(self._renderbuffers))
            self._fbo, self._size = None, None

    def _check(self, what: str):
        err = self.GL.glGetError()
        if err != self.GL.GL_NO_ERROR:
            raise FixedFunctionError(f"GL error 0x{int(err):x} after {what}")

    # -- drawing --------------------------------------------------------------
    def render(self, scene: Scene, shading: str,
               zero_shininess_workaround: bool = True) -> tuple[np.ndarray, np.ndarray]:
        from grader.io.meshes import build_mesh
        from pathlib import Path

        GL = self.GL
        if shading not in SHADINGS:
            raise ValueError(f"shading must be one of {SHADINGS}, got {shading!r}")
        reason = unsupported_reason(scene)
        if reason:
            raise ValueError(f"{scene.name}: {reason}")
        w, h = scene.width, scene.height
        self._framebuffer(w, h)
        GL.glViewport(0, 0, w, h)
        GL.glClearColor(*scene.background)
        GL.glClearDepth(1.0)
        GL.glClear(GL.GL_COLOR_BUFFER_BIT | GL.GL_DEPTH_BUFFER_BIT)
        GL.glEnable(GL.GL_DEPTH_TEST)
        GL.glDepthFunc(GL.GL_LESS)
        GL.glDisable(GL.GL_CULL_FACE)
        GL.glDisable(GL.GL_BLEND)
        GL.glDisable(GL.GL_DITHER)
        GL.glDisable(GL.GL_COLOR_MATERIAL)
        GL.glShadeModel(GL.GL_FLAT if shading == "flat" else GL.GL_SMOOTH)
        GL.glProvokingVertex(GL.GL_LAST_VERTEX_CONVENTION)
        GL.glEnable(GL.GL_NORMALIZE)  # the references normalise the transformed normal
        GL.glEnable(GL.GL_LIGHTING)

        GL.glMatrixMode(GL.GL_PROJECTION)
        GL.glLoadMatrixd(np.ascontiguousarray(matrices.projection_matrix(scene.camera, scene.aspect).T))
        # Scene lights are already in eye space: specify them under the identity.
        GL.glMatrixMode(GL.GL_MODELVIEW)
        GL.glLoadIdentity()
        lighting = scene.lighting
        GL.glLightModelfv(GL.GL_LIGHT_MODEL_AMBIENT, _f4(lighting.global_ambient))
        GL.glLightModeli(GL.GL_LIGHT_MODEL_LOCAL_VIEWER, int(bool(lighting.local_viewer)))
        GL.glLightModeli(GL.GL_LIGHT_MODEL_TWO_SIDE, 0)
        GL.glLightModeli(GL.GL_LIGHT_MODEL_COLOR_CONTROL, GL.GL_SINGLE_COLOR)
        max_lights = int(GL.glGetIntegerv(GL.GL_MAX_LIGHTS))
        if len(lighting.lights) > max_lights:
            raise FixedFunctionError(f"{len(lighting.lights)} lights > GL_MAX_LIGHTS = {max_lights}")
        for i in range(max_lights):
            GL.glDisable(GL.GL_LIGHT0 + i)
        for i, light in enumerate(lighting.lights):
            L = GL.GL_LIGHT0 + i
            GL.glLightfv(L, GL.GL_AMBIENT, _f4(light.ambient))
            GL.glLightfv(L, GL.GL_DIFFUSE, _f4(light.diffuse))
            GL.glLightfv(L, GL.GL_SPECULAR, _f4(light.specular))
            GL.glLightfv(L, GL.GL_POSITION, _f4(light.position))
            GL.glLightfv(L, GL.GL_SPOT_DIRECTION, np.asarray(light.spot_direction, dtype=np.float32))
            GL.glLightf(L, GL.GL_SPOT_EXPONENT, float(light.spot_exponent))
            GL.glLightf(L, GL.GL_SPOT_CUTOFF, float(light.spot_cutoff))
            GL.glLightf(L, GL.GL_CONSTANT_ATTENUATION, float(light.constant_attenuation))
            GL.glLightf(L, GL.GL_LINEAR_ATTENUATION, float(light.linear_attenuation))
            GL.glLightf(L, GL.GL_QUADRATIC_ATTENUATION, float(light.quadratic_attenuation))
            GL.glEnable(L)
        self._check("setting the lights")

        view = matrices.view_matrix(scene.camera)
        base = Path(scene.source).parent if scene.source else None
        GL.glEnableClientState(GL.GL_VERTEX_ARRAY)
        GL.glEnableClientState(GL.GL_NORMAL_ARRAY)
        for obj in scene.objects:
            soup = build_mesh(obj, base)
            GL.glLoadMatrixd(np.ascontiguousarray((view @ matrices.model_matrix(obj.transform)).T))
            m = obj.material
            side = GL.GL_FRONT_AND_BACK
            GL.glMaterialfv(side, GL.GL_AMBIENT, _f4(m.ambient))
            GL.glMaterialfv(side, GL.GL_DIFFUSE, _f4(m.diffuse))
            GL.glMaterialfv(side, GL.GL_SPECULAR, _f4(m.specular))
            GL.glMaterialfv(side, GL.GL_EMISSION, _f4(m.emission))
            shininess = float(m.shininess)
            if zero_shininess_workaround and mesa_zero_shininess_bug(m, lighting):
                shininess = ZERO_SHININESS_STANDIN
            GL.glMaterialf(side, GL.GL_SHININESS, shininess)
            positions = np.ascontiguousarray(soup.positions, dtype=np.float32)
            normals = np.ascontiguousarray(soup.normals, dtype=np.float32)
            GL.glVertexPointer(3, GL.GL_FLOAT, 0, positions)
            GL.glNormalPointer(GL.GL_FLOAT, 0, normals)
            GL.glDrawArrays(GL.GL_TRIANGLES, 0, len(positions))
            self._check(f"drawing object {obj.name!r}")
        GL.glDisableClientState(GL.GL_VERTEX_ARRAY)
        GL.glDisableClientState(GL.GL_NORMAL_ARRAY)
        GL.glFinish()

        GL.glReadBuffer(GL.GL_COLOR_ATTACHMENT0)
        GL.glPixelStorei(GL.GL_PACK_ALIGNMENT, 1)
        colour = GL.glReadPixels(0, 0, w, h, GL.GL_RGBA, GL.GL_FLOAT)
        depth = GL.glReadPixels(0, 0, w, h, GL.GL_DEPTH_COMPONENT, GL.GL_FLOAT)
        self._check("reading the framebuffer")
        colour = np.frombuffer(_bytes(colour), dtype=np.float32).reshape(h, w, 4)[::-1]
        depth = np.frombuffer(_bytes(depth), dtype=np.float32).reshape(h, w)[::-1]
        return np.ascontiguousarray(colour), np.ascontiguousarray(depth)

    def release(self):
        try:
            self._release_framebuffer()
        finally:
            self._egl.release()


def _f4(v) -> np.ndarray:
    return np.asarray(v, dtype=np.float32)


def _bytes(data) -> bytes:
    """glReadPixels gives bytes or an array depending on the PyOpenGL version."""
    if isinstance(data, bytes):
        return data
    return np.ascontiguousarray(data, dtype=np.float32).tobytes()
