"""A compatibility-profile context, for shaders that read OpenGL's built-in state (gl-compat).

GLSL 1.10/1.20 shaders read ``gl_LightSource[i]``, ``gl_FrontMaterial``,
``gl_LightModel``, ``gl_ModelViewMatrix`` and ``gl_NormalMatrix``; those are
not uniforms a program can be given but state set with ``glLight*``,
``glMaterial*``, ``glLightModel*`` and the matrix stack, and they exist only
in a compatibility-profile context.  moderngl's EGL backend makes core
contexts, so this module makes the context itself with PyOpenGL's EGL
binding and hands moderngl a loader for it: the grader keeps one context and
one API (moderngl) for everything, the references included, and uses
PyOpenGL only for the built-in state and the fixed-function vertex arrays
(``gl_Vertex``/``gl_Normal`` come from glVertexPointer/glNormalPointer).

Make it only in a process with no other GL context (a grading worker):
PyOpenGL's context is made current on this thread for good.
"""
from __future__ import annotations

import ctypes
import os
import sys
from collections import deque

import numpy as np

from ..model.errors import GLUnavailableError
from .context import choose_device
from ..model.interface import BUILTIN_MAX_LIGHTS


class _Loader:
    """What moderngl asks a context for: GL function addresses (here through eglGetProcAddress)."""

    def __init__(self, egl):
        self._get = egl.eglGetProcAddress
        self._get.restype = ctypes.c_void_p

    def load_opengl_function(self, name: str) -> int:
        return self._get(name.encode()) or 0

    def release(self) -> None:
        pass


class CompatContext:
    """The PyOpenGL-made compatibility context and the moderngl Context on top of it."""

    def __init__(self):
        if "OpenGL" in sys.modules and os.environ.get("PYOPENGL_PLATFORM") != "egl":
            raise GLUnavailableError("PyOpenGL was imported for another platform before the "
                                     "compatibility context (PYOPENGL_PLATFORM must be egl)")
        os.environ["PYOPENGL_PLATFORM"] = "egl"
        try:
            from OpenGL import EGL, GL  # noqa: F401  (EGL first: it installs the platform)
        except ImportError as exc:  # pragma: no cover - install problem
            raise GLUnavailableError(f"PyOpenGL is needed for the gl-compat interface ({exc})") from exc
        self._egl = CompatEGLContext(EGL, GL)
        self.GL = self._egl.GL
        import moderngl
        from moderngl import mgl

        ctx = moderngl.Context.__new__(moderngl.Context)
        ctx.mglo, ctx.version_code = mgl.create_context(context=_Loader(EGL))
        ctx._info, ctx._extensions, ctx.extra, ctx._gc_mode, ctx._objects = None, None, None, None, deque()
        ctx._screen, ctx.fbo = None, None
        ctx.compat = self  # the renderer looks here for the built-in state
        ctx.egl_device = choose_device()  # renderer_info says which device it is
        self.moderngl = ctx
        self._vao = None

    # -- the built-in state -----------------------------------------------------
    def set_state(self, values: dict, lights: int) -> None:
        """Matrices, lights, light model and material from the binding's eye-space values."""
        GL = self.GL
        f4 = lambda v: np.asarray(tuple(v) + (1.0,) * (4 - len(tuple(v))), dtype=np.float32)  # noqa: E731
        GL.glMatrixMode(GL.GL_PROJECTION)
        GL.glLoadMatrixd(np.ascontiguousarray(np.asarray(values["matrix.projection"], dtype=np.float64).T))
        GL.glMatrixMode(GL.GL_MODELVIEW)
        GL.glLoadIdentity()  # lights are given in eye space: specify them under the identity
        GL.glLightModelfv(GL.GL_LIGHT_MODEL_AMBIENT, f4(values["light_model.global_ambient"]))
        GL.glLightModeli(GL.GL_LIGHT_MODEL_LOCAL_VIEWER, int(bool(values["light_model.local_viewer"])))
        for i in range(BUILTIN_MAX_LIGHTS):
            L = GL.GL_LIGHT0 + i
            get = lambda f: values.get(f"light[{i}].{f}")  # noqa: E731
            if get("ambient") is None:
                # Lights past the scene's are black (light 0's OpenGL default is white).
                for pname in (GL.GL_AMBIENT, GL.GL_DIFFUSE, GL.GL_SPECULAR):
                    GL.glLightfv(L, pname, np.zeros(4, np.float32))
                GL.glDisable(L)
                continue
            GL.glLightfv(L, GL.GL_AMBIENT, f4(get("ambient")))
            GL.glLightfv(L, GL.GL_DIFFUSE, f4(get("diffuse")))
            GL.glLightfv(L, GL.GL_SPECULAR, f4(get("specular")))
            GL.glLightfv(L, GL.GL_POSITION, f4(get("position")))
            GL.glLightfv(L, GL.GL_SPOT_DIRECTION, np.asarray(get("spot_direction"), dtype=np.float32))
            # Fixed function refuses exponents above 128 (GL_INVALID_VALUE): such scenes are skipped
            # (model/interface.py, fit_scene); black padding lights keep their own values.
            GL.glLightf(L, GL.GL_SPOT_EXPONENT, min(float(get("spot_exponent")), 128.0))
            GL.glLightf(L, GL.GL_SPOT_CUTOFF, float(get("spot_cutoff")))
            GL.glLightf(L, GL.GL_CONSTANT_ATTENUATION, float(get("constant_attenuation")))
            GL.glLightf(L, GL.GL_LINEAR_ATTENUATION, float(get("linear_attenuation")))
            GL.glLightf(L, GL.GL_QUADRATIC_ATTENUATION, float(get("quadratic_attenuation")))
            if i < lights:
                GL.glEnable(L)
            else:
                GL.glDisable(L)
        side = GL.GL_FRONT_AND_BACK
        for name, pname in (("ambient", GL.GL_AMBIENT), ("diffuse", GL.GL_DIFFUSE),
                            ("specular", GL.GL_SPECULAR), ("emission", GL.GL_EMISSION)):
            GL.glMaterialfv(side, pname, f4(values[f"material.{name}"]))
        GL.glMaterialf(side, GL.GL_SHININESS, min(float(values["material.shininess"]), 128.0))
        GL.glLoadMatrixd(np.ascontiguousarray(np.asarray(values["matrix.model_view"], dtype=np.float64).T))
        err = GL.glGetError()
        if err != GL.GL_NO_ERROR:
            raise RuntimeError(f"GL error 0x{int(err):x} setting the built-in state")

    # A draw in three steps, so that the pace sample (SceneRenderer.time_sample) can time the
    # draw call alone, not the Python-side calls around it.
    def bind_arrays(self, program, position_buffer, normal_buffer) -> None:
        """Use ``program`` with gl_Vertex/gl_Normal read from two moderngl buffers."""
        GL = self.GL
        if self._vao is None:
            self._vao = GL.glGenVertexArrays(1)
        GL.glBindVertexArray(self._vao)
        GL.glUseProgram(program.glo)
        GL.glBindBuffer(GL.GL_ARRAY_BUFFER, position_buffer.glo)
        GL.glEnableClientState(GL.GL_VERTEX_ARRAY)
        GL.glVertexPointer(3, GL.GL_FLOAT, 0, None)
        GL.glBindBuffer(GL.GL_ARRAY_BUFFER, normal_buffer.glo)
        GL.glEnableClientState(GL.GL_NORMAL_ARRAY)
        GL.glNormalPointer(GL.GL_FLOAT, 0, None)

    def draw_arrays(self, vertices: int, first: int = 0) -> None:
        self.GL.glDrawArrays(self.GL.GL_TRIANGLES, first, vertices)

    def unbind_arrays(self) -> None:
        """Leave nothing bound that moderngl does not expect."""
        GL = self.GL
        GL.glBindBuffer(GL.GL_ARRAY_BUFFER, 0)
        GL.glBindVertexArray(0)
        GL.glUseProgram(0)

    def release(self) -> None:
        self.moderngl.release()
        self._egl.release()


class CompatEGLContext:
    """A surfaceless compatibility-profile context on the EGL device display, made current.

    Also the context of the tests' fixed-function oracle (tests/oracles/fixed_function.py),
    which draws into a framebuffer of its own as this module's renderer does."""

    def __init__(self, EGL, GL):
        self.EGL, self.GL = EGL, GL
        display = self._device_display(EGL)
        major, minor = EGL.EGLint(), EGL.EGLint()
        if not display or not EGL.eglInitialize(display, ctypes.pointer(major), ctypes.pointer(minor)):
            raise GLUnavailableError("eglInitialize failed on the EGL device display")
        self.display = display
        attributes = (EGL.EGLint * 7)(EGL.EGL_SURFACE_TYPE, EGL.EGL_PBUFFER_BIT,
                                      EGL.EGL_RENDERABLE_TYPE, EGL.EGL_OPENGL_BIT,
                                      EGL.EGL_CONFORMANT, EGL.EGL_OPENGL_BIT, EGL.EGL_NONE)
        configs, count = (EGL.EGLConfig * 1)(), EGL.EGLint()
        if not EGL.eglChooseConfig(display, attributes, configs, 1, ctypes.pointer(count)) or count.value < 1:
            raise GLUnavailableError("no EGL config with EGL_OPENGL_BIT")
        if not EGL.eglBindAPI(EGL.EGL_OPENGL_API):
            raise GLUnavailableError("eglBindAPI(EGL_OPENGL_API) failed")
        # Version 2.1 and no profile mask: Mesa answers with its highest
        # compatibility profile ("4.5 (Compatibility Profile)" on llvmpipe).
        version = (EGL.EGLint * 5)(EGL.EGL_CONTEXT_MAJOR_VERSION, 2, EGL.EGL_CONTEXT_MINOR_VERSION, 1, EGL.EGL_NONE)
        self.context = EGL.eglCreateContext(display, configs[0], EGL.EGL_NO_CONTEXT, version)
        if not self.context:
            raise GLUnavailableError(f"eglCreateContext failed (0x{EGL.eglGetError():x})")
        if not EGL.eglMakeCurrent(display, EGL.EGL_NO_SURFACE, EGL.EGL_NO_SURFACE, self.context):
            raise GLUnavailableError("eglMakeCurrent without a surface failed (EGL_KHR_surfaceless_context missing?)")
        got = GL.glGetString(GL.GL_VERSION).decode()
        if "Compatibility" not in got and not got.startswith(("2.", "3.0")):
            raise GLUnavailableError(f"expected a compatibility-profile context, got OpenGL {got}")

    @staticmethod
    def _device_display(EGL):
        """The EGL device display (no window system), as pyrender's EGL platform opens it."""
        from OpenGL._opaque import opaque_pointer_cls

        def proc(name, restype, *argtypes):
            address = EGL.eglGetProcAddress(name)
            if not address:
                return None
            proto = ctypes.CFUNCTYPE(restype)
            proto.argtypes = argtypes
            return proto(address)

        query_devices = proc("eglQueryDevicesEXT", EGL.EGLBoolean)
        platform_display = proc("eglGetPlatformDisplayEXT", EGL.EGLDisplay)
        if query_devices is None or platform_display is None:
            return EGL.eglGetDisplay(EGL.EGL_DEFAULT_DISPLAY)
        n = EGL.EGLint()
        if not query_devices(0, None, ctypes.pointer(n)) or n.value < 1:
            raise GLUnavailableError("eglQueryDevicesEXT found no EGL device")
        devices = (opaque_pointer_cls("EGLDeviceEXT") * n.value)()
        query_devices(n.value, devices, ctypes.pointer(n))
        # The device the core context would be made on (context.py: Mesa's software one
        # unless --renderer native), from the same list in the same order.
        return platform_display(0x313F, devices[choose_device().index], None)  # EGL_PLATFORM_DEVICE_EXT

    def release(self) -> None:
        EGL = self.EGL
        EGL.eglMakeCurrent(self.display, EGL.EGL_NO_SURFACE, EGL.EGL_NO_SURFACE, EGL.EGL_NO_CONTEXT)
        EGL.eglDestroyContext(self.display, self.context)
        EGL.eglTerminate(self.display)


def create_compat_context():
    """A moderngl Context on a compatibility-profile EGL context (``ctx.compat`` set)."""
    return CompatContext().moderngl
