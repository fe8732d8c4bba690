"""``glgrade doctor``: can this machine grade, on which driver, and as the course's server does?

Each check is a ``Check`` (what was looked at, whether it is fine, what was found, and
what to do when it is not); the command prints them in order and exits 2 when one
that grading needs failed.  The render check draws a reference scene here and compares
it with the one shipped in reference_shaders/doctor/ (drawn on llvmpipe by
scripts/doctor_reference.py): a driver that draws a correct scene differently from it
would grade differently too, which is how softpipe's empty geometry probe once failed
every check of every submission.
"""
from __future__ import annotations

import os
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Callable, Optional

import click

# The reference scene of the render check, at a size of its own (small enough to ship).
DOCTOR_SCENE, DOCTOR_PROGRAM, DOCTOR_SIZE = "sphere-directional", "phong", 64


@dataclass(frozen=True)
class Check:
    name: str
    ok: bool
    found: str
    advice: str = ""  # what to do when not ok
    needed: bool = True  # False: grading works without it (a warning, not a failure)


def shipped_reference_path() -> Path:
    from ..io.locations import reference_dir

    return reference_dir() / "doctor" / f"{DOCTOR_SCENE}-{DOCTOR_PROGRAM}-{DOCTOR_SIZE}.npz"


def reference_scene_render(ctx):
    """The doctor's scene drawn with the reference on ``ctx``: (colour RGB float32, coverage, edge band)."""
    from ..compare.masks import edge_band
    from ..gl.program import build_program
    from ..gl.render import SceneRenderer
    from ..io.scenes import load_scene_by_name
    from ..io.shaders import reference_sources

    scene = load_scene_by_name(DOCTOR_SCENE).with_size(DOCTOR_SIZE, DOCTOR_SIZE)
    renderer = SceneRenderer(ctx, scene)
    program = build_program(ctx, *reference_sources(DOCTOR_PROGRAM), program=DOCTOR_PROGRAM)
    try:
        image = renderer.render(program)
        probe = renderer.probe()
        renderer.forget(program)
    finally:
        program.release()
        renderer.release()
    # The probe is what grading's masks come from: its coverage must be the picture's.
    return image.colour[..., :3], image.coverage, probe.coverage, edge_band(probe.object_id, probe.primitive_id)


def compare_with_shipped(colour, coverage, probe_coverage, band, shipped: dict) -> Check:
    import numpy as np

    from ..model.lab import Tolerance

    tol = Tolerance()
    ref_cov = shipped["coverage"]
    covered = max(int(ref_cov.sum()), 1)
    cov_diff = int(np.count_nonzero(coverage != ref_cov))
    probe_diff = int(np.count_nonzero(probe_coverage != ref_cov))
    inner = coverage & ref_cov & ~band
    with np.errstate(invalid="ignore"):
        diff = np.abs(colour.astype(np.float64) - shipped["colour"].astype(np.float64)).max(axis=-1)[inner]
    finite = bool(np.isfinite(diff).all()) and diff.size > 0
    worst = float(diff.max()) if finite else float("inf")  # NaN where llvmpipe drew colours: no match
    ok = (finite and worst <= tol.pixel and cov_diff / covered <= tol.coverage_fraction
          and probe_diff / covered <= tol.coverage_fraction)
    found = (f"{DOCTOR_SCENE} at {DOCTOR_SIZE} px against the shipped llvmpipe render: largest colour "
             f"difference {worst * 255:.2f}/255 off triangle edges (a check's pixel threshold is "
             f"{tol.pixel * 255:.0f}/255); coverage differs on {cov_diff} of {covered} pixels, the geometry "
             f"probe's on {probe_diff}")
    return Check("reference render", ok, found,
                 "this driver draws the reference differently from the renderer the thresholds were calibrated "
                 "on, so its verdicts cannot be trusted: grade with the default --renderer software (Mesa's "
                 "llvmpipe), and report the driver and these figures to your teacher")


def _devices_check() -> tuple[list[Check], object]:
    from ..gl.context import choose_device, egl_devices, renderer_choice
    from ..model.errors import GraderError

    devices = egl_devices()
    listed = "; ".join(d.describe() for d in devices) or "none"
    checks = [Check("EGL devices", bool(devices), listed,
                    "install Mesa's EGL: sudo apt-get install libegl1 libegl-mesa0 libgl1-mesa-dri libgbm1 "
                    "(Fedora: sudo dnf install mesa-libEGL mesa-dri-drivers)")]
    try:
        choice = renderer_choice()
        device = choose_device()
    except GraderError as exc:
        checks.append(Check("grading's device", False, str(exc).splitlines()[0], "\n".join(str(exc).splitlines()[1:])))
        return checks, None
    native = "" if device.software else " (not Mesa's software renderer: verdicts may differ from the course's)"
    checks.append(Check("grading's device", device.software or choice == "native",
                        f"--renderer {choice}: {device.describe()}{native}",
                        "unset GLGRADE_RENDERER / drop --renderer native to grade as the course does",
                        needed=False))
    return checks, device


def _context_checks() -> tuple[list[Check], object]:
    from ..gl.context import create_context, renderer_info
    from ..model.errors import GraderError

    try:
        ctx = create_context()
    except GraderError as exc:
        lines = str(exc).splitlines()
        return [Check("OpenGL 3.3 core context", False, lines[0], "\n".join(lines[1:]))], None
    info = renderer_info(ctx)
    return [Check("OpenGL 3.3 core context", True, f"{info.renderer}; OpenGL {info.version}; vendor {info.vendor}")], ctx


COMPAT_PROBE = ("import sys; sys.path.insert(0, sys.argv[1]); from grader.gl.compat import create_compat_context; "
                "ctx = create_compat_context(); print(ctx.info['GL_VERSION'])")


def _compat_check() -> Check:
    """In a child process: the compatibility context must be the only GL context of its process."""
    from ..isolation.spawn import PACKAGE_PARENT

    advice = ("only courses whose shaders read OpenGL's built-in state (GLSL 1.20, gl_LightSource: "
              "--interface gl-compat) need it; ")
    try:
        run = subprocess.run([sys.executable, "-c", COMPAT_PROBE, str(PACKAGE_PARENT)], capture_output=True,
                             text=True, timeout=120, env=dict(os.environ))
    except subprocess.TimeoutExpired:
        return Check("compatibility context", False, "no answer in 120 s", advice + "is Mesa's EGL installed?",
                     needed=False)
    if run.returncode == 0:
        return Check("compatibility context", True, f"OpenGL {run.stdout.strip()}", needed=False)
    last = (run.stderr.strip().splitlines() or ["failed"])[-1]
    if "PyOpenGL" in last or "No module named 'OpenGL'" in last:
        advice += "install it with: pip install 'glgrade[compat]'"
    else:
        advice += "Mesa's EGL gives one on llvmpipe; another driver may not"
    return Check("compatibility context", False, last, advice, needed=False)


def _render_check(ctx) -> Check:
    import numpy as np

    path = shipped_reference_path()
    if not path.is_file():
        return Check("reference render", False, f"{path} is missing", "reinstall glgrade")
    with np.load(path) as data:
        shipped = {k: data[k] for k in data.files}
    try:
        return compare_with_shipped(*reference_scene_render(ctx), shipped)
    except Exception as exc:  # a driver that cannot draw it: said, not a traceback
        return Check("reference render", False, f"drawing {DOCTOR_SCENE} failed: {exc}",
                     "grade with the default --renderer software (Mesa's llvmpipe)")


def _cache_check() -> Check:
    from ..io.cache_files import cache_root

    root = cache_root()
    if root is None:
        return Check("disk cache", True, "off (GLGRADE_CACHE_DIR=off): every check starts cold", needed=False)
    files = [p for p in root.rglob("*") if p.is_file()] if root.is_dir() else []
    size = sum(p.stat().st_size for p in files)
    return Check("disk cache", True, f"{root}: {size / 1e6:.1f} MB in {len(files)} files "
                                     "(safe to delete; GLGRADE_CACHE_DIR moves it, =off turns it off)",
                 needed=False)


def run_doctor() -> list[Check]:
    checks, _device = _devices_check()
    context_checks, ctx = _context_checks()
    checks += context_checks
    if ctx is not None:
        checks.append(_render_check(ctx))
        ctx.release()
    checks.append(_compat_check())
    checks.append(_cache_check())
    return checks


def print_checks(checks: list[Check], echo: Callable[[str], None] = click.echo) -> None:
    for c in checks:
        mark = "ok  " if c.ok else ("FAIL" if c.needed else "warn")
        echo(f"[{mark}] {c.name}: {c.found}")
        if not c.ok and c.advice:
            for line in c.advice.splitlines():
                echo(f"       -> {line}")


@click.command("doctor")
def doctor_command() -> None:
    """Check that this machine can grade: EGL devices, the driver grading uses, OpenGL, a reference render."""
    checks = run_doctor()
    print_checks(checks)
    failed = [c for c in checks if not c.ok and c.needed]
    click.echo("glgrade can grade here." if not failed else
               f"glgrade cannot grade as the course does here: {', '.join(c.name for c in failed)}.")
    sys.exit(2 if failed else 0)


def write_shipped_reference(ctx, path: Optional[Path] = None) -> Path:
    """Draw the doctor's scene on ``ctx`` (llvmpipe) and store it (scripts/doctor_reference.py)."""
    import numpy as np

    colour, coverage, _probe, _band = reference_scene_render(ctx)
    path = path or shipped_reference_path()
    path.parent.mkdir(parents=True, exist_ok=True)
    np.savez_compressed(path, colour=colour.astype(np.float16), coverage=coverage)
    return path
