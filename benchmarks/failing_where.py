"""Where a failing class's whole ``glgrade batch`` spends its CPU (issue 25), in CPU seconds.

    .venv/bin/python benchmarks/failing_where.py whole [--rounds 3] [--jobs 2] [--no-images]
    .venv/bin/python benchmarks/failing_where.py parent [--jobs 2] [--top 40]
    .venv/bin/python benchmarks/failing_where.py worker [--top 40] [--no-images]

The class is class_command.py's ``failing`` row (32 submissions of lighting-terms, 29 failing),
graded without the repair search (``--repair-budget 0``), glgrade's disk cache warm (a first
untimed batch fills it).  Every figure is CPU time, not wall time: on a shared machine wall
figures follow the other processes, CPU time much less.

- ``whole``: the command as a subprocess; the CPU of it and all its workers
  (``resource.getrusage(RUSAGE_CHILDREN)`` before and after), per round;
- ``parent``: the command in this process under cProfile: the coordinator's own CPU
  (``RUSAGE_SELF``: unpacking, storing, the exports, the plotting thread) apart from its workers'
  (``RUSAGE_CHILDREN``), and the coordinator's profile;
- ``worker``: one worker process, started as the batch starts it (isolated, the worker's
  environment) but under cProfile, given the class's 32 job messages: where a worker's CPU
  goes, its start and imports included (``time.process_time`` inside it).
"""
from __future__ import annotations

import argparse
import os
import re
import resource
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from class_command import GLGRADE, LAB, ROOT, make_class  # noqa: E402


def _children() -> float:
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def _self() -> float:
    r = resource.getrusage(resource.RUSAGE_SELF)
    return r.ru_utime + r.ru_stime


def _args(subs: Path, out: Path, jobs: int, images: bool) -> list[str]:
    return ["batch", LAB, str(subs), "--out", str(out), "--jobs", str(jobs), "--no-progress",
            "--repair-budget", "0", *([] if images else ["--no-images"])]


def _warm(scratch: Path, env: dict) -> None:
    subs = make_class("failing", scratch / "warm-subs", "warm", scratch)
    subprocess.run([str(GLGRADE), *_args(subs, scratch / "warm-out", 2, True)], capture_output=True, env=env)


# The command as the console script runs it, with the coordinator's own CPU (RUSAGE_SELF: its
# threads included) and its workers' (RUSAGE_CHILDREN: every worker is reaped before the exports)
# said on stderr at exit.
_TIMED = ("import atexit, resource, sys\n"
          "def said():\n"
          "    s, c = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(resource.RUSAGE_CHILDREN)\n"
          "    sys.stderr.write('\\nCPU coordinator %.3f workers %.3f\\n' % (s.ru_utime + s.ru_stime, c.ru_utime + c.ru_stime))\n"
          "atexit.register(said)\n"
          "sys.path.insert(0, sys.argv.pop(1)); sys.argv[0] = 'glgrade'\n"
          "from grader.launcher import main; main()\n")


def _command(tree: Path | None) -> list[str]:
    """glgrade of this checkout, or of ``tree`` (another commit's files) with this checkout's .venv."""
    return [str(ROOT / ".venv" / "bin" / "python"), "-c", _TIMED, str(tree or ROOT)]


def _split(stderr: str) -> tuple[float, float]:
    m = re.search(r"CPU coordinator ([0-9.]+) workers ([0-9.]+)", stderr)
    return (float(m.group(1)), float(m.group(2))) if m else (float("nan"), float("nan"))


def whole(args, scratch: Path, env: dict) -> None:
    trees = [None] + [Path(t).resolve() for t in args.tree]
    totals: dict = {}
    for k in range(args.rounds):
        for tree in (trees if k % 2 == 0 else trees[::-1]):  # interleaved, the order alternating
            for images in ([True, False] if args.both else [not args.no_images]):
                subs = make_class("failing", scratch / f"subs-{k}-{images}", f"{k}-{images}", scratch)
                c0, t0 = _children(), time.perf_counter()
                proc = subprocess.run(["nice", *_command(tree), *_args(subs, scratch / f"out-{k}-{images}-{id(tree)}",
                                                                       args.jobs, images)],
                                      capture_output=True, text=True, env=env)
                cpu, wall = _children() - c0, time.perf_counter() - t0
                if proc.returncode not in (0, 1):
                    raise SystemExit(proc.stdout[-2000:] + proc.stderr[-2000:])
                name = "this checkout" if tree is None else str(tree)
                coordinator, workers = _split(proc.stderr)
                totals.setdefault((name, images), []).append((cpu, coordinator, workers))
                print(f"round {k} {name}: images={images!s:5} jobs={args.jobs}: CPU {cpu:6.2f} s ({cpu / 32 * 1000:5.0f} ms "
                      f"per student; coordinator {coordinator:5.2f} s, workers {workers:5.2f} s), wall {wall:5.2f} s, "
                      f"load {os.getloadavg()[0]:.1f}", flush=True)
                shutil.rmtree(subs)
    import statistics

    for (name, images), runs in totals.items():
        cpus, coords, works = zip(*runs)
        print(f"{name:40} images={images!s:5}: CPU median {statistics.median(cpus):.2f} s (coordinator "
              f"{statistics.median(coords):.2f}, workers {statistics.median(works):.2f}), best {min(cpus):.2f} s "
              f"of {len(cpus)}")


def parent(args, scratch: Path, env: dict) -> None:
    import cProfile
    import pstats

    subs = make_class("failing", scratch / "subs", "p", scratch)
    from grader.cli import main as cli

    s0, c0 = _self(), _children()
    prof = cProfile.Profile()
    prof.enable()
    try:
        cli(_args(subs, scratch / "out", args.jobs, not args.no_images), standalone_mode=False)
    except SystemExit:
        pass
    prof.disable()
    print(f"coordinator CPU (RUSAGE_SELF, its threads included) {_self() - s0:.2f} s; "
          f"workers' CPU (RUSAGE_CHILDREN) {_children() - c0:.2f} s; load {os.getloadavg()[0]:.1f}")
    if args.save:
        prof.dump_stats(args.save)
    pstats.Stats(prof).sort_stats(args.sort).print_stats(args.top)


WORKER_PROFILED = ("import sys; sys.path.insert(0, sys.argv.pop(1)); out = sys.argv.pop(1); "
                   "import time, cProfile; t0 = time.process_time(); p = cProfile.Profile(); p.enable(); "
                   "from grader.isolation.worker import main; main(); p.disable(); p.dump_stats(out); "
                   "sys.stderr.write('worker process_time %.3f s\\n' % (time.process_time() - t0))")


def worker(args, scratch: Path, env: dict) -> None:
    import json
    import pstats
    from dataclasses import replace

    from grader.io.labs import resolve_request
    from grader.isolation.executor import Job
    from grader.isolation.spawn import PACKAGE_PARENT, worker_environment
    from grader.model.request import GradingOptions

    subs = make_class("failing", scratch / "subs", "w", scratch)
    request = resolve_request(LAB, GradingOptions(include_hidden=True, repair_budget=0.0, images=not args.no_images,
                                                   passed_images=False))  # the batch's defaults
    request = replace(request, seed=1, show_edits=True)
    lines = []
    for folder in sorted(subs.iterdir()):
        artifacts = scratch / "artifacts" / folder.name
        r = replace(request, artifacts=artifacts if request.images else None)
        lines.append(json.dumps(Job(folder.name, folder, r).message()))
    private = scratch / "private"
    for sub in ("cwd", "cache", "tmp"):
        (private / sub).mkdir(parents=True, exist_ok=True)
    out = scratch / "worker.prof"
    c0 = _children()
    proc = subprocess.run(["nice", sys.executable, "-I", "-u", *(["-X", "importtime"] if args.importtime else []),
                           "-c", WORKER_PROFILED, str(PACKAGE_PARENT), str(out)],
                          input="\n".join(lines) + "\n", capture_output=True, text=True, cwd=private / "cwd",
                          env=worker_environment(env, private))
    if args.importtime:  # the imports of more than 5 ms, as a worker pays them (under the profiler)
        rows = [line.split("|") for line in proc.stderr.splitlines() if line.startswith("import time:")]
        rows = [(int(r[1]), r[2].rstrip()) for r in rows[1:] if r[1].strip().isdigit()]
        print("\n".join(f"{us / 1000:8.1f} ms {name}" for us, name in rows if us > 5000))
    print(proc.stderr[-300:])
    print(f"worker CPU (RUSAGE_CHILDREN) {_children() - c0:.2f} s for {len(lines)} jobs; load {os.getloadavg()[0]:.1f}")
    if args.save:
        shutil.copy(out, args.save)
    pstats.Stats(str(out)).sort_stats(args.sort).print_stats(args.top)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("mode", choices=["whole", "parent", "worker"])
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--no-images", action="store_true")
    ap.add_argument("--both", action="store_true", help="whole: each round with and without images")
    ap.add_argument("--tree", action="append", default=[], help="whole: also time this tree's glgrade "
                    "(e.g. `git archive` of an older commit unpacked), interleaved with this checkout's")
    ap.add_argument("--top", type=int, default=40)
    ap.add_argument("--sort", default="cumulative")
    ap.add_argument("--importtime", action="store_true", help="worker: python -X importtime, cumulative > 5 ms")
    ap.add_argument("--save", default=None, help="worker: keep the profile here")
    args = ap.parse_args(argv)
    scratch = Path(tempfile.mkdtemp(prefix="glgrade-where-"))
    env = {**os.environ, "GLGRADE_CACHE_DIR": str(scratch / "glgrade-cache")}
    os.environ["GLGRADE_CACHE_DIR"] = env["GLGRADE_CACHE_DIR"]
    sys.path.insert(0, str(ROOT))
    try:
        _warm(scratch, env)
        {"whole": whole, "parent": parent, "worker": worker}[args.mode](args, scratch, env)
    finally:
        shutil.rmtree(scratch, ignore_errors=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
