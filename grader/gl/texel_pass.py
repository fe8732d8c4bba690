"""One full-screen pass that runs a program once per input texel: a GLSL function as a NumPy function.

The colour lab grades functions, not pictures: each grid point is one texel of an
RGBA32F input texture, the program reads it with ``texelFetch(<sampler>,
ivec2(gl_FragCoord.xy), 0)`` and writes its result to an RGBA32F target of the same
size, drawn as one triangle that covers the viewport.  The program itself (the
student's function inside the grader's main) is the colour lab's; this module only
holds the GL objects, so that moderngl stays in gl/.
"""
from __future__ import annotations

import numpy as np

TEXTURE_WIDTH = 256  # texels per row of the input texture


class TexelPass:
    """Runs programs over (N, 3) float32 inputs; owns the vertex arrays it made (``release``)."""

    def __init__(self, ctx):
        self.ctx = ctx
        self._vao_cache: dict[int, object] = {}
        self._default = None

    def _default_framebuffer(self):
        if self._default is None:
            self._default = self.ctx.detect_framebuffer(0)
        return self._default

    def run(self, program, inputs: np.ndarray, components: int, sampler: str) -> np.ndarray:
        """(N, components) float32: the first ``components`` outputs of ``program`` for each of the
        (N, 3) inputs (any leading shape), which it reads through the sampler uniform ``sampler``."""
        import moderngl

        pts = np.asarray(inputs, dtype=np.float32).reshape(-1, 3)
        n = len(pts)
        w = min(TEXTURE_WIDTH, max(n, 1))
        h = max(1, -(-n // w))
        data = np.zeros((h * w, 4), dtype=np.float32)
        data[:n, :3] = pts
        ctx = self.ctx
        tex = ctx.texture((w, h), 4, data.tobytes(), dtype="f4")
        tex.filter = (moderngl.NEAREST, moderngl.NEAREST)
        target = ctx.texture((w, h), 4, dtype="f4")
        fbo = ctx.framebuffer(color_attachments=[target])
        try:
            fbo.use()
            ctx.viewport = (0, 0, w, h)
            ctx.disable(moderngl.DEPTH_TEST | moderngl.CULL_FACE | moderngl.BLEND)
            fbo.clear(0.0, 0.0, 0.0, 0.0)
            tex.use(location=0)
            if sampler in program:
                program[sampler].value = 0
            vao = self._vao_cache.get(program.glo)
            if vao is None:
                vao = self._vao_cache[program.glo] = ctx.vertex_array(program, [])
            vao.render(moderngl.TRIANGLES, vertices=3)
            raw = fbo.read(components=4, dtype="f4")
        finally:
            # Bind framebuffer 0 before deleting ours: moderngl re-binds "the bound
            # framebuffer" when it makes the next one, and a deleted name is a GL error.
            self._default_framebuffer().use()
            fbo.release()
            target.release()
            tex.release()
        out = np.frombuffer(raw, dtype=np.float32).reshape(h * w, 4)[:n]
        return np.ascontiguousarray(out[:, :components])

    def forget(self, program) -> None:
        """Release the vertex array drawn with ``program`` (it is about to be released)."""
        vao = self._vao_cache.pop(program.glo, None)
        if vao is not None:
            vao.release()

    def release(self) -> None:
        for vao in self._vao_cache.values():
            vao.release()
        self._vao_cache.clear()
