"""Drawing a scene with any shader pair into float32 targets.

``SceneRenderer`` owns the GL objects of one scene (vertex buffers, float
render targets) and draws it with a program: the student's, a reference, a
mutant, or the grader's own probe.  Uniforms go through an interface
profile (binding.py): the references and glgrade's own interface read the
default one, a course's students read theirs; only uniforms that the program
actually has are bound (a compiler removes unused ones, which must not be an
error).
Images are returned top row first, as NumPy arrays.
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Optional

import numpy as np

from ..io.locations import reference_dir
from ..io.meshes import build_mesh
from ..model import matrices
from ..model.interface import InterfaceProfile
from ..model.scene import Lighting, Material, Scene
from ..model.shader import ShaderSource
from .binding import (attribute_names, bind, default_profile, lighting_values, matrix_values,  # noqa: F401
                      scene_values, set_uniform)  # (scene_values, set_uniform: API)
from .program import build_program
from .samplers import bind_samplers, sampler_plan, validation_log


@dataclass
class RenderedImage:
    colour: np.ndarray  # (H, W, 4) float32
    depth: np.ndarray  # (H, W) float32 window depth, 1.0 where nothing was drawn
    timings: dict[str, float] = field(default_factory=dict)
    # The GL error the draw raised ("GL_INVALID_OPERATION": OpenGL refused it), None when none.
    gl_error: Optional[str] = None

    @property
    def coverage(self) -> np.ndarray:
        return self.depth < 1.0


@dataclass
class GeometryProbe:
    """What the rasteriser interpolated for the reference vertex transform."""

    position: np.ndarray  # (H, W, 3) float32 eye-space position
    normal: np.ndarray  # (H, W, 3) float32 eye-space normal, not renormalised
    object_id: np.ndarray  # (H, W) int32, -1 where nothing was drawn
    primitive_id: np.ndarray  # (H, W) int32 triangle index within its object, -1 outside
    depth: np.ndarray

    @property
    def coverage(self) -> np.ndarray:
        return self.object_id >= 0


def internal_program(ctx, name: str, defines: tuple[str, ...] = ()):
    """The grader's own helper programs in reference_shaders/internal/."""
    base = reference_dir() / "internal"
    vs, fs = (
        ShaderSource(stage, add_defines((base / f"{name}.{ext}").read_text(), defines), f"{name}.{ext}")
        for stage, ext in (("vertex", "vert"), ("fragment", "frag"))
    )
    return build_program(ctx, vs, fs, program=name)


def add_defines(text: str, defines: tuple[str, ...]) -> str:
    """Insert ``#define`` lines right after the ``#version`` line."""
    if not defines:
        return text
    first, _, rest = text.partition("\n")
    return first + "\n" + "".join(f"#define {d}\n" for d in defines) + rest


def front_faces_first(soup, mvp: np.ndarray):
    """``soup`` with the triangles that face the scene's camera first, each group in its own
    order (a new soup; the same one where nothing moves).

    Culling stays off (a course's mesh or a student's transform may show back faces), so the
    back half of every closed object was rasterised and, where it came first, shaded and then
    drawn over.  Drawn after the front faces, it fails the depth test before llvmpipe shades it:
    the lab's 128-pixel renders took 15-20 % less time, every one the same to the bit (with
    the depth test LESS the nearest fragment wins whatever the order; only two fragments of
    exactly the same depth at one pixel are kept in the order drawn).  The order within each
    group is the mesh's, so that triangles near one another in it stay near in space (the
    pace sample's spans, grading/pace.py)."""
    corners = np.asarray(soup.positions, dtype=np.float64).reshape(-1, 3, 3)
    if not len(corners):
        return soup
    clip = np.concatenate([corners, np.ones(corners.shape[:2] + (1,))], axis=-1) @ mvp.T
    w = clip[..., 3]
    with np.errstate(divide="ignore", invalid="ignore"):
        ndc = clip[..., :2] / w[..., None]
        (ax, ay), (bx, by), (cx, cy) = (ndc[:, k].T for k in range(3))
        area = (bx - ax) * (cy - ay) - (cx - ax) * (by - ay)
    front = (w > 0).all(axis=1) & (area > 0)  # counter-clockwise on screen: GL's front face
    if front.all() or not front.any():
        return soup
    order = np.concatenate([np.flatnonzero(front), np.flatnonzero(~front)])
    corner_order = (3 * order[:, None] + np.arange(3)).reshape(-1)
    positions = np.ascontiguousarray(soup.positions[corner_order])
    normals = np.ascontiguousarray(soup.normals[corner_order])
    positions.setflags(write=False)
    normals.setflags(write=False)
    return replace(soup, positions=positions, normals=normals)


class SceneRenderer:
    """The GL objects of one scene at one resolution, ready to draw with any program."""

    def __init__(self, ctx, scene: Scene, base_dir: Optional[Path] = None):
        self.ctx, self.scene = ctx, scene
        base = base_dir or (Path(scene.source).parent if scene.source else None)
        self.view = view = matrices.view_matrix(scene.camera)
        self.projection = matrices.projection_matrix(scene.camera, scene.aspect)
        self.models = [matrices.model_matrix(obj.transform) for obj in scene.objects]
        # Every draw of this renderer (the probe's, the references', the students') gives each
        # object's triangles in this order, and every triangle index (the probe's primitive_id,
        # the per-corner colours of render_vertex_colours) counts in it.
        self.meshes = [front_faces_first(build_mesh(obj, base), self.projection @ view @ model)
                       for obj, model in zip(scene.objects, self.models)]
        self.view_model = [view @ m for m in self.models]
        self.normal_matrices = [matrices.normal_matrix(vm) for vm in self.view_model]
        self._buffers = [
            {
                "position": ctx.buffer(np.ascontiguousarray(m.positions, dtype="f4").tobytes()),
                "normal": ctx.buffer(np.ascontiguousarray(m.normals, dtype="f4").tobytes()),
            }
            for m in self.meshes
        ]
        size = (scene.width, scene.height)
        self._depth = ctx.depth_texture(size)
        self._targets = [ctx.texture(size, 4, dtype="f4") for _ in range(2)]
        self._fbo = ctx.framebuffer(color_attachments=[self._targets[0]], depth_attachment=self._depth)
        self._probe_fbo = ctx.framebuffer(color_attachments=self._targets, depth_attachment=self._depth)
        self._vaos: dict[tuple, object] = {}
        self._matrix_values: dict[tuple, dict] = {}
        self._samplers: dict[int, tuple] = {}  # program.glo -> its sampler plan (samplers.py)
        self._probe_program = None
        self._triangle_ids: list[tuple] = []  # the probe's per-object (buffer, "1f", "triangle")
        # Names this renderer in what a program last had bound (_bind_once): an object, so
        # that no later renderer can be mistaken for this one while a program remembers it.
        self._token = object()

    # -- drawing -----------------------------------------------------------
    def _values(self, index: int, profile: InterfaceProfile, lighting: Lighting, material: Material,
                provide_nmatrix: bool) -> dict:
        """binding.scene_values of object ``index``; its matrices, the same on every draw, made once."""
        key = (index, profile.space, provide_nmatrix)
        fixed = self._matrix_values.get(key)
        if fixed is None:
            fixed = self._matrix_values[key] = matrix_values(profile, self.models[index], self.view, self.projection,
                                                             self.scene.camera.eye, provide_nmatrix)
            for value in fixed.values():  # shared by every draw from now on: nobody may change them
                if isinstance(value, np.ndarray):
                    value.flags.writeable = False
        return {**fixed, **lighting_values(profile, lighting, material)}

    def _vao(self, program, index: int, extra: Optional[tuple] = None, attributes: Optional[dict] = None):
        """``extra``: one more attribute of the grader's own, (buffer, format, name), bound when
        the program reads it."""
        key = (program.glo, index, id(extra[0]) if extra is not None else 0)
        vao = self._vaos.get(key)
        if vao is None:
            names = attributes or {"position": "position", "normal": "normal"}
            content = [(self._attribute_buffer(index, key), self._attribute_format(key), name)
                       for key, name in names.items() if name in program]
            if extra is not None and extra[2] in program:
                content.append(extra)
            vao = self.ctx.vertex_array(program, content) if content else self.ctx.vertex_array(program, [])
            self._vaos[key] = vao
        return vao

    def _attribute_buffer(self, index: int, key: str):
        """Object ``index``'s buffer for binding.attribute_names' ``key``, made on first use."""
        buffers = self._buffers[index]
        if key not in buffers:
            if key == "normal4":  # a vec4 normal is a direction: w = 0, which GL's fill (w = 1) is not
                n = np.asarray(self.meshes[index].normals, dtype="f4")
                data = np.concatenate([n, np.zeros((len(n), 1), dtype="f4")], axis=1)
            else:  # one value for every vertex: a buffer of one element, read once per instance
                data = np.array([float(x) for x in key[len("const:"):].split(",")], dtype="f4")
            buffers[key] = self.ctx.buffer(np.ascontiguousarray(data).tobytes())
        return buffers[key]

    @staticmethod
    def _attribute_format(key: str) -> str:
        if key.startswith("const:"):
            return f"{key.count(',') + 1}f/i"
        return "4f" if key == "normal4" else "3f"

    def _compat(self, profile: InterfaceProfile):
        """The compatibility context's built-in state setter when ``profile`` reads it, else None."""
        if not profile.builtin_state:
            return None
        compat = getattr(self.ctx, "compat", None)
        if compat is None:
            raise RuntimeError(f"interface {profile.name!r} reads OpenGL's built-in state and needs a "
                               "compatibility-profile context (gl/compat.py)")
        return compat

    def _begin(self, fbo, clear=None, colour: bool = True) -> None:
        """Make ``fbo`` the target, clear it (its depth only where ``colour`` is False: a timed
        sample's colours are thrown away, and clearing the float colour target was 0.12 of a
        sample's 0.22 ms of clearing), and set the state every draw expects."""
        import moderngl

        fbo.use()
        if colour:
            fbo.clear(*(clear or self.scene.background), depth=1.0)
        else:
            mask = fbo.color_mask
            fbo.color_mask = (False, False, False, False)  # a clear writes what the mask lets through
            try:
                fbo.clear(depth=1.0)
            finally:
                # The sample's draw writes its colours, as every draw does.  moderngl stores a
                # framebuffer's mask and applies it to GL when the framebuffer is used (or
                # cleared): without use() the sample would draw with colour writes off, a
                # pipeline state of its own, for which llvmpipe JIT-compiles every program a
                # second time at its full render (27-30 ms a program; tests/speed/test_sample_state.py).
                fbo.color_mask = mask
                fbo.use()
        # After the last use(), which sets the framebuffer's own viewport.
        self.ctx.viewport = (0, 0, self.scene.width, self.scene.height)
        self.ctx.enable(moderngl.DEPTH_TEST)
        self.ctx.disable(moderngl.CULL_FACE | moderngl.BLEND)

    def _draw(self, fbo, program, lighting: Lighting, materials, provide_nmatrix: bool,
              per_object=None, extras=None, clear=None, spans=None, profile: Optional[InterfaceProfile] = None,
              clock: Optional[list] = None, scissor: Optional[tuple] = None):
        """``spans``: per object (first vertex, vertex count), None for all of it.  ``profile``:
        the interface the program reads (binding.py; default: glgrade's own).  ``clock``: a
        list that gets the CPU seconds of each object's draw call and the wait for it
        (ctx.finish), the state it reads set before the clock starts (time_sample).
        ``scissor``: the box (x, y, w, h) the draws are limited to, set after the whole
        framebuffer is cleared; the caller resets ``fbo.scissor``."""
        import moderngl

        profile = profile or default_profile()
        compat = self._compat(profile)
        attributes = attribute_names(profile)
        self._begin(fbo, clear, colour=clock is None)
        if scissor is not None:
            # After the clear: Mesa clears a scissored part of a framebuffer by drawing a quad
            # with shaders of its own, which llvmpipe JIT-compiles at the first such clear
            # (19 ms of every fresh worker); a whole clear is a memset.
            fbo.scissor = scissor  # applied at once to the framebuffer bound by _begin
        if clock is not None:
            self.ctx.finish()  # the clear, and whatever was queued before, is not the program's

        def call(draw) -> None:
            if clock is None:
                draw()
                return
            t0 = time.process_time()
            draw()
            self.ctx.finish()
            clock.append(time.process_time() - t0)

        samplers = self._samplers.get(program.glo)
        if samplers is None:
            samplers = self._samplers[program.glo] = sampler_plan(program)
        if samplers:
            bind_samplers(self.ctx, program, samplers)
        reusable = not samplers and per_object is None
        for i, mesh in enumerate(self.meshes):
            what = (i, lighting, materials[i], provide_nmatrix)
            values = None  # made only where they are written: a program that holds them needs none
            if not (reusable and self._holds(program, profile, what)):
                values = self._values(i, profile, lighting, materials[i], provide_nmatrix)
                self._bind(program, profile, values, what, reusable)
            if per_object is not None:
                per_object(program, i)
            first, count = (0, len(mesh.positions)) if spans is None else spans[i]
            if not count:
                continue
            if compat is not None:
                if values is None:
                    values = self._values(i, profile, lighting, materials[i], provide_nmatrix)
                compat.set_state(values, len(lighting.lights))
                compat.bind_arrays(program, self._buffers[i]["position"], self._buffers[i]["normal"])
                try:
                    call(lambda: compat.draw_arrays(count, first))
                finally:
                    compat.unbind_arrays()
                continue
            extra = extras[i] if extras is not None else None
            vao = self._vao(program, i, extra, attributes)
            call(lambda: vao.render(moderngl.TRIANGLES, vertices=count, first=first))

    def _holds(self, program, profile: InterfaceProfile, what: tuple) -> bool:
        """Whether ``program`` already holds the uniform values of the draw ``what`` (object index,
        lighting, material, whether the normal matrix is given): its last bind (_bind) was of
        this renderer's object and the very same profile, lighting and material objects (frozen,
        so the same values), and nothing else has written its uniforms since.  A uniform keeps
        its value in the program until written again, so the draw reads what bind would write.
        A pace sample draws the same program, object and material five times in a row and the
        check's full render once more: most of their binds were the same writes again."""
        index, lighting, material, nmatrix = what
        last = getattr(program, "_glgrade_bound", None)
        return (last is not None and last[0] is self._token and last[1] == index and last[2] is profile
                and last[3] is lighting and last[4] is material and last[5] == nmatrix)

    def _bind(self, program, profile: InterfaceProfile, values: dict, what: tuple, reusable: bool) -> None:
        """bind(), remembered for _holds where ``reusable``; it is not where something writes the
        program's uniforms besides bind (a per-object uniform, the sampler units)."""
        program._glgrade_bound = None  # a bind that raises part way leaves nothing remembered
        bind(program, profile, values)
        if reusable:
            index, lighting, material, nmatrix = what
            program._glgrade_bound = (self._token, index, profile, lighting, material, nmatrix)

    def _read(self, fbo, attachment: int, components: int) -> np.ndarray:
        w, h = self.scene.width, self.scene.height
        data = fbo.read(components=components, dtype="f4", attachment=attachment)
        arr = np.frombuffer(data, dtype=np.float32).reshape(h, w, components)
        return np.ascontiguousarray(arr[::-1])

    def render(
        self,
        program,
        lighting: Optional[Lighting] = None,
        materials: Optional[list[Material]] = None,
        provide_nmatrix: bool = True,
        profile: Optional[InterfaceProfile] = None,
    ) -> RenderedImage:
        """Draw every object with ``program``; lighting and materials default to the scene's.

        ``profile`` is the interface the program reads (default: glgrade's own).
        """
        lighting = lighting or self.scene.lighting
        materials = materials or [o.material for o in self.scene.objects]
        t0 = time.perf_counter()
        _ = self.ctx.error  # an error left pending by earlier work is not this draw's
        self._draw(self._fbo, program, lighting, materials, provide_nmatrix, profile=profile)
        self.ctx.finish()
        # A draw OpenGL refused (GL_INVALID_OPERATION: a program it cannot draw with in this
        # state) leaves the background: said as what it is, not as a wrong transform.
        error = self.ctx.error
        t1 = time.perf_counter()
        colour = self._read(self._fbo, 0, 4)
        depth = self._read(self._fbo, -1, 1)[..., 0]
        t2 = time.perf_counter()
        if error != "GL_NO_ERROR":
            why = validation_log(program)  # what GL says of the program, where it says anything
            error = f"{error}; program validation: {why}" if why else error
        return RenderedImage(colour, depth, {"draw": t1 - t0, "readback": t2 - t1},
                             gl_error=None if error == "GL_NO_ERROR" else error)

    def time_sample(self, program, spans, box, materials: Optional[list[Material]] = None,
                    provide_nmatrix: bool = True, profile: Optional[InterfaceProfile] = None,
                    lighting: Optional[Lighting] = None) -> float:
        """CPU seconds this process spent drawing a bounded sample of the scene: per object,
        the vertex span of ``spans``, only inside the scissor ``box`` (x, y, w, h, GL window
        coordinates).  What it draws is thrown away; it measures a program's pace at a
        bounded cost.  CPU time (llvmpipe's threads included), not wall time: what other
        processes do to the machine does not count.

        Only the draw call and the wait for it (ctx.finish) are timed, per object: the state
        the draw reads is set before the clock starts, because how it is set differs between
        programs that should be timed alike (a few uniform writes for a program that reads
        uniforms, some hundred Python-side GL calls for one that reads OpenGL's built-in
        state, gl/compat.py), and it is the grader's cost, not the program's."""
        materials = materials or [o.material for o in self.scene.objects]
        clock: list[float] = []
        try:
            self._draw(self._fbo, program, lighting or self.scene.lighting, materials, provide_nmatrix, spans=spans,
                       profile=profile, clock=clock, scissor=box)
            return sum(clock)
        finally:
            self._fbo.scissor = None

    def render_vertex_colours(self, colours: list[np.ndarray], flat: bool) -> RenderedImage:
        """Rasterise per-corner colours ((3n, 4) per object) with smooth or flat interpolation."""
        program = internal_program(self.ctx, "vertex_colour", ("FLAT",) if flat else ())
        extras = [(self.ctx.buffer(np.ascontiguousarray(c, dtype="f4").tobytes()), "4f", "colour") for c in colours]
        try:
            self._draw(self._fbo, program, self.scene.lighting, [o.material for o in self.scene.objects], False, extras=extras)
            colour = self._read(self._fbo, 0, 4)
            depth = self._read(self._fbo, -1, 1)[..., 0]
        finally:
            self.forget(program)
            for b, _, _ in extras:
                b.release()
            program.release()
        return RenderedImage(colour, depth)

    def probe(self) -> GeometryProbe:
        """Eye-space positions, normals and triangle ids as the reference pipeline rasterises them."""
        if self._probe_program is None:
            self._probe_program = internal_program(self.ctx, "probe")
            # Each corner's triangle index (the arrays are unindexed: triangle k is vertices
            # 3k..3k+2), as an attribute: see probe.vert for why not gl_PrimitiveID.
            self._triangle_ids = [
                (self.ctx.buffer(np.repeat(np.arange(len(m.positions) // 3, dtype="f4"), 3).tobytes()), "1f", "triangle")
                for m in self.meshes
            ]
        materials = [o.material for o in self.scene.objects]

        def object_id(program, i):
            set_uniform(program, "objectId", float(i))

        # Ids are cleared to -1 so that background pixels are told apart from object 0.
        self._draw(self._probe_fbo, self._probe_program, self.scene.lighting, materials, True,
                   per_object=object_id, extras=self._triangle_ids, clear=(0.0, 0.0, 0.0, -1.0))
        pos = self._read(self._probe_fbo, 0, 4)
        nrm = self._read(self._probe_fbo, 1, 4)
        depth = self._read(self._probe_fbo, -1, 1)[..., 0]
        covered = depth < 1.0
        object_id_img = np.where(covered, pos[..., 3], -1).astype(np.int32)
        prim = np.where(covered, nrm[..., 3], -1).astype(np.int32)
        return GeometryProbe(pos[..., :3].copy(), nrm[..., :3].copy(), object_id_img, prim, depth)

    def forget(self, program) -> None:
        """Release the vertex arrays built for ``program``, which is being released: each holds
        GL objects, and GL may give a released program's name to a later one, which must not
        be handed the old program's arrays (their attribute locations)."""
        for key in [k for k in self._vaos if k[0] == program.glo]:
            self._vaos.pop(key).release()
        self._samplers.pop(program.glo, None)

    def release(self) -> None:
        if self.ctx.fbo is not None and self.ctx.fbo in (self._fbo, self._probe_fbo):
            # moderngl keeps the framebuffer last used as the context's bound one and binds it
            # again after making the next framebuffer: a deleted name there is GL_INVALID_OPERATION,
            # pending for whoever draws next on this context (another session's first check).
            self.ctx.detect_framebuffer(0).use()
        for vao in self._vaos.values():
            vao.release()
        self._vaos.clear()
        for bufs in self._buffers:
            for b in bufs.values():
                b.release()
        for obj in (self._fbo, self._probe_fbo, self._depth, *self._targets):
            obj.release()
        if self._probe_program is not None:
            self._probe_program.release()
            for buf, _, _ in self._triangle_ids:
                buf.release()

