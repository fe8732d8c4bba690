"""Startup cost (imports, EGL context) and render time per scene at 256 x 256.

Issue 2's benchmark: measured, never asserted in tests.  Run:
    .venv/bin/python benchmarks/startup_and_render.py [--repeat 20]
"""
from __future__ import annotations

import argparse
import subprocess
import sys
import time


def import_cost() -> float:
    """Seconds for a fresh interpreter to import what grading needs."""
    code = "import time; t=time.perf_counter(); import grader.grading.session; print(time.perf_counter()-t)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    return float(out.stdout.strip())


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--repeat", type=int, default=20)
    parser.add_argument("--size", type=int, default=256)
    args = parser.parse_args()

    imports = min(import_cost() for _ in range(3))
    from grader.gl.context import create_context, renderer_info
    from grader.gl.program import build_program
    from grader.gl.render import SceneRenderer
    from grader.io.scenes import list_scenes, load_scene
    from grader.io.shaders import reference_sources

    t = time.perf_counter()
    ctx = create_context()
    t_ctx = time.perf_counter() - t
    print(f"renderer: {renderer_info(ctx)}")
    print(f"imports {imports * 1000:.0f} ms, context {t_ctx * 1000:.0f} ms")
    programs = {}
    for name in ("phong", "gouraud", "flat"):
        t = time.perf_counter()
        programs[name] = build_program(ctx, *reference_sources(name))
        print(f"compile {name}: {(time.perf_counter() - t) * 1000:.1f} ms")
    print(f"\n{'scene':26} {'triangles':>9} {'setup ms':>9} " + " ".join(f"{n + ' ms':>11}" for n in programs))
    for path in list_scenes():
        scene = load_scene(path).with_size(args.size, args.size)
        t = time.perf_counter()
        renderer = SceneRenderer(ctx, scene)
        setup = time.perf_counter() - t
        times = []
        for program in programs.values():
            renderer.render(program)  # warm
            t = time.perf_counter()
            for _ in range(args.repeat):
                renderer.render(program)
            times.append((time.perf_counter() - t) / args.repeat)
        tris = sum(m.triangle_count for m in renderer.meshes)
        print(f"{scene.name:26} {tris:9d} {setup * 1000:9.1f} " + " ".join(f"{x * 1000:11.2f}" for x in times))
        renderer.release()


if __name__ == "__main__":
    main()
