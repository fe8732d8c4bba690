"""Measure what the pace check's RATIO_LIMIT must separate (grading/pace.py, docs/threat-model.md).

For every check of a lab (hidden ones included) it draws the pace sample with
correct shaders (the reference as a student, independent correct ones,
heavy-but-correct ones written the long way round) and with runaway loops,
and prints, per submission, the warm sample's ratio to the reference's (min
to max over the checks) and the first draw's (compile included), by two
measures:

- ``draw``: what grading measures (SceneRenderer.time_sample): the CPU time of
  the draw call and ctx.finish alone, the state set before the clock starts;
- ``all``: the measure before it, the CPU time of the whole sample draw,
  setting the state included (uniform writes, or under gl-compat some
  hundred Python-side GL calls per object).

One process per interface, in the worker's Mesa settings (isolation/spawn.py), Mesa's
shader cache off as in a worker::

    .venv/bin/python benchmarks/calibrate_pace.py             # glgrade's interface, lighting-terms
    .venv/bin/python benchmarks/calibrate_pace.py --gl-compat # built-in state, point-light-terms

A runaway loop's sample takes up to seconds: the whole run takes minutes.
"""
from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from grader.isolation.spawn import SHADER_CACHE_OFF, WORKER_ENV  # noqa: E402

for _name, _value in WORKER_ENV.items():  # before any GL is loaded
    os.environ.setdefault(_name, _value)
os.environ.update(SHADER_CACHE_OFF)  # as in a worker: every first draw compiles

from grader.diagnose.submission import write_reference_submission  # noqa: E402
from grader.gl.binding import default_profile  # noqa: E402
from grader.grading.pace import FLOOR_S, RATIO_LIMIT, choose_sample  # noqa: E402
from grader.grading.session import GradingSession  # noqa: E402
from grader.io.labs import find_lab, load_lab  # noqa: E402
from grader.io.profiles import with_interface  # noqa: E402

SUB = ROOT / "tests" / "submissions"
COMPAT = ROOT / "tests" / "interfaces" / "shaders" / "gl-compat"
UNIFORM_CORRECT = [ROOT / "examples/submissions/phong-correct", SUB / "correct/phong-split-nmatrix",
                   SUB / "correct/phong-cofactor-loop", SUB / "corpus/correct-webgl-style",
                   SUB / "corpus/correct-learnopengl-style"]
UNIFORM_HEAVY = [SUB / "pace/glgrade" / n for n in ("every-light-slot", "two-inverses", "lighting-four-times",
                                                    "sixty-four-sines")]
UNIFORM_RUNAWAY = [SUB / "pace/glgrade" / n for n in ("loop-two-billion", "vertex-forever", "fragment-forever")]
UNIFORM_RUNAWAY.append(SUB / "faulty/infinite-loop")
COMPAT_CORRECT = [COMPAT / "correct", COMPAT / "attenuation-missing", COMPAT / "diffuse-unclamped"]
COMPAT_HEAVY = [SUB / "pace/gl-compat" / n for n in ("hand-made-inverses", "lighting-four-times", "sixty-four-sines")]
COMPAT_RUNAWAY = [SUB / "pace/gl-compat" / n for n in ("loop-two-billion", "vertex-forever", "fragment-forever")]
COMPAT_RUNAWAY.append(COMPAT / "endless-loop")


def whole_sample_s(renderer, program, spans, box, materials, nmatrix, profile) -> float:
    """The measure before SceneRenderer.time_sample's: the whole sample draw, state included."""
    renderer._fbo.scissor = box
    try:
        t0 = time.process_time()
        renderer._draw(renderer._fbo, program, renderer.scene.lighting, materials, nmatrix, spans=spans,
                       profile=profile)
        renderer.ctx.finish()
        return time.process_time() - t0
    finally:
        renderer._fbo.scissor = None


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--gl-compat", action="store_true", help="built-in state (point-light-terms)")
    args = parser.parse_args()
    if args.gl_compat:
        lab = with_interface(load_lab(ROOT / "tests/interfaces/labs/point-light-terms"), "gl-compat")
        groups = (("correct", COMPAT_CORRECT), ("heavy", COMPAT_HEAVY), ("runaway", COMPAT_RUNAWAY))
    else:
        lab = find_lab("lighting-terms")
        groups = (("correct", UNIFORM_CORRECT), ("heavy", UNIFORM_HEAVY), ("runaway", UNIFORM_RUNAWAY))
    profile = lab.interface or default_profile()
    session = GradingSession(disk_cache=False)
    grader = session.grader("lighting")
    if profile.builtin_state:
        session.use_compat_context()
    nmatrix = lab.provides_nmatrix
    checks = list(lab.checks)
    print(f"lab {lab.id}, interface {profile.name}, renderer {session.renderer}, "
          f"{', '.join(f'{k}={v}' for k, v in WORKER_ENV.items())}; limit {RATIO_LIMIT:g}x, floor {FLOOR_S * 1e3:g} ms")
    # Per check: the state, its sample, the materials and the reference's warm time by both measures.
    plans, spread = [], []
    for check in checks:
        fit = grader._fit(profile, check, 11)
        if fit.skip:
            print(f"  {check.id}: skipped ({fit.skip})")
            continue
        state = session.scene_state(check.scene, check.vary, 11, fit.scene.lighting if fit.notes else None)
        sample = choose_sample(state)
        if sample is None:
            continue
        spec = lab.program(check.program)
        materials = state.materials(check.term)
        reference = session.reference_program(spec.reference)
        r = state.renderer
        ref_draws = [r.time_sample(reference, sample.spans, sample.box, materials) for _ in range(6)]
        ref_draw = min(ref_draws[:2])  # as grading measures it (grading/pace.py)
        spread.append(max(ref_draws[1:]) / ref_draw)
        ref_all = min(whole_sample_s(r, reference, sample.spans, sample.box, materials, True, None) for _ in range(3))
        plans.append((check, state, sample, materials, ref_draw, ref_all))
    print("reference's warm sample, ms: draw " + " ".join(f"{p[4] * 1e3:.3f}" for p in plans)
          + "; all " + " ".join(f"{p[5] * 1e3:.3f}" for p in plans)
          + f"; its slowest of 5 warm draws is up to {max(spread):.1f} times the measured one")
    with tempfile.TemporaryDirectory() as tmp:
        folders = [] if profile.builtin_state else [  # the references read glgrade's interface
            ("correct", Path(write_reference_submission(lab, Path(tmp) / "reference")))]
        folders += [(group, f) for group, fs in groups for f in fs]
        print(f"{'group':8} {'submission':28} {'warm draw':>15} {'warm all':>15} {'first draw':>10}")
        for group, folder in folders:
            programs, verdicts = grader._compile_student(lab, folder, profile)[:2]
            if verdicts:
                print(f"{group:8} {folder.name:28} not built: {[v.message[:80] for v in verdicts]}")
                continue
            warm_draw, warm_all, first = [], [], []
            for check, state, sample, materials, ref_draw, ref_all in plans:
                program = programs[check.program]
                r = state.renderer
                args_ = (program, sample.spans, sample.box, materials)
                first.append(r.time_sample(*args_, provide_nmatrix=nmatrix, profile=profile) / max(ref_draw, FLOOR_S))
                repeat = 1 if group == "runaway" else 2
                warm_draw.append(min(r.time_sample(*args_, provide_nmatrix=nmatrix, profile=profile)
                                     for _ in range(repeat)) / max(ref_draw, FLOOR_S))
                warm_all.append(min(whole_sample_s(r, *args_, nmatrix, profile)
                                    for _ in range(repeat)) / max(ref_all, FLOOR_S))
            session._release_student_programs()

            def span(xs):
                return f"{min(xs):7.1f}-{max(xs):<7.1f}"
            print(f"{group:8} {folder.name:28} {span(warm_draw):>15} {span(warm_all):>15} {max(first):10.1f}",
                  flush=True)


if __name__ == "__main__":
    main()
