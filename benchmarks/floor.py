"""The floor of a cold `glgrade check`, defined once (issue 25), for every benchmark that states one.

    .venv/bin/python benchmarks/floor.py [--lab lighting-terms] [--repeat 5] [--verify]

The floor is one fresh Python process that does only what grading a lab's visible checks
cannot do without, and nothing of glgrade: it imports NumPy and moderngl, makes the EGL
context on the device grading pins (Mesa's software renderer, gl/context.py
``choose_device``) in the worker's environment (isolation/spawn.py ``WORKER_ENV`` and
``SHADER_CACHE_OFF``: llvmpipe as the worker sets it, Mesa's shader cache off, so the
programs are compiled and JIT-compiled for real, as a student's always are), compiles the
lab's reference programs (one per ``[[programs]]`` entry: lighting-terms has one, its
vertex and fragment shader), draws each visible check's scene once with its check's program
at the lab's grading resolution into float colour and depth targets, and reads both back.

What the child draws is prepared here, in this process, by glgrade itself: the scenes'
triangles and every uniform value the grader's own renderer binds for each object
(recorded while the reference draws each check's scene once, with the check's materials),
written to a folder the child reads with NumPy alone; ``--verify`` compares the child's
pictures with those renders.  So the floor draws the same pixels as a check does, and its
process pays none of glgrade's imports, parsing or scene building.

``floor_once(prepared)`` is what other benchmarks call (perf_budget.py, class_command.py):
one run, its wall seconds and CPU seconds.  Not a test: it prints figures.
"""
from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

CHILD = r"""
import json, sys
from pathlib import Path
import numpy as np
import moderngl

folder = Path(sys.argv[1])
meta = json.loads((folder / "floor.json").read_text())
arrays = np.load(folder / "arrays.npz")
ctx = moderngl.create_context(standalone=True, backend="egl", require=330, device_index=meta["device"])
programs = {p["name"]: ctx.program(vertex_shader=p["vertex"], fragment_shader=p["fragment"])
            for p in meta["programs"]}
for draw in meta["draws"]:
    program = programs[draw["program"]]
    w, h = draw["size"]
    fbo = ctx.framebuffer([ctx.texture((w, h), 4, dtype="f4")], ctx.depth_texture((w, h)))
    fbo.use()
    ctx.viewport = (0, 0, w, h)
    ctx.enable(moderngl.DEPTH_TEST)
    fbo.clear(*draw["background"], depth=1.0)
    for obj in draw["objects"]:
        for name, value in obj["uniforms"].items():
            program[name].value = value
        content = [(ctx.buffer(arrays[key].tobytes()), "3f", name) for name, key in obj["attributes"].items()]
        ctx.vertex_array(program, content).render(moderngl.TRIANGLES)
    ctx.finish()
    colour = np.frombuffer(fbo.read(components=4, dtype="f4"), dtype="f4")
    np.frombuffer(fbo.read(components=1, dtype="f4", attachment=-1), dtype="f4")
    if len(sys.argv) > 2:  # --verify: keep what was drawn (not timed)
        np.save(Path(sys.argv[2]) / (draw["check"] + ".npy"), colour.reshape(h, w, 4)[::-1])
"""


def _jsonable(value):
    if isinstance(value, (tuple, list)):
        return [_jsonable(v) for v in value]
    if isinstance(value, (np.floating, np.integer)):
        return value.item()
    return value


def prepare(lab_id: str, folder: Path, resolution="default") -> Path:
    """Write into ``folder`` what the floor's child draws for ``lab_id``'s visible checks."""
    import moderngl

    import grader.gl.render as render
    from grader.gl.context import choose_device, create_context
    from grader.gl.program import build_program
    from grader.grading.session import GradingSession
    from grader.io.labs import find_lab
    from grader.io.shaders import reference_sources

    lab = find_lab(lab_id)
    ctx = create_context()
    session = GradingSession(ctx, resolution=resolution) if resolution != "default" else GradingSession(ctx)
    folder.mkdir(parents=True, exist_ok=True)
    arrays: dict[str, np.ndarray] = {}
    draws, programs, built = [], [], {}
    recorded: list[dict] = []
    expected: dict[str, np.ndarray] = {}
    original_bind = render.bind

    def recording_bind(program, profile, values):
        original_bind(program, profile, values)
        recorded.append({name: _jsonable(program[name].value) for name in program
                         if isinstance(program[name], moderngl.Uniform)
                         and program[name].dimension > 0 and "sampler" not in str(program[name].gl_type)})

    render.bind = recording_bind
    try:
        for check in lab.visible_checks():
            spec = lab.program(check.program)
            if check.program not in built:
                vs, fs = reference_sources(spec.reference)
                programs.append({"name": check.program, "vertex": vs.text, "fragment": fs.text})
                built[check.program] = build_program(ctx, vs, fs, program=check.program)
            program = built[check.program]
            # The check's own scene state and materials (its term isolated), as _grade_check draws it.
            state = session.scene_state(check.scene, check.vary, 1)
            scene, renderer = state.scene, state.renderer
            recorded.clear()
            expected[check.id] = renderer.render(program, materials=state.materials(check.term),
                                                 provide_nmatrix=lab.provides_nmatrix).colour
            objects = []
            for i, mesh in enumerate(renderer.meshes):
                attributes = {}
                for name, data in (("position", mesh.positions), ("normal", mesh.normals)):
                    if name in program:
                        key = f"d{len(draws)}o{i}{name}"
                        arrays[key] = np.ascontiguousarray(data, dtype="f4")
                        attributes[name] = key
                objects.append({"uniforms": recorded[i], "attributes": attributes})
            draws.append({"check": check.id, "program": check.program, "size": [scene.width, scene.height],
                          "background": list(scene.background), "objects": objects})
    finally:
        render.bind = original_bind
    meta = {"lab": lab.id, "device": choose_device().index, "programs": programs, "draws": draws}
    (folder / "floor.json").write_text(json.dumps(meta))
    np.savez(folder / "arrays.npz", **arrays)
    np.savez(folder / "expected.npz", **expected)  # glgrade's own render of each check, for --verify
    session.close()
    return folder


def floor_environment() -> dict:
    """The worker's Mesa settings (WORKER_ENV unless the caller set them; the shader cache off)."""
    from grader.isolation.spawn import SHADER_CACHE_OFF, WORKER_ENV

    env = dict(os.environ)
    for name, value in WORKER_ENV.items():
        env.setdefault(name, value)
    env.update(SHADER_CACHE_OFF)
    return env


def _children_cpu() -> float:
    import resource

    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def floor_once(prepared: Path, env: dict | None = None) -> tuple[float, float]:
    """One floor run in a fresh process: (wall seconds, CPU seconds of the process)."""
    c0, t0 = _children_cpu(), time.perf_counter()
    subprocess.run([sys.executable, "-I", "-c", CHILD, str(prepared)], check=True,
                   env=env if env is not None else floor_environment())
    return time.perf_counter() - t0, _children_cpu() - c0


def verify(prepared: Path) -> str:
    """The child's pictures against glgrade's renders of the same checks: the largest difference."""
    out = Path(tempfile.mkdtemp(prefix="glgrade-floor-verify-"))
    subprocess.run([sys.executable, "-I", "-c", CHILD, str(prepared), str(out)], check=True, env=floor_environment())
    expected = np.load(prepared / "expected.npz")
    worst = max(float(np.nanmax(np.abs(np.load(out / f"{k}.npy") - expected[k]))) for k in expected.files)
    return f"verify: {len(expected.files)} checks, largest difference from glgrade's own render {worst:.3g}"


def describe(prepared: Path) -> str:
    meta = json.loads((prepared / "floor.json").read_text())
    sizes = sorted({f"{d['size'][0]}x{d['size'][1]}" for d in meta["draws"]})
    return (f"floor of {meta['lab']}: {len(meta['programs'])} program(s) compiled, {len(meta['draws'])} draws "
            f"(one per visible check) at {', '.join(sizes)}, float colour and depth read back")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--lab", default="lighting-terms")
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--verify", action="store_true",
                    help="also check that the floor's child draws what glgrade's renderer draws for each check")
    args = ap.parse_args(argv)
    prepared = prepare(args.lab, Path(tempfile.mkdtemp(prefix="glgrade-floor-")))
    if args.verify:
        print(verify(prepared))
    floor_once(prepared)  # the first run pays the page cache, as any first process does
    runs = [floor_once(prepared) for _ in range(args.repeat)]
    walls = [w for w, _ in runs]
    print(describe(prepared))
    print(f"floor: median {statistics.median(walls):.3f} s, best {min(walls):.3f} s over {len(walls)} runs "
          f"(CPU median {statistics.median(c for _, c in runs):.3f} s); load {os.getloadavg()[0]:.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
