"""Batch throughput: submissions graded per second with 1 and 2 jobs over a generated class.

    .venv/bin/python benchmarks/batch_throughput.py [--students 16] [--lab lighting-terms] [--jobs 1 2]

The class is half correct submissions (the references written out as a
student would) and half known mistakes (catalogue mutants of the lab, each
failing and diagnosed, which costs the mutant renders).  Every run starts
from an empty output folder, so it includes starting the workers (one EGL
context each) and their cold caches, as a teacher's first run does; the
figures are for the grading only (``grading``) and for the whole command
with unpacking and exports (``total``).  Hidden checks and pictures are on,
the batch's defaults.  Not a test: it prints a table.
"""
from __future__ import annotations

import argparse
import os
import platform
import shutil
import sys
import tempfile
import time
from pathlib import Path

from rich.console import Console
from rich.table import Table

from grader.diagnose.submission import write_reference_submission
from grader.io.labs import find_lab
from grader.classroom.batch import run_batch


def make_class(lab, folder: Path, n: int) -> Path:
    mutants = list(lab.mutants)
    for i in range(n):
        mutant = mutants[(i // 2) % len(mutants)] if i % 2 and mutants else None
        write_reference_submission(lab, folder / f"s{i:03d}-{mutant or 'correct'}", mutant)
    return folder


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--students", type=int, default=16)
    ap.add_argument("--lab", default="lighting-terms")
    ap.add_argument("--jobs", type=int, nargs="+", default=[1, 2])
    ap.add_argument("--timeout", type=float, default=120.0)
    args = ap.parse_args(argv)

    lab = find_lab(args.lab)
    console = Console(width=max(Console().width, 120))
    rows = []
    with tempfile.TemporaryDirectory(prefix="glgrade-bench-") as tmp:
        subs = make_class(lab, Path(tmp) / "subs", args.students)
        for jobs in args.jobs:
            out = Path(tmp) / f"out-{jobs}"
            shutil.rmtree(out, ignore_errors=True)
            t0 = time.monotonic()
            summary = run_batch(lab, subs, out, jobs=jobs, timeout=args.timeout, seed=1)  # no progress reporter
            total = time.monotonic() - t0
            verdicts = sum(summary.verdicts.values())
            rows.append((jobs, summary.graded, summary.grading_s, summary.rate, total, summary.graded / total, verdicts))

    table = Table(title=f"glgrade batch throughput: {lab.id}, {args.students} submissions "
                        f"({os.cpu_count()} CPUs, {platform.processor() or platform.machine()})")
    for name in ("jobs", "graded", "grading s", "submissions/s (grading)", "total s", "submissions/s (total)",
                 "verdicts"):
        table.add_column(name, justify="right")
    for jobs, graded, grading_s, rate, total, total_rate, verdicts in rows:
        table.add_row(str(jobs), str(graded), f"{grading_s:.1f}", f"{rate:.2f}", f"{total:.1f}", f"{total_rate:.2f}",
                      str(verdicts))
    console.print(table)
    if len(rows) > 1:
        console.print(f"speed-up {rows[-1][0]} jobs vs {rows[0][0]}: {rows[-1][3] / rows[0][3]:.2f}x (grading)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
