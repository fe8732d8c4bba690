"""Every sampler of a student's program on a texture unit of its own, with a white texture.

A course whose material colour is multiplied by a texture (``texture(diffuseMap,
uv) * material.diffuse``) draws with a texture the grader does not have; a 1x1
white texture of the sampler's type makes the product the material's own colour,
which is what the scenes grade.  Every sampler defaults to unit 0, and OpenGL
refuses a draw whose program has samplers of two types on one unit (a
``sampler2D`` and a ``samplerCube``: GL_INVALID_OPERATION, nothing drawn), so
each sampler gets its own unit: a correct shader must never be told its
transform is wrong because the grader left its samplers where GL put them.

A sampler type with no white texture here (1D, shadow, integer samplers) still
gets its own unit, so the draw is not refused; it samples an incomplete texture,
which reads as black, and ``glgrade interface`` lists the uniform.
"""
from __future__ import annotations

from typing import Optional

# GL type -> how to make its 1x1 (x1) white texture
_WHITE = {
    0x8B5E: "2d",    # sampler2D
    0x8B60: "cube",  # samplerCube
    0x8B5F: "3d",    # sampler3D
    0x8DC1: "array",  # sampler2DArray
}
# Every sampler type of core GLSL 3.30 (and ES), so a program's samplers are told from other uniforms.
SAMPLER_TYPES = frozenset({
    0x8B5D, 0x8B5E, 0x8B5F, 0x8B60, 0x8B61, 0x8B62, 0x8DC0, 0x8DC1, 0x8DC3, 0x8DC4, 0x8DC5, 0x9108, 0x910B,
    0x8DC9, 0x8DCA, 0x8DCB, 0x8DCC, 0x8DCE, 0x8DCF, 0x8DD1, 0x8DD2, 0x8DD3, 0x8DD4, 0x8DD6, 0x8DD7, 0x8B63,
    0x8B64, 0x8DCD, 0x8DD5, 0x8DC2, 0x8DC8, 0x8DD0, 0x8DD8, 0x9109, 0x910A, 0x910C, 0x910D,
})
_WHITE_RGBA = bytes([255, 255, 255, 255])


def _white(ctx, kind: str):
    """The context's white texture of ``kind``, made on first use and kept with the context."""
    cache = getattr(ctx, "_glgrade_white", None)
    if cache is None:
        cache = {}
        ctx._glgrade_white = cache
    tex = cache.get(kind)
    if tex is None:
        if kind == "2d":
            tex = ctx.texture((1, 1), 4, _WHITE_RGBA)
        elif kind == "cube":
            tex = ctx.texture_cube((1, 1), 4, _WHITE_RGBA * 6)
        elif kind == "3d":
            tex = ctx.texture3d((1, 1, 1), 4, _WHITE_RGBA)
        else:
            tex = ctx.texture_array((1, 1, 1), 4, _WHITE_RGBA)
        cache[kind] = tex
    return tex


def sampler_plan(program) -> tuple[tuple[str, int, int, Optional[str]], ...]:
    """(uniform, first unit, array length, white texture kind or None) per active sampler, units from 0."""
    plan, unit = [], 0
    for name in program:
        member = program[name]
        if getattr(member, "gl_type", None) not in SAMPLER_TYPES:
            continue
        length = max(int(getattr(member, "array_length", 1)), 1)
        plan.append((name, unit, length, _WHITE.get(member.gl_type)))
        unit += length
    return tuple(plan)


def bind_samplers(ctx, program, plan) -> None:
    """Point each sampler at its unit and bind the white texture there."""
    for name, unit, length, kind in plan:
        program[name].value = unit if length == 1 else tuple(range(unit, unit + length))
        if kind is not None:
            tex = _white(ctx, kind)
            for u in range(unit, unit + length):
                tex.use(location=u)


def validation_log(program) -> Optional[str]:
    """Why GL will not draw with ``program`` in the current state (glValidateProgram's log),
    or None when it validates or cannot be asked.

    Asked only after a draw was refused, through PyOpenGL on the current EGL context
    (moderngl has no glValidateProgram): its import costs some 100 ms, which no draw that
    works pays.
    """
    import os
    import sys

    if "OpenGL" in sys.modules and os.environ.get("PYOPENGL_PLATFORM") != "egl":
        return None  # PyOpenGL is bound to another platform: it cannot reach this context
    os.environ.setdefault("PYOPENGL_PLATFORM", "egl")
    try:
        from OpenGL import GL

        GL.glValidateProgram(program.glo)
        if GL.glGetProgramiv(program.glo, GL.GL_VALIDATE_STATUS):
            return None
        log = GL.glGetProgramInfoLog(program.glo)
    except Exception:  # no PyOpenGL, no EGL platform: the GL error alone is said
        return None
    text = (log.decode("utf-8", "replace") if isinstance(log, bytes) else str(log or "")).strip()
    return text or None
