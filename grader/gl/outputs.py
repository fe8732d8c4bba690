"""Where a linked program's fragment outputs go: the colour number (location) and index of each.

The grader reads the picture from colour attachment 0.  An output declared at
``layout(location = 3)`` (or ``index = 1``, dual-source blending's second colour) never
reaches it, and the attachment then holds whatever the driver leaves there (NaN under
llvmpipe), which without this would read as the shader computing NaN.  moderngl does not
expose glGetFragDataLocation and glGetFragDataIndex, so they are called through the EGL
loader's addresses (the context glgrade draws in is EGL's; the compatibility context too).
"""
from __future__ import annotations

import ctypes
from functools import lru_cache
from typing import Optional


@lru_cache(maxsize=1)
def _functions():
    """(glGetFragDataLocation, glGetFragDataIndex), or None where they cannot be found."""
    try:
        egl = ctypes.CDLL("libEGL.so.1")
        get = egl.eglGetProcAddress
        get.restype, get.argtypes = ctypes.c_void_p, [ctypes.c_char_p]
        found = [get(name) for name in (b"glGetFragDataLocation", b"glGetFragDataIndex")]
    except (OSError, AttributeError):
        return None
    if not all(found):
        return None
    kind = ctypes.CFUNCTYPE(ctypes.c_int, ctypes.c_uint, ctypes.c_char_p)
    return tuple(kind(address) for address in found)


def output_place(program, name: str) -> Optional[tuple[int, int]]:
    """(location, index) of the fragment output ``name`` of the linked moderngl ``program``
    (current context), or None when it is not an active output or GL cannot be asked."""
    functions = _functions()
    if functions is None:
        return None
    location, index = (f(program.glo, name.encode()) for f in functions)
    if location < 0:
        return None
    return location, max(index, 0)


def output_mismatches(program, fragment, outputs, program_name: Optional[str] = None) -> list:
    """An INTERFACE_MISMATCH verdict when no active fragment output of ``program`` is at
    location 0, index 0.  ``fragment``: its ShaderSource; ``outputs``: the names it declares."""
    import re

    from ..model.result import Verdict
    from ..model.text import printable
    from ..model.verdicts import VerdictKind

    placed = [(name, place) for name in outputs if (place := output_place(program, name)) is not None]
    if not placed or any(place == (0, 0) for _, place in placed):
        return []
    name, (location, index) = placed[0]
    at = f"location = {location}" + (f", index = {index}" if index else "")
    declaration = re.search(rf"\bout\b[^;]*\b{re.escape(name)}\b", fragment.text)
    line = fragment.text.count("\n", 0, declaration.start()) + 1 if declaration else None
    return [Verdict(
        VerdictKind.INTERFACE_MISMATCH,
        printable(f"the fragment output {name} is at layout({at}), but the picture is read from location 0 "
                  f"(index 0), so nothing this shader computes reaches it: declare it without a layout, or with "
                  f"layout(location = 0)"),
        stage="fragment", file=fragment.file, line=line, program=program_name)]
