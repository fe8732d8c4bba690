"""The headless EGL context: made here, passed around, never a global."""
from __future__ import annotations

import sys
from dataclasses import dataclass

from ..model.errors import GLUnavailableError

INSTALL_HINT = (
    "glgrade renders headless through EGL and needs Mesa's EGL and llvmpipe "
    "(or a GPU driver with EGL).\n"
    "  Debian/Ubuntu: sudo apt-get install libegl1 libegl-mesa0 libgl1-mesa-dri libgbm1\n"
    "  Fedora:        sudo dnf install mesa-libEGL mesa-dri-drivers\n"
    "Inside containers, check that /usr/share/glvnd/egl_vendor.d/50_mesa.json exists."
)


@dataclass(frozen=True)
class RendererInfo:
    renderer: str
    version: str
    vendor: str

    def __str__(self) -> str:
        return f"{self.renderer} / OpenGL {self.version}"


def create_context(require: int = 330):
    """A standalone moderngl context on EGL with at least OpenGL ``require`` (core).

    Raises GLUnavailableError with installation advice instead of a bare
    traceback when EGL or a suitable driver is missing.
    """
    try:
        import moderngl
    except ImportError as exc:  # pragma: no cover - install problem
        raise GLUnavailableError(f"moderngl is not importable ({exc}); pip install moderngl") from exc
    if sys.platform.startswith("linux"):
        # The libraries by their sonames, which the dynamic loader finds as find_library
        # would: glcontext otherwise runs ``ldconfig -p`` twice to find them (6 ms of a
        # worker's start).  A system where they are named otherwise gets the search.
        try:
            return moderngl.create_context(standalone=True, backend="egl", require=require,
                                           libgl="libGL.so.1", libegl="libEGL.so.1")
        except Exception:
            pass
    try:
        return moderngl.create_context(standalone=True, backend="egl", require=require)
    except Exception as exc:  # moderngl/glcontext raise bare Exceptions
        raise GLUnavailableError(
            f"could not create a headless OpenGL {require // 100}.{require % 100 // 10} "
            f"context through EGL: {exc}\n{INSTALL_HINT}"
        ) from exc


def renderer_info(ctx) -> RendererInfo:
    info = ctx.info
    return RendererInfo(
        renderer=str(info.get("GL_RENDERER", "?")),
        version=str(info.get("GL_VERSION", "?")),
        vendor=str(info.get("GL_VENDOR", "?")),
    )
