"""Batch throughput: submissions graded per second over a generated class, per executor and job count.

    .venv/bin/python benchmarks/batch_throughput.py [--students 32] [--lab lighting-terms]
        [--jobs 1 2] [--dask 1 2] [--lp-threads 1] [--all-images]

The class is half correct submissions (the references written out as a
student would) and half known mistakes (catalogue mutants of the lab, each
failing and diagnosed, which costs the mutant renders).  Every file ends in a
comment naming its student, as real submissions differ: no submission's
shaders are in Mesa's shader cache from another's, so every one is compiled
and JIT-compiled, as in a real class.

Every row grades its own class (the same submissions, each file with a
comment of that row's), from an empty output folder, with an empty glgrade
disk cache and an empty Mesa shader cache of its own: a teacher's first batch
on a fresh machine, starting the workers (one EGL context each) and computing
every scene's warm state.  ``--warm`` first grades another copy of the class
untimed with the same caches: a machine that has graded this lab before
(references, mistakes and scenes cached; the students' shaders still new).  Rows: the process pool with each ``--jobs``; with ``--lp-threads
N ...`` the same with ``LP_NUM_THREADS=N`` in the workers (llvmpipe's raster
threads, by default one per CPU in every worker); and a Dask
LocalCluster of each ``--dask`` size (``--executor dask``).  Columns:
``grading`` is the grading only, ``total`` the whole command (unpacking and
the exports: feedback pages and the class report).  Hidden checks on, pictures
of failed checks (the batch's defaults).  ``--floor`` adds the floor of the
grading rate, measured on the same kind of class: each submission's programs
compiled and drawn once per check with their readbacks, split over as many
processes as each ``--jobs`` (started and given their scenes before the clock
starts), in the workers' environment, and nothing else; the grading rate is
printed as a fraction of it.  Not a test: it prints a table.
"""
from __future__ import annotations

import argparse
import os
import platform
import sys
import tempfile
import time
from pathlib import Path
from typing import Optional

from rich.console import Console
from rich.table import Table

from grader.classroom.batch import run_batch
from grader.diagnose.submission import write_reference_submission
from grader.io.labs import find_lab
from grader.model.request import GradingRequest, WorkerLimits


def make_class(lab, folder: Path, n: int, salt: Optional[str] = "") -> Path:
    """``salt`` None: the files as written (every correct student the same shader, as in the
    benchmark before issue 14); else each file ends in a comment of its own."""
    mutants = list(lab.mutants)
    for i in range(n):
        mutant = mutants[(i // 2) % len(mutants)] if i % 2 and mutants else None
        student = folder / f"s{i:03d}-{mutant or 'correct'}"
        write_reference_submission(lab, student, mutant)
        for f in student.iterdir() if salt is not None else ():  # each student's own file, as in a real class
            f.write_text(f.read_text() + f"\n// {student.name} {salt}\n")
    return folder


FLOOR_SCRIPT = r"""
import sys, time
from pathlib import Path
from grader.gl.context import create_context
from grader.gl.program import build_program
from grader.gl.render import SceneRenderer
from grader.grading.session import GradingSession
from grader.io.labs import load_lab
from grader.io.shaders import student_sources

lab = load_lab(sys.argv[1])
ctx = create_context()
session = GradingSession(ctx)  # only for its rule of a check's scene: resolution, variation (seed 1)
renderers = {}
for check in lab.checks:  # the scenes' GL objects, made before timing starts (a warm worker has them)
    if (check.scene, check.vary) not in renderers:
        renderers[check.scene, check.vary] = SceneRenderer(ctx, session.load_scene(check.scene, check.vary, 1))
sys.stdout.write("ready\n"); sys.stdout.flush(); sys.stdin.readline()
t0 = time.perf_counter()
for folder in sys.argv[2:]:
    programs = {}
    for spec in lab.programs:
        vs, fs = student_sources(Path(folder), spec.vertex, spec.fragment)
        try:
            programs[spec.name] = build_program(ctx, vs, fs, program=spec.name)
        except Exception:
            pass
    for check in lab.checks:
        if check.program in programs:
            renderers[check.scene, check.vary].render(programs[check.program])
    for p in programs.values():
        p.release()
print(time.perf_counter() - t0)
"""


def render_floor(lab, classroom: Path, jobs: int, env: dict) -> float:
    """Seconds the class's renders take, split over ``jobs`` processes started beforehand: each
    submission's programs compiled and drawn once per check (hidden ones too) with their
    readbacks, at the grading resolution, in the workers' environment (shader cache off,
    llvmpipe as they set it), and nothing else: what a batch cannot do without."""
    import subprocess

    from grader.isolation.spawn import worker_environment

    folders = sorted(str(p) for p in classroom.iterdir() if p.is_dir())
    private = Path(tempfile.mkdtemp(prefix="glgrade-floor-"))
    (private / "cache").mkdir()
    (private / "tmp").mkdir()
    environment = worker_environment({**os.environ, **env}, private)
    procs = [subprocess.Popen([sys.executable, "-c", FLOOR_SCRIPT, str(lab.root), *folders[k::jobs]],
                              stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True, env=environment)
             for k in range(jobs)]
    for p in procs:
        assert p.stdout.readline().strip() == "ready"
    t0 = time.monotonic()
    for p in procs:
        p.stdin.write("go\n")
        p.stdin.flush()
    for p in procs:
        p.stdout.read()
        p.wait()
    return time.monotonic() - t0


def run(lab, folder: Path, n: int, *, executor=None, jobs: int, env: dict, timeout: float, all_images: bool,
        warm: bool, same_sources: bool):
    caches = {"GLGRADE_CACHE_DIR": str(folder / "glgrade-cache"), "MESA_SHADER_CACHE_DIR": str(folder / "mesa-cache")}
    env = {**caches, **env}
    saved = {k: os.environ.get(k) for k in env}
    os.environ.update(env)  # the workers inherit this process's environment
    try:
        def once(name: str):
            subs = make_class(lab, folder / f"subs-{name}", n, salt=None if same_sources else f"{folder.name}-{name}")
            return run_batch(GradingRequest.of(lab, seed=1, passed_images=all_images, include_hidden=True, images=True, limits=WorkerLimits(timeout=timeout)),
                             subs, folder / f"out-{name}", jobs=jobs, executor=executor)  # no progress reporter

        if warm:
            once("warm-up")
        t0 = time.monotonic()
        summary = once("measured")
        return summary, time.monotonic() - t0
    finally:
        for k, v in saved.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--students", type=int, default=32)
    ap.add_argument("--lab", default="lighting-terms")
    ap.add_argument("--jobs", type=int, nargs="*", default=[1, 2])
    ap.add_argument("--dask", type=int, nargs="*", default=[1, 2], help="LocalCluster sizes (none: no Dask rows)")
    ap.add_argument("--lp-threads", type=int, nargs="*", default=[],
                    help="also run the largest --jobs with LP_NUM_THREADS set to each of these "
                         "(by default llvmpipe starts one per CPU in every worker)")
    ap.add_argument("--all-images", action="store_true", help="pictures of passed checks too")
    ap.add_argument("--timeout", type=float, default=120.0)
    ap.add_argument("--warm", action="store_true", help="caches warm from an untimed batch first (see above)")
    ap.add_argument("--same-sources", action="store_true",
                    help="correct students' files identical (the benchmark before issue 14: shader-cache hits)")
    ap.add_argument("--floor", action="store_true",
                    help="also time the renders alone (compile and one draw per check of every submission, "
                         "in as many processes as each --jobs): the floor of the grading rate")
    ap.add_argument("--rounds", type=int, default=1,
                    help="run every row this many times, rows interleaved, and keep each row's best "
                         "(a shared machine's load moves between rows)")
    args = ap.parse_args(argv)

    lab = find_lab(args.lab)
    console = Console(width=max(Console().width, 130))
    configs = [(f"process, {j} job{'s' if j > 1 else ''}", None, j, {}) for j in args.jobs]
    for lp in args.lp_threads if args.jobs else ():
        j = max(args.jobs)
        configs.append((f"process, {j} jobs, LP_NUM_THREADS={lp}", None, j, {"LP_NUM_THREADS": str(lp)}))
    if args.dask:
        from grader.isolation.dask_executor import DaskExecutor

        for n in args.dask:
            configs.append((f"dask LocalCluster, {n} worker{'s' if n > 1 else ''}",
                            DaskExecutor(jobs=n, limits=WorkerLimits(timeout=args.timeout)), n, {}))
    best: dict[int, tuple] = {}
    with tempfile.TemporaryDirectory(prefix="glgrade-bench-") as tmp:
        for r in range(max(1, args.rounds)):
            for i, (name, executor, jobs, env) in enumerate(configs):
                folder = Path(tmp) / f"round{r}-row{i}"
                folder.mkdir()
                summary, total = run(lab, folder, args.students, executor=executor, jobs=jobs, env=env,
                                     timeout=args.timeout, all_images=args.all_images, warm=args.warm,
                                     same_sources=args.same_sources)
                verdicts = sum(summary.verdicts.values())
                row = (name, summary.graded, summary.grading_s, summary.rate, total, summary.graded / total, verdicts)
                if i not in best or row[3] > best[i][3]:
                    best[i] = row
    rows = [best[i] for i in sorted(best)]
    floors: dict[int, float] = {}  # jobs -> best renders-only rate
    if args.floor:
        with tempfile.TemporaryDirectory(prefix="glgrade-floor-") as tmp:
            for r in range(max(1, args.rounds)):
                for j in args.jobs:
                    classroom = make_class(lab, Path(tmp) / f"round{r}-jobs{j}", args.students,
                                           salt=None if args.same_sources else f"floor-{r}-{j}")
                    rate = args.students / render_floor(lab, classroom, j, {})
                    floors[j] = max(rate, floors.get(j, 0.0))

    table = Table(title=f"glgrade batch throughput: {lab.id}, {args.students} submissions, "
                        f"{'caches warm' if args.warm else 'cold caches'}, "
                        f"{'correct students identical' if args.same_sources else 'every file its own'}, "
                        f"best of {max(1, args.rounds)} "
                        f"({os.cpu_count()} CPUs, {platform.processor() or platform.machine()}, "
                        f"load average {os.getloadavg()[0]:.1f} at the end)")
    for col in ("executor", "graded", "grading s", "submissions/s (grading)", "total s", "submissions/s (total)",
                "verdicts"):
        table.add_column(col, justify="left" if col == "executor" else "right")
    for name, graded, grading_s, rate, total, total_rate, verdicts in rows:
        table.add_row(name, str(graded), f"{grading_s:.1f}", f"{rate:.2f}", f"{total:.1f}", f"{total_rate:.2f}",
                      str(verdicts))
    console.print(table)
    base = rows[0]
    for row in rows[1:]:
        console.print(f"{row[0]} vs {base[0]}: {row[3] / base[3]:.2f}x (grading)")
    for j, rate in sorted(floors.items()):
        graded = next((row for row, (_, executor, jobs, env) in zip(rows, configs)
                       if executor is None and jobs == j and not env), None)
        versus = f"; process, {j} job{'s' if j > 1 else ''}: {graded[3] / rate:.2f} of it" if graded else ""
        console.print(f"floor, {j} process{'es' if j > 1 else ''} (each submission's programs compiled and drawn "
                      f"once per check with readbacks, nothing else): {rate:.2f}/s{versus}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
