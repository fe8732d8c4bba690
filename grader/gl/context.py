"""The headless EGL context: made here, passed around, never a global.

Which driver draws is chosen here, not left to EGL.  EGL lists one device per driver
that can render headless (EGL_EXT_device_enumeration): on a laptop with a GPU its
first one, the one any program gets by default, is the GPU's driver (Intel, AMD,
NVIDIA, or d3d12 under WSL2), whose precision, NaN handling and loop limits no threshold
of glgrade was calibrated on.  So grading asks for the device that says it is Mesa's
software renderer (EGL_MESA_device_software: llvmpipe, or softpipe with
GALLIUM_DRIVER=softpipe), the renderer a course's server grades on; ``native`` (the
``--renderer`` option, or GLGRADE_RENDERER for a course's machines) takes EGL's first
device instead, and every report then says so (``RendererInfo.__str__``).
"""
from __future__ import annotations

import ctypes
import os
import sys
from dataclasses import dataclass
from typing import Callable, Optional

from ..model.errors import GLUnavailableError
from ..model.systems import other_system_hint

INSTALL_HINT = (
    "glgrade renders headless through EGL and needs Mesa's EGL and llvmpipe "
    "(or a GPU driver with EGL).\n"
    "  Debian/Ubuntu: sudo apt-get install libegl1 libegl-mesa0 libgl1-mesa-dri libgbm1\n"
    "  Fedora:        sudo dnf install mesa-libEGL mesa-dri-drivers\n"
    "Inside containers, check that /usr/share/glvnd/egl_vendor.d/50_mesa.json exists."
)
SOFTWARE_MISSING = (
    "Mesa's software renderer (llvmpipe) is not among this machine's EGL devices, and glgrade "
    "grades on it so that your verdicts are the course's whatever your GPU is.\n"
    "  Debian/Ubuntu (and WSL2): sudo apt-get install libegl1 libegl-mesa0 libgl1-mesa-dri libgbm1\n"
    "  Fedora:                   sudo dnf install mesa-libEGL mesa-dri-drivers\n"
    "  Arch:                     sudo pacman -S mesa\n"
    "Mesa's EGL must be registered with libglvnd: /usr/share/glvnd/egl_vendor.d/50_mesa.json.\n"
    "To grade on this machine's own driver instead (verdicts may then differ from the course's): "
    "--renderer native."
)
def install_hint(platform: str = sys.platform) -> str:
    """What to install (or where to run) for a headless EGL context on ``platform``."""
    return other_system_hint(platform) or INSTALL_HINT


RENDERER_ENV = "GLGRADE_RENDERER"  # a course's or a CI machine's choice; --renderer sets it
SOFTWARE_EXTENSION = "EGL_MESA_device_software"
_EGL_EXTENSIONS = 0x3055
_EGL_DRM_DEVICE_FILE_EXT = 0x3233
_EGL_DRM_RENDER_NODE_FILE_EXT = 0x3377


@dataclass(frozen=True)
class EGLDevice:
    """One of EGL's devices, as EGL_EXT_device_query describes it."""

    index: int  # its place in eglQueryDevicesEXT's list, the device_index moderngl takes
    extensions: tuple[str, ...]
    drm_file: Optional[str] = None  # /dev/dri/card0 for a GPU; None for a software device

    @property
    def software(self) -> bool:
        return SOFTWARE_EXTENSION in self.extensions

    def describe(self) -> str:
        what = "Mesa's software renderer" if self.software else "a hardware driver"
        return f"EGL device {self.index}: {what}" + (f" ({self.drm_file})" if self.drm_file else "")


def _libegl():
    name = "libEGL.so.1" if sys.platform.startswith("linux") else None
    if name is None:
        from ctypes.util import find_library

        name = find_library("EGL")
    if name is None:
        raise OSError("libEGL not found")
    return ctypes.CDLL(name)


def egl_devices() -> tuple[EGLDevice, ...]:
    """EGL's devices in its own order; () where EGL or device enumeration is missing."""
    try:
        egl = _libegl()
    except OSError:
        return ()
    egl.eglGetProcAddress.restype = ctypes.c_void_p
    egl.eglGetProcAddress.argtypes = [ctypes.c_char_p]
    query_at = egl.eglGetProcAddress(b"eglQueryDevicesEXT")
    string_at = egl.eglGetProcAddress(b"eglQueryDeviceStringEXT")
    if not query_at:
        return ()
    query = ctypes.CFUNCTYPE(ctypes.c_uint, ctypes.c_int, ctypes.POINTER(ctypes.c_void_p),
                             ctypes.POINTER(ctypes.c_int))(query_at)
    string = (ctypes.CFUNCTYPE(ctypes.c_char_p, ctypes.c_void_p, ctypes.c_int)(string_at)
              if string_at else (lambda _d, _n: None))
    n = ctypes.c_int(0)
    if not query(0, None, ctypes.byref(n)) or n.value < 1:
        return ()
    handles = (ctypes.c_void_p * n.value)()
    if not query(n.value, handles, ctypes.byref(n)):
        return ()

    def text(handle, name) -> Optional[str]:
        value = string(handle, name)  # NULL (and an EGL error, cleared by the next call) when not known
        return value.decode("utf-8", "replace") if value else None

    return tuple(
        EGLDevice(i, tuple((text(h, _EGL_EXTENSIONS) or "").split()),
                  text(h, _EGL_DRM_DEVICE_FILE_EXT) or text(h, _EGL_DRM_RENDER_NODE_FILE_EXT))
        for i, h in enumerate(handles[:n.value])
    )


def _software(devices: tuple[EGLDevice, ...]) -> EGLDevice:
    for device in devices:
        if device.software:
            return device
    if not devices and install_hint() is not INSTALL_HINT:  # no EGL at all: not Linux
        raise GLUnavailableError(install_hint())
    found = "; ".join(d.describe() for d in devices) or "no EGL device at all"
    raise GLUnavailableError(f"{SOFTWARE_MISSING}\n(found: {found})")


def _native(devices: tuple[EGLDevice, ...]) -> EGLDevice:
    if not devices:
        raise GLUnavailableError(f"EGL lists no device to render on.\n{install_hint()}")
    return devices[0]  # what any program gets from EGL by default


# --renderer's choices: a name -> the device it picks among EGL's.
RENDERERS: dict[str, Callable[[tuple[EGLDevice, ...]], EGLDevice]] = {"software": _software, "native": _native}
DEFAULT_RENDERER = "software"


def lab_renderer_choice(lab_renderer: Optional[str], explicit: Optional[str] = None) -> str:
    """The renderer a lab is graded on.  Precedence: ``--renderer`` (which sets
    GLGRADE_RENDERER for the process and its children), then GLGRADE_RENDERER, then the lab's
    ``renderer`` key, then software.  ``explicit``: GLGRADE_RENDERER as the process started with
    it (a worker changes its own environment when it moves to a lab's renderer)."""
    return renderer_choice(explicit or lab_renderer)


def renderer_choice(renderer: Optional[str] = None) -> str:
    """``renderer``, else GLGRADE_RENDERER, else software; refused unless it is one of RENDERERS."""
    name = (renderer or os.environ.get(RENDERER_ENV) or DEFAULT_RENDERER).strip().lower()
    if name not in RENDERERS:
        raise GLUnavailableError(f"unknown renderer {name!r} (--renderer or {RENDERER_ENV}); "
                                 f"choose one of: {', '.join(RENDERERS)}")
    return name


def choose_device(renderer: Optional[str] = None) -> EGLDevice:
    """The EGL device grading draws on (``renderer``: see renderer_choice)."""
    return RENDERERS[renderer_choice(renderer)](egl_devices())


@dataclass(frozen=True)
class RendererInfo:
    renderer: str
    version: str
    vendor: str
    software: bool = True  # Mesa's software device: the renderer glgrade's thresholds were calibrated on

    def __str__(self) -> str:
        text = f"{self.renderer} / OpenGL {self.version}"
        if not self.software:
            text += (" (this machine's own driver, not Mesa's software renderer the course grades on: "
                     "verdicts may differ)")
        return text


def create_context(require: int = 330, renderer: Optional[str] = None):
    """A standalone moderngl context on EGL with at least OpenGL ``require`` (core), on the
    device ``renderer`` picks (choose_device: Mesa's software renderer unless asked otherwise).

    Raises GLUnavailableError with installation advice instead of a bare
    traceback when EGL or a suitable driver is missing.
    """
    try:
        import moderngl
    except ImportError as exc:  # pragma: no cover - install problem
        raise GLUnavailableError(f"moderngl is not importable ({exc}); pip install moderngl") from exc
    device = choose_device(renderer)
    forced = os.environ.get("GLCONTEXT_DEVICE_INDEX")
    if forced and forced.strip() != str(device.index):
        # glcontext lets this variable override the index it is given: the pin would be undone.
        raise GLUnavailableError(f"GLCONTEXT_DEVICE_INDEX={forced} asks for another EGL device than the one "
                                 f"glgrade grades on ({device.describe()}).\nUnset GLCONTEXT_DEVICE_INDEX, or "
                                 "grade on EGL's first device with --renderer native.")
    options = dict(standalone=True, backend="egl", require=require, device_index=device.index)
    ctx = None
    if sys.platform.startswith("linux"):
        # The libraries by their sonames, which the dynamic loader finds as find_library
        # would: glcontext otherwise runs ``ldconfig -p`` twice to find them (6 ms of a
        # worker's start).  A system where they are named otherwise gets the search.
        try:
            ctx = moderngl.create_context(**options, libgl="libGL.so.1", libegl="libEGL.so.1")
        except Exception:
            pass
    if ctx is None:
        try:
            ctx = moderngl.create_context(**options)
        except Exception as exc:  # moderngl/glcontext raise bare Exceptions
            raise GLUnavailableError(
                f"could not create a headless OpenGL {require // 100}.{require % 100 // 10} "
                f"context through EGL ({device.describe()}): {exc}\n{install_hint()}"
            ) from exc
    ctx.egl_device = device  # which device it is on: renderer_info and the compatibility context read it
    return ctx


def renderer_info(ctx) -> RendererInfo:
    info = ctx.info
    return RendererInfo(
        renderer=str(info.get("GL_RENDERER", "?")),
        version=str(info.get("GL_VERSION", "?")),
        vendor=str(info.get("GL_VENDOR", "?")),
        software=getattr(getattr(ctx, "egl_device", None), "software", True),
    )
