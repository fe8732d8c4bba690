"""Speed as a teacher and a student meet it (issue 25): whole commands, timed end to end, beside the floor.

    .venv/bin/python benchmarks/class_command.py [--rounds 1] [--repeat 5] [--skip-repair] [--only ROW,...] [--each]

Rows (every one a ``glgrade batch`` subprocess, from its start to its exit: unpacking,
grading, storing, the feedback pages and the class report included):

- ``failing``: a class of 32 of lighting-terms, every file its own (each ends in a comment of
  its student's, so no two programs are the same), 29 of 32 failing something: real slips,
  the lab's cases of the fault-localisation corpus (tests/submissions/repairs/, default
  interface, each failing the visible checks its fault.toml says), and 3 correct ones (the
  corpus's two correct bases of the lab and the reference written out as a student would).
  Hidden checks on, default images; 2 jobs and 1 job; with the repair search (the batch's
  default budget) and without it (``--repair-budget 0``);
- ``passing``: 24 correct submissions (the three correct ones above, each file its own), 2
  jobs and 1 job.

Every row grades a fresh copy of its class (new comments) into an empty output folder,
with glgrade's disk cache warm (a first untimed batch fills it: a machine that has graded
the lab before).  Beside each rate, the floor's rate measured in the same run: as many
fresh floor processes (benchmarks/floor.py) at once as the row has jobs, floors per second.
Then the cold ``glgrade check`` of a passing and of a failing submission (with and without
the repair search), interleaved with the floor, medians of ``--repeat``.  The load average
is printed before and after: figures from a loaded machine are said to be.
"""
from __future__ import annotations

import argparse
import os
import re
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
import tomllib
from pathlib import Path

from floor import floor_environment, floor_once, prepare

ROOT = Path(__file__).resolve().parents[1]
GLGRADE = ROOT / ".venv" / "bin" / "glgrade"
LAB = "lighting-terms"
CORPUS = ROOT / "tests" / "submissions" / "repairs"
FAILING_CHECK_CASE = "a-lt-specular-phong-reflect"  # the README's example


def failing_cases() -> list[Path]:
    """The lab's corpus cases graded through the lab's own interface, in name order."""
    cases = []
    for case in sorted(CORPUS.iterdir()):
        meta = case / "fault.toml"
        if meta.is_file():
            data = tomllib.loads(meta.read_text())
            if data.get("lab") == LAB and "interface" not in data:
                cases.append(case)
    return cases


def correct_folders(scratch: Path) -> list[Path]:
    sys.path.insert(0, str(ROOT))
    from tests.batch.classgen import reference_files, write_folder

    ref = write_folder(scratch / "reference-as-student", reference_files())
    return [CORPUS / "bases" / "a-lighting", CORPUS / "bases" / "b-lighting", ref]


def _copy(source: Path, target: Path, salt: str) -> None:
    target.mkdir(parents=True)
    for f in sorted(source.iterdir()):
        if f.suffix in (".vert", ".frag", ".glsl"):  # the shaders only (fault.toml is the corpus's, not the student's)
            (target / f.name).write_text(f.read_text() + f"\n// {target.name} {salt}\n")


def make_class(kind: str, folder: Path, salt: str, scratch: Path) -> Path:
    correct = correct_folders(scratch)
    if kind == "failing":
        cases = failing_cases()
        if len(cases) < 29:
            raise SystemExit(f"the corpus has only {len(cases)} failing cases of {LAB}; 29 are needed")
        members = [(c.name, c) for c in cases[:29]] + [(f"correct-{i}", c) for i, c in enumerate(correct)]
    else:
        members = [(f"correct-{i:02d}", correct[i % len(correct)]) for i in range(24)]
    for name, source in members:
        _copy(source, folder / name, salt)
    return folder


def _children_cpu() -> float:
    import resource

    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def batch(subs: Path, out: Path, jobs: int, extra: list[str], env: dict) -> tuple[float, float]:
    """The whole command's wall seconds, and the grading part of it the command itself reports."""
    t0 = time.perf_counter()
    proc = subprocess.run([str(GLGRADE), "batch", LAB, str(subs), "--out", str(out), "--jobs", str(jobs),
                           "--no-progress", *extra], capture_output=True, text=True, env=env)
    wall = time.perf_counter() - t0
    if proc.returncode not in (0, 1):
        raise RuntimeError(proc.stdout[-2000:] + proc.stderr[-2000:])
    grading = re.search(r"grading time\D*([0-9.]+) s", proc.stdout)
    return wall, float(grading.group(1)) if grading else float("nan")


def floors_at_once(prepared: Path, n: int) -> float:
    """Wall seconds of ``n`` fresh floor processes started together."""
    env = floor_environment()
    t0 = time.perf_counter()
    procs = [subprocess.Popen([sys.executable, "-I", "-c", __import__("floor").CHILD, str(prepared)], env=env)
             for _ in range(n)]
    for p in procs:
        if p.wait() != 0:
            raise RuntimeError("a floor process failed")
    return time.perf_counter() - t0


ROWS = {
    "failing-2-repair": ("failing", 2, []),
    "failing-2-norepair": ("failing", 2, ["--repair-budget", "0"]),
    "failing-1-repair": ("failing", 1, []),
    "failing-1-norepair": ("failing", 1, ["--repair-budget", "0"]),
    "failing-2-noimages-nohidden": ("failing", 2, ["--no-images", "--no-hidden", "--repair-budget", "0"]),
    "passing-2": ("passing", 2, []),
    "passing-1": ("passing", 1, []),
}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--rounds", type=int, default=1, help="batch rows, each this many times (medians)")
    ap.add_argument("--repeat", type=int, default=5, help="cold checks of each kind (medians)")
    ap.add_argument("--only", default=None, help="rows to run, comma-separated (default: all): " + ", ".join(ROWS))
    ap.add_argument("--skip-repair", action="store_true", help="leave out the rows with the repair search")
    ap.add_argument("--no-checks", action="store_true", help="leave out the cold checks")
    ap.add_argument("--no-batches", action="store_true", help="leave out the batch rows")
    ap.add_argument("--each", action="store_true", help="print every round of a batch row, not only the median")
    args = ap.parse_args(argv)
    scratch = Path(tempfile.mkdtemp(prefix="glgrade-class-"))
    env = {**os.environ, "GLGRADE_CACHE_DIR": str(scratch / "glgrade-cache")}
    os.environ["GLGRADE_CACHE_DIR"] = env["GLGRADE_CACHE_DIR"]
    print(f"load before: {os.getloadavg()}; {os.cpu_count()} CPUs")
    prepared = prepare(LAB, scratch / "floor")
    rows = [r for r in (args.only.split(",") if args.only else ROWS) if not (args.skip_repair and "-repair" in r)]
    # A machine that has graded the lab before: glgrade's disk cache warm (scenes' state, mistakes).
    batch(make_class("failing", scratch / "warm-subs", "warm", scratch), scratch / "warm-out", 2,
          ["--repair-budget", "0"], env)
    floor_once(prepared)
    lines = []
    for row in ([] if args.no_batches else rows):
        kind, jobs, extra = ROWS[row]
        n = 32 if kind == "failing" else 24
        walls, gradings, floor_walls = [], [], []
        for k in range(args.rounds):
            subs = make_class(kind, scratch / f"subs-{row}-{k}", f"{row}-{k}", scratch)
            floor_walls.append(floors_at_once(prepared, jobs))
            wall, grading = batch(subs, scratch / f"out-{row}-{k}", jobs, extra, env)
            walls.append(wall)
            if args.each:
                print(f"  {row} round {k}: {wall:.2f} s (grading {grading:.2f} s)", flush=True)
            gradings.append(grading)
            shutil.rmtree(subs)
        wall, fwall = statistics.median(walls), statistics.median(floor_walls)
        line = (f"{row:28} {n} in {wall:6.2f} s = {n / wall:5.2f}/s (grading {statistics.median(gradings):5.2f} s)  floor {jobs / fwall:5.2f}/s "
                f"({jobs} at once in {fwall:.2f} s)   rate / floor rate {n / wall / (jobs / fwall):.2f}")
        print(line, flush=True)
        lines.append(line)
    if not args.no_checks:
        check_dir = scratch / "check"
        passing = check_dir / "passing"
        failing = check_dir / "failing"
        _copy(correct_folders(scratch)[0], passing, "cold")
        _copy(CORPUS / FAILING_CHECK_CASE, failing, "cold")
        kinds = {"passing": [str(passing)], "failing, repair search (default)": [str(failing)],
                 "failing, --repair-budget 0": [str(failing), "--repair-budget", "0"]}
        times = {k: [] for k in kinds}
        floors = []
        for cmd in kinds.values():  # once untimed: the page cache
            subprocess.run([str(GLGRADE), "check", LAB, *cmd], capture_output=True, env=env)
        for _ in range(args.repeat):
            floors.append(floor_once(prepared)[0])
            for k, cmd in kinds.items():
                t0 = time.perf_counter()
                proc = subprocess.run([str(GLGRADE), "check", LAB, *cmd], capture_output=True, text=True, env=env)
                times[k].append(time.perf_counter() - t0)
                if proc.returncode != (0 if k == "passing" else 1):
                    raise RuntimeError(f"{k}: exit {proc.returncode}\n{proc.stdout[-1500:]}{proc.stderr[-1500:]}")
        f = statistics.median(floors)
        print(f"floor (benchmarks/floor.py): median {f:.3f} s, best {min(floors):.3f} s")
        for k, ts in times.items():
            m = statistics.median(ts)
            print(f"cold check, {k:34} median {m:.3f} s, best {min(ts):.3f} s = {m / f:.2f}x the floor")
    print(f"load after: {os.getloadavg()}")
    shutil.rmtree(scratch, ignore_errors=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
