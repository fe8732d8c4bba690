"""``glgrade batch`` (grade a class into a folder) and ``glgrade export`` (re-export that folder)."""
from __future__ import annotations

import sys
from pathlib import Path

import click

from ..model.lab import BATCH_REPAIR_BUDGET_S
from ..model.request import DEFAULT_TIMEOUT_S
from . import options
from .options import grading_options


@click.command("batch")
@click.argument("lab")
@click.argument("submissions", type=click.Path(exists=True, file_okay=False, path_type=Path))
@click.option("--out", "out_dir", type=click.Path(file_okay=False, path_type=Path), required=True,
              help="folder for the database, the exports and the unpacked submissions")
@click.option("--jobs", "-j", type=click.IntRange(min=1), default=None,
              help="submissions graded at the same time, one warm worker each (default: the usable CPUs, "
                   "what measured best; with --scheduler: the cluster's workers decide)")
@grading_options(
    options.timeout(DEFAULT_TIMEOUT_S, "wall-clock limit per submission, seconds"),
    options.memory("address-space limit per worker process, MB (0: none)"),
    options.hidden(True, "grade the hidden checks too"),
    options.seed("seed of the hidden checks' variations (default: the one this folder used, else a random one)"),
    options.images(),
    options.repair_budget(BATCH_REPAIR_BUDGET_S, "seconds per submission spent looking for the edit of the student's "
                          "code that makes a failing check pass (0: none, as for a lab whose [feedback] repairs is "
                          "\"off\")"),
    options.interface("the interface profile the class writes to (default: the lab's)"),
    show_edits=True)
@click.option("--regrade", is_flag=True, help="grade everyone again (new attempts; old ones are kept)")
@click.option("--only", "only", metavar="STUDENT", default=None, help="grade this student again, nobody else")
@click.option("--progress/--no-progress", default=None, help="progress bar (default: when the output is a terminal)")
@click.option("--executor", type=click.Choice(["process", "dask"]), default="process", show_default=True,
              help="where the workers run: processes on this machine, or a Dask cluster (pip install 'glgrade[cluster]')")
@click.option("--scheduler", metavar="ADDRESS", default=None,
              help="with --executor dask: a running cluster's scheduler (tcp://host:8786); "
                   "without it, a local cluster of --jobs workers")
def batch_command(lab, submissions, out_dir, jobs, regrade, only, progress, executor, scheduler, options) -> None:
    """Grade every submission in SUBMISSIONS (folders or zip files, one per student) against LAB.

    Results go into OUT/results.sqlite as each submission finishes; running the
    same command again resumes (finished, unchanged submissions are kept).
    A student's id is fixed by the upload's name: a renamed upload is a new
    submission. One batch per OUT at a time: the lock holds on one machine, and
    on a network file system only where the mount's locking works.
    Exit code 0 when every submission has a result, 1 when the grader itself
    failed on some or the lab did (grader-failed, lab-error: graded again by
    the next run, a lab error once the lab has changed), 2 on bad usage.
    """
    from rich.console import Console

    from ..classroom.batch import run_batch
    from ..classroom.unpack import discover
    from ..model.errors import GraderError
    from ..report.batch_console import BatchConsole, print_summary
    from ..isolation.executor import default_jobs
    from .cache import untrusted_cache_note

    untrusted_cache_note(submissions, out_dir)  # their files are the students' (run_batch excludes them too)

    from ..report.class_report import require_plotting

    require_plotting()  # said before a class is graded, not after
    if only is None and not discover(submissions, skip=[out_dir.resolve()]):
        raise GraderError(f"{submissions}: no submissions in it (one folder or .zip file per student); "
                          "nothing was graded")
    from ..io.labs import resolve_request

    request = resolve_request(lab, options)
    console = Console(highlight=False)
    if scheduler and executor != "dask":
        raise click.UsageError("--scheduler needs --executor dask")
    pool = None
    jobs = jobs or default_jobs()
    if executor == "dask":
        from ..isolation.dask_executor import DaskExecutor

        pool = DaskExecutor(jobs=jobs, scheduler=scheduler, limits=request.limits)
    reporter = BatchConsole(console, bar=console.is_terminal if progress is None else progress)
    summary = run_batch(request, submissions, out_dir, jobs=jobs, regrade=regrade, only=only, progress=reporter,
                        executor=pool)
    print_summary(summary, console)
    sys.exit(1 if summary.failed or summary.lab_errors else 0)


@click.command("export")
@click.argument("out_dir", metavar="DIR", type=click.Path(exists=True, file_okay=False, path_type=Path))
@click.option("--lab", "lab_id", default=None, help="the lab to export (needed when DIR holds several)")
@click.option("--no-feedback", is_flag=True, help="only grades.csv and the class report")
def export_command(out_dir, lab_id, no_feedback) -> None:
    """Write DIR's grades.csv, feedback/ and class-report.html again from its database (no grading)."""
    from ..classroom.batch import export_batch
    from ..report.class_report import require_plotting

    require_plotting()
    paths = export_batch(out_dir, lab_id, feedback=not no_feedback)
    for name, path in paths.items():
        click.echo(f"{name}: {path}")
