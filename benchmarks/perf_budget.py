"""The performance budget of issue 5, measured (not asserted): docs/benchmarks.md has the figures.

    .venv/bin/python benchmarks/perf_budget.py [--lab lighting-terms] [--repeat 5] [--out perf.json]

Measures, for one lab:

- warm: one GradingSession reused (as a batch worker does), the lab's full
  check (all visible and hidden checks, diagnosis on failure) of a correct
  submission (examples/submissions/phong-correct, or the inlined references
  where the lab needs other files) and of a faulty one (a catalogue mutant as
  student files), repeated; the first grade of a fresh
  session is reported separately ("first").
- cold: ``glgrade check LAB <correct submission>`` in a fresh process, wall
  clock, repeated (visible checks, as a student runs it); plus an in-process cold run broken into
  imports, context, session set-up and the first grade.
- the floor (benchmarks/floor.py, issue 25's definition), measured in the same run,
  interleaved with the cold runs (so both see the same load): one fresh process
  doing numpy + moderngl + the EGL context + the lab's reference programs compiled
  (shader cache off, as in a worker) + each visible check's scene drawn once at the
  grading resolution with float readbacks, nothing of glgrade.  The cold figure's
  ratio to it is the target (<= 2.5x).
- watch: a warm worker's regrade after a save (``check --watch``), from the
  rewrite to the report (issue 14: <= 0.15 s for a passing lab).
- where the time goes: every step is timed by wrapping the grader's own
  functions (compile = build_program, and llvmpipe's JIT at a program's first
  draw; draw = SceneRenderer draws and ctx.finish; readback = framebuffer
  reads); overhead = everything else (masks, oracle, comparison, diagnosis
  ranking, result building) as a fraction of the total.  ``--profile`` adds
  the top cProfile entries of a warm and a cold grade.

- probing (issue 10): the warm failing lab check with behaviour diagnosis (probing and
  fitting) against the same grade without it, for the catalogue mutant and for the
  corpus's non-literal mistakes of the lab; budget 3x.

Targets (issue 5): warm < 1 s, cold < 3 s, overhead < 50 %.  Nothing in the
grader is changed here; hot spots are reported for the owners to cut.
"""
from __future__ import annotations

import argparse
import cProfile
import io
import json
import os
import pstats
import statistics
import subprocess
import sys
import tempfile
import time
from contextlib import contextmanager
from pathlib import Path

from grader.isolation.spawn import SHADER_CACHE_OFF
from grader.model.request import GradingRequest

ROOT = Path(__file__).resolve().parents[1]
PHONG_CORRECT = ROOT / "examples" / "submissions" / "phong-correct"
GLGRADE = ROOT / ".venv" / "bin" / "glgrade"


class StepTimer:
    """Wraps the grader's compile, draw and readback functions and adds up their time."""

    def __init__(self):
        self.t = {"compile": 0.0, "draw": 0.0, "readback": 0.0}
        self._undo = []

    def _wrap(self, owner, name, step):
        original = getattr(owner, name)
        timer = self

        def wrapped(*args, **kwargs):
            t0 = time.perf_counter()
            try:
                return original(*args, **kwargs)
            finally:
                timer.t[step] += time.perf_counter() - t0

        setattr(owner, name, wrapped)
        self._undo.append((owner, name, original))

    def install(self):
        import moderngl

        import grader.gl.render as render
        import grader.grading.session as grading

        self._wrap(grading, "build_program", "compile")
        self._wrap(render, "build_program", "compile")  # the grader's internal programs (probe)
        self._wrap(render.SceneRenderer, "_draw", "draw")
        self._wrap(moderngl.Context, "finish", "draw")  # render() waits for the rasteriser here
        self._wrap(render.SceneRenderer, "_read", "readback")
        return self

    def uninstall(self):
        for owner, name, original in reversed(self._undo):
            setattr(owner, name, original)
        self._undo.clear()

    @contextmanager
    def measuring(self):
        before = dict(self.t)
        box = {}
        t0 = time.perf_counter()
        yield box
        box["total"] = time.perf_counter() - t0
        for k in self.t:
            box[k] = self.t[k] - before[k]
        box["overhead"] = box["total"] - sum(box[k] for k in self.t)
        box["overhead_fraction"] = box["overhead"] / box["total"] if box["total"] else 0.0


def correct_submission(lab_id: str, folder: Path) -> Path:
    """examples/submissions/phong-correct where it has the lab's files, else the inlined references."""
    from grader.diagnose.submission import write_reference_submission
    from grader.io.labs import find_lab

    lab = find_lab(lab_id)
    if all((PHONG_CORRECT / f).is_file() for f in lab.files):
        return PHONG_CORRECT
    return write_reference_submission(lab, folder)


def _faulty(lab, folder: Path, mutant: str) -> Path:
    from grader.diagnose.submission import write_reference_submission

    return write_reference_submission(lab, folder, mutant)


def _profile(fn, top: int = 25) -> str:
    prof = cProfile.Profile()
    prof.enable()
    fn()
    prof.disable()
    out = io.StringIO()
    pstats.Stats(prof, stream=out).sort_stats("cumulative").print_stats(top)
    text = out.getvalue()
    out = io.StringIO()
    pstats.Stats(prof, stream=out).sort_stats("tottime").print_stats(top)
    return text + "\n" + out.getvalue()


def _session(ctx=None, resolution="default"):
    from grader.grading.session import GradingSession

    return GradingSession(ctx) if resolution == "default" else GradingSession(ctx, resolution=resolution)


def warm(lab_id: str, repeat: int, mutant: str, profile: bool, resolution="default") -> dict:
    import warnings

    from grader.io.labs import find_lab

    warnings.simplefilter("ignore")
    lab = find_lab(lab_id)
    timer = StepTimer().install()
    out: dict = {"lab": lab_id, "checks": len(lab.checks), "resolution": str(resolution)}
    with tempfile.TemporaryDirectory() as tmp:
        faulty = _faulty(lab, Path(tmp) / "faulty", mutant)
        correct = correct_submission(lab_id, Path(tmp) / "correct")
        with timer.measuring() as first:
            session = _session(None, resolution)
            r = session.grade(GradingRequest.of(lab, include_hidden=True, seed=11), correct)
        first["passed"] = r.passed
        out["first"] = first  # a fresh session: context, references, masks, the grade
        runs = {"correct": [], "faulty": []}
        for _ in range(repeat):
            for kind, folder in (("correct", correct), ("faulty", faulty)):
                with timer.measuring() as m:
                    r = session.grade(GradingRequest.of(lab, include_hidden=True, seed=11), folder)
                m["passed"] = r.passed
                m["failed_checks"] = sum(not c.passed for c in r.checks)
                runs[kind].append(m)
        for kind, ms in runs.items():
            best = min(ms, key=lambda m: m["total"])
            out[kind] = {"median_s": statistics.median(m["total"] for m in ms), "best": best, "runs": len(ms)}
        if profile:
            out["profile_warm_correct"] = _profile(lambda: session.grade(GradingRequest.of(lab, include_hidden=True, seed=11), correct))
            out["profile_warm_faulty"] = _profile(lambda: session.grade(GradingRequest.of(lab, include_hidden=True, seed=11), faulty))
    timer.uninstall()
    return out


# Non-literal mistakes for the probing figure: the catalogue has no mutant that looks
# exactly like them, so they pay for probing and fitting (docs/diagnosis.md).
PROBING_VARIANTS = {"lighting-terms": ("fixed-exponent-32", "diffuse-uses-specular-colour"),
                    "light-sources": ("attenuation-no-quadratic", "directional-attenuated-distance-1")}


def probing_cost(lab_id: str, repeat: int, mutant: str) -> dict:
    """A failing lab check (warm, hidden checks included) with behaviour diagnosis and without.

    Without = behaviour.with_behaviour (which the lighting grader imports when it
    diagnoses) replaced by the catalogue's ranking alone, i.e. the failing lab check as it
    was before probing; both in the same session and run, best of
    ``repeat``.  Measured for the catalogue mutant of the faulty figure and for the corpus's
    non-literal variants of the lab.
    """
    import warnings

    import grader.grading.behaviour as behaviour
    from grader.io.labs import find_lab

    warnings.simplefilter("ignore")
    lab = find_lab(lab_id)
    corpus = ROOT / "tests" / "submissions" / "corpus"
    with_behaviour = behaviour.with_behaviour
    without = lambda *a: (a[-1], {})  # noqa: E731 - the ranked catalogue names, unchanged
    out = {}
    with tempfile.TemporaryDirectory() as tmp:
        folders = {f"mutant {mutant}": _faulty(lab, Path(tmp) / "faulty", mutant)}
        folders.update({f"corpus {c}": corpus / c for c in PROBING_VARIANTS.get(lab_id, ())})
        session = _session()
        try:
            for name, folder in folders.items():
                times = {"without": [], "with": []}
                renders = 0
                for _ in range(repeat + 1):  # the first round warms the caches
                    for mode in ("without", "with"):
                        behaviour.with_behaviour = with_behaviour if mode == "with" else without
                        t0 = time.perf_counter()
                        r = session.grade(GradingRequest.of(lab, include_hidden=True, seed=11), folder)
                        times[mode].append(time.perf_counter() - t0)
                        if mode == "with":
                            renders = sum(c.metrics.get("probe_renders", 0) for c in r.checks)
                best = {m: min(t[1:]) for m, t in times.items()}
                out[name] = {"without_s": best["without"], "with_s": best["with"],
                             "ratio": best["with"] / best["without"], "probe_renders": renders,
                             "failed_checks": sum(not c.passed for c in r.checks)}
        finally:
            behaviour.with_behaviour = with_behaviour
            session.close()
    return out


def cold_in_process(lab_id: str, profile: bool, resolution="default") -> dict:
    """Run in a fresh interpreter (see main): imports, context, session, first grade, each timed."""
    t0 = time.perf_counter()
    import warnings

    import moderngl  # noqa: F401
    import numpy  # noqa: F401

    t_base = time.perf_counter() - t0
    t0 = time.perf_counter()
    import grader.grading.session  # noqa: F401
    from grader.io.labs import find_lab

    t_grader = time.perf_counter() - t0
    t_imports = t_base + t_grader
    warnings.simplefilter("ignore")
    timer = StepTimer().install()
    from grader.gl.context import create_context

    t1 = time.perf_counter()
    ctx = create_context()
    t_context = time.perf_counter() - t1
    lab = find_lab(lab_id)
    correct = correct_submission(lab_id, Path(tempfile.mkdtemp(prefix="glgrade-perf-")))
    with timer.measuring() as m:
        t2 = time.perf_counter()
        session = _session(ctx, resolution)
        t_session = time.perf_counter() - t2
        if profile:
            text = _profile(lambda: session.grade(GradingRequest.of(lab), correct))
        else:
            session.grade(GradingRequest.of(lab), correct)
    # With the geometry cache warm, grading imports neither trimesh nor scipy (io/array_cache.py).
    heavy = sorted({m.split(".")[0] for m in sys.modules} & {"trimesh", "scipy", "matplotlib", "colour", "rich"})
    out = {"imports_s": t_imports, "import_numpy_moderngl_s": t_base, "import_grader_s": t_grader,
           "heavy_modules_loaded": heavy,
           "context_s": t_context, "session_init_s": t_session, "first_grade": m}
    if profile:
        out["profile_cold"] = text
    return out


def _children_cpu() -> float:
    import resource

    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def _timed(cmd, **kw) -> tuple[float, float, subprocess.CompletedProcess]:
    """Wall seconds, CPU seconds (user + system of the process and its children) and the run."""
    c0, t0 = _children_cpu(), time.perf_counter()
    proc = subprocess.run(cmd, **kw)
    return time.perf_counter() - t0, _children_cpu() - c0, proc


def cold_cli(lab_id: str, repeat: int) -> dict:
    from floor import describe, floor_once, prepare

    walls, floors, cpus, floor_cpus = [], [], [], []
    prepared = prepare(lab_id, Path(tempfile.mkdtemp(prefix="glgrade-floor-")))
    correct = correct_submission(lab_id, Path(tempfile.mkdtemp(prefix="glgrade-perf-")))
    # A first run of each fills the caches a grading machine has warm (the page cache,
    # glgrade's geometry and scene cache); then they alternate, so both see the same load.
    floor_once(prepared)
    subprocess.run([str(GLGRADE), "check", lab_id, str(correct)], capture_output=True, text=True)
    for _ in range(repeat):
        wall, cpu = floor_once(prepared)
        floors.append(wall)
        floor_cpus.append(cpu)
        wall, cpu, proc = _timed([str(GLGRADE), "check", lab_id, str(correct)], capture_output=True, text=True)
        walls.append(wall)
        cpus.append(cpu)
        if proc.returncode not in (0, 1):
            raise RuntimeError(proc.stderr)
    t0 = time.perf_counter()
    subprocess.run([sys.executable, "-c", "import grader.cli"], check=True)
    t_import_cli = time.perf_counter() - t0
    t0 = time.perf_counter()
    subprocess.run([sys.executable, "-c", "pass"], check=True)
    t_python = time.perf_counter() - t0
    return {"runs_s": walls, "best_s": min(walls), "median_s": statistics.median(walls),
            "floor_runs_s": floors, "floor_best_s": min(floors), "floor_median_s": statistics.median(floors),
            "ratio_median": statistics.median(walls) / statistics.median(floors),
            "ratio_best": min(walls) / min(floors), "floor": describe(prepared),
            # CPU seconds move less with the machine's load than wall seconds do
            "cpu_median_s": statistics.median(cpus), "floor_cpu_median_s": statistics.median(floor_cpus),
            "cpu_ratio_median": statistics.median(cpus) / statistics.median(floor_cpus),
            "python_start_s": t_python, "import_cli_s": t_import_cli}


def watch_regrade(lab_id: str, repeat: int) -> dict:
    """``glgrade check --watch`` on a copy of the correct submission: seconds from a save to its report."""
    import re
    import threading

    correct = correct_submission(lab_id, Path(tempfile.mkdtemp(prefix="glgrade-perf-")))
    folder = Path(tempfile.mkdtemp(prefix="glgrade-watch-"))
    for f in Path(correct).iterdir():
        if f.is_file():
            (folder / f.name).write_bytes(f.read_bytes())
    frag = next(p for p in sorted(folder.iterdir()) if p.suffix == ".frag")
    text = frag.read_text()
    header = re.compile(rf"^{re.escape(lab_id)}\s+\S+ points\s+(PASS|FAIL)")
    proc = subprocess.Popen([str(GLGRADE), "check", lab_id, str(folder), "--watch", "--watch-runs", str(repeat + 1)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            env={**os.environ, "COLUMNS": "200"})
    waiting = threading.Semaphore(0)
    reports = threading.Semaphore(0)
    seen: list[tuple[float, str]] = []

    def read_err() -> None:
        for line in proc.stderr:
            if line.startswith("-- watching"):
                waiting.release()

    def read_out() -> None:
        for line in proc.stdout:
            m = header.match(line)
            if m:
                seen.append((time.perf_counter(), m.group(1)))
                reports.release()

    threading.Thread(target=read_err, daemon=True).start()
    threading.Thread(target=read_out, daemon=True).start()
    out = []
    try:
        if not reports.acquire(timeout=120):
            raise RuntimeError("no first report from --watch")
        for i in range(repeat):
            if not waiting.acquire(timeout=120):
                raise RuntimeError("--watch never waited")
            time.sleep(0.3)  # the watch is polling, as when a student saves
            t0 = time.perf_counter()
            frag.write_text(text + f"\n// edit {i}\n")
            if not reports.acquire(timeout=120):
                raise RuntimeError("no report after a save")
            out.append((seen[-1][0] - t0, seen[-1][1]))
        proc.wait(timeout=120)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    times = [t for t, _ in out]
    return {"runs_s": times, "median_s": statistics.median(times), "best_s": min(times),
            "all_passed": all(s == "PASS" for _, s in out)}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--lab", default="lighting-terms")
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--mutant", default="half-vector-not-normalized")
    ap.add_argument("--profile", action="store_true", help="add cProfile listings")
    ap.add_argument("--out", type=Path, default=None, help="write the figures as JSON")
    ap.add_argument("--resolution", default="default",
                    help="grading width for the in-process runs: an integer, 'none' (each scene's own size) "
                         "or 'default' (grading.DEFAULT_RESOLUTION; `glgrade check` always uses that)")
    ap.add_argument("--cold-child", action="store_true", help=argparse.SUPPRESS)
    args = ap.parse_args(argv)
    # Measure what a grading worker does: its environment (Mesa settings) for the in-process
    # runs, and for the floor too, so that the floor is not handicapped against the worker.
    from grader.isolation.sandbox import WORKER_ENV

    for name, value in WORKER_ENV.items():
        os.environ.setdefault(name, value)
    res = {"default": "default", "none": None}.get(args.resolution.lower()) if not args.resolution.isdigit() \
        else int(args.resolution)
    if args.cold_child:
        print(json.dumps(cold_in_process(args.lab, args.profile, res)))
        return 0
    report = {"lab": args.lab, "cpus": os.cpu_count()}
    report["cold_cli"] = cold_cli(args.lab, args.repeat)
    report["watch"] = watch_regrade(args.lab, args.repeat)
    # The in-process cold run in the worker's Mesa settings (shader cache off), so that it reads
    # the disk cache entries the workers of the cold checks wrote, as a worker does.
    child = subprocess.run([sys.executable, __file__, "--cold-child", "--lab", args.lab, "--resolution",
                            args.resolution]
                           + (["--profile"] if args.profile else []), capture_output=True, text=True, check=True,
                           env={**os.environ, **SHADER_CACHE_OFF})
    report["cold_in_process"] = json.loads(child.stdout)
    report["warm"] = warm(args.lab, args.repeat, args.mutant, args.profile, res)
    report["probing"] = probing_cost(args.lab, args.repeat, args.mutant)
    from grader.grading.session import DEFAULT_RESOLUTION

    report["default_resolution"] = DEFAULT_RESOLUTION
    w, c = report["warm"], report["cold_cli"]
    lines = [
        f"lab {args.lab}: {w['checks']} checks (hidden included in warm runs), {os.cpu_count()} CPUs, "
        f"in-process resolution {args.resolution} (DEFAULT_RESOLUTION = {report['default_resolution']})",
        f"cold `glgrade check`: best {c['best_s']:.2f} s, median {c['median_s']:.2f} s "
        f"(python start {c['python_start_s']:.2f} s, import grader.cli {c['import_cli_s']:.2f} s)",
        f"{c['floor']} (benchmarks/floor.py), same run: best {c['floor_best_s']:.2f} s, median "
        f"{c['floor_median_s']:.2f} s",
        f"cold / floor: {c['ratio_median']:.2f}x (medians), {c['ratio_best']:.2f}x (bests); CPU seconds "
        f"{c['cpu_median_s']:.2f} / {c['floor_cpu_median_s']:.2f} = {c['cpu_ratio_median']:.2f}x (medians)",
        f"check --watch, save to report: median {report['watch']['median_s']:.3f} s, best "
        f"{report['watch']['best_s']:.3f} s ({'all passed' if report['watch']['all_passed'] else 'NOT all passed'})",
    ]
    ci = report["cold_in_process"]
    lines.append(f"cold in-process: imports {ci['imports_s']:.2f} s (numpy+moderngl "
                 f"{ci['import_numpy_moderngl_s']:.2f}, glgrade {ci['import_grader_s']:.2f}; loaded of trimesh, scipy, "
                 f"matplotlib, colour, rich: {', '.join(ci['heavy_modules_loaded']) or 'none'}), "
                 f"context {ci['context_s']:.2f} s, "
                 f"session {ci['session_init_s']:.2f} s, first grade {ci['first_grade']['total']:.2f} s "
                 f"(compile {ci['first_grade']['compile']:.2f}, draw {ci['first_grade']['draw']:.2f}, "
                 f"readback {ci['first_grade']['readback']:.2f}, overhead {ci['first_grade']['overhead']:.2f} "
                 f"= {ci['first_grade']['overhead_fraction']:.0%})")
    for kind in ("correct", "faulty"):
        b = w[kind]["best"]
        lines.append(f"warm {kind}: median {w[kind]['median_s']:.3f} s, best {b['total']:.3f} s "
                     f"(compile {b['compile']:.3f}, draw {b['draw']:.3f}, readback {b['readback']:.3f}, "
                     f"overhead {b['overhead']:.3f} = {b['overhead_fraction']:.0%}; failed checks "
                     f"{b['failed_checks']})")
    for name, p in report["probing"].items():
        lines.append(f"failing lab check, {name}: {p['without_s']:.3f} s without probing, {p['with_s']:.3f} s with "
                     f"= {p['ratio']:.2f}x (budget 3x; {p['probe_renders']} probe renders over "
                     f"{p['failed_checks']} failing checks)")
    print("\n".join(lines))
    if args.profile:
        for key in ("profile_warm_correct", "profile_warm_faulty"):
            print(f"\n===== {key}\n{w[key]}")
        print(f"\n===== profile_cold\n{ci['profile_cold']}")
    if args.out:
        args.out.write_text(json.dumps(report, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
