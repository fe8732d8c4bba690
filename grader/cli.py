"""The glgrade command line: wiring only; every command calls a library function.

Exit codes: 0 all checks passed, 1 some failed, 2 could not grade (bad
usage, missing files, no EGL).
"""
from __future__ import annotations

import os
import sys
import tempfile
from pathlib import Path

import click

from . import __version__
from .commands.options import SECONDS, SEED, interface_option
from .model.errors import GraderError

EXIT_PASS, EXIT_FAIL, EXIT_ERROR = 0, 1, 2


def _fail(message: str) -> None:
    click.echo(f"glgrade: {message}", err=True)
    sys.exit(EXIT_ERROR)


class _Group(click.Group):
    """Turns the grader's own errors into exit code 2 with a one-line message."""

    def invoke(self, ctx):
        try:
            return super().invoke(ctx)
        except GraderError as exc:
            _fail(str(exc))

    def format_commands(self, ctx, formatter):
        """Each command's first sentence whole, wrapped to the terminal, not cut at 45 characters."""
        rows = [(name, cmd.get_short_help_str(limit=1000)) for name in self.list_commands(ctx)
                if (cmd := self.get_command(ctx, name)) is not None and not cmd.hidden]
        if rows:
            with formatter.section("Commands"):
                formatter.write_dl(rows)


@click.group(cls=_Group, context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(__version__, prog_name="glgrade")
@click.option("--course", type=click.Path(file_okay=False, path_type=Path), envvar="GLGRADE_ROOT",
              show_envvar=True, default=None,
              help="a course folder (glgrade init writes one): its labs, scenes and references come "
                   "before the built-in ones")
@click.option("--renderer", metavar="software|native", envvar="GLGRADE_RENDERER", show_envvar=True, default=None,
              help="the driver that renders: Mesa's software renderer (the default, what a course grades "
                   "on), or native: EGL's first device, a GPU's driver where there is one")
def main(course, renderer) -> None:
    """glgrade: headless autograder for GLSL lighting and colour labs."""
    _use_renderer(renderer)
    if course is not None:
        from .io.locations import COURSE_ENV, check_course_folder

        course = course.expanduser().resolve()
        try:
            check_course_folder(course)
        except GraderError as exc:
            _fail(str(exc))
        os.environ[COURSE_ENV] = str(course)  # grading child processes inherit it
    from .commands.cache import untrusted_cache_note

    untrusted_cache_note()


def _use_renderer(renderer) -> bool:
    """Make ``renderer`` the choice of this process and of every child it starts (refused when
    unknown); False when none was given."""
    if renderer is None:
        return False
    from .gl.context import RENDERER_ENV, renderer_choice

    try:
        os.environ[RENDERER_ENV] = renderer_choice(renderer)
    except GraderError as exc:
        _fail(str(exc))
    return True


@main.command("labs")
def labs_command() -> None:
    """List the labs (a course's first, then the built-in ones)."""
    from .io.labs import lab_origins, list_labs
    from .report.console import print_labs

    labs = list_labs()
    if not labs:
        _fail("no labs found (is the course folder right?)")
    print_labs(labs, origin=lab_origins())


@main.command("scenes")
@click.option("--set", "subdir", default=None, help="a scene set (subfolder of scenes/), e.g. extreme")
def scenes_command(subdir) -> None:
    """List the scenes and what each exercises."""
    from .io.scenes import list_scenes, load_scene
    from .report.console import print_scenes

    paths = list_scenes(subdir)
    if not paths:
        _fail(f"no scenes in the scene set {subdir!r}" if subdir else "no scenes found")
    print_scenes([load_scene(p) for p in paths])


@main.command("info")
def info_command() -> None:
    """Show the OpenGL renderer glgrade would use."""
    import os

    from .gl.context import create_context, renderer_info
    from .isolation.spawn import WORKER_ENV

    # Shaders are graded in workers whose environment sets llvmpipe's options (WORKER_ENV: 4-wide
    # vectors, "128 bits" in its name); the renderer shown is theirs, as every report names it.
    for name, value in WORKER_ENV.items():
        os.environ.setdefault(name, value)
    ctx = create_context()
    info = renderer_info(ctx)
    click.echo(f"GL_RENDERER: {info.renderer}\nGL_VERSION:  {info.version}\nGL_VENDOR:   {info.vendor}\n"
               f"EGL device:  {ctx.egl_device.describe()} (glgrade doctor says more)")
    click.echo("as the grading workers run it: " + " ".join(f"{k}={os.environ[k]}" for k in WORKER_ENV))


def _spawn_worker(env=None):
    """A grading worker started now, so that its imports and GL context overlap the CLI's own work
    (``env``: its base environment, default ours; one other than the launcher's early worker's
    has that worker discarded)."""
    from .isolation.sandbox import WorkerProcess

    worker = WorkerProcess(env=env)
    worker.spawn()
    return worker


def _lab_and_folder(lab_id, submission, interface=None):
    from .io.labs import find_lab
    from .io.submission import require_submission_folder

    lab = find_lab(lab_id, interface)
    require_submission_folder(lab, submission)
    return lab


def _grade(lab_id, submission, timeout, hidden, seed, artifacts, diagnose, worker=None, interface=None,
           repair_budget=None):
    from .isolation.sandbox import grade_with_worker

    worker = worker or _spawn_worker()
    try:
        lab = _lab_and_folder(lab_id, submission, interface)
    except BaseException:
        worker.close()
        raise
    return lab, grade_with_worker(worker, lab, Path(submission), timeout=timeout, include_hidden=hidden, seed=seed,
                                  artifacts=artifacts, diagnose=diagnose, repair_budget=repair_budget)


def _report(result, outputs: dict, hidden, lang=None) -> None:
    """Every sink of report/sinks.py that this result goes to: the terminal and the environment's
    (GitHub's) always, a file sink when its option named a path (``outputs``: sink name -> path);
    in ``lang`` (report/i18n.py; None: the language already spoken) where a sink is translated."""
    from contextlib import nullcontext

    from .report.i18n import speaking
    from .report.sinks import sinks

    with speaking(lang) if lang else nullcontext():
        for sink in sinks():
            if sink.kind in ("terminal", "environment"):
                sink.write_result(result, None, show_hidden=hidden)
            elif sink.kind == "file" and outputs.get(sink.name):
                sink.write_result(result, outputs[sink.name], show_hidden=hidden)


class _WithFileSinks(click.Command):
    """A command with one ``--NAME PATH`` option per file sink of the registry (report/sinks.py),
    read when the command runs, so that a sink registered later has its option too; the paths
    reach the callback as ``outputs`` (sink name -> path, None when not asked for)."""

    _PREFIX = "sink_output_"

    def get_params(self, ctx):
        from .report.sinks import sinks

        params = super().get_params(ctx)
        at = sum(isinstance(p, click.Argument) for p in params)  # after the arguments, as written before
        sink_options = [click.Option([f"--{s.name}", f"{self._PREFIX}{s.name}"],
                                     type=click.Path(dir_okay=False, path_type=Path), help=s.help)
                        for s in sinks("file")]
        return params[:at] + sink_options + params[at:]

    def invoke(self, ctx):
        outputs = {k[len(self._PREFIX):]: ctx.params.pop(k) for k in list(ctx.params) if k.startswith(self._PREFIX)}
        ctx.params["outputs"] = outputs
        return super().invoke(ctx)


@main.command("check", cls=_WithFileSinks)
@click.argument("lab")
@click.argument("submission", type=click.Path(path_type=Path))
@click.option("--timeout", type=SECONDS, default=60.0, show_default=True, help="wall-clock limit in seconds")
@click.option("--hidden/--no-hidden", default=False, help="also run hidden checks (teachers)")
@click.option("--seed", type=SEED, default=None, help="seed for hidden checks that vary their scene")
@click.option("--no-diagnose", is_flag=True, help="skip matching failures against the mistake catalogue")
@click.option("--watch", is_flag=True, help="grade again each time a file in SUBMISSION is saved (Ctrl-C stops)")
@click.option("--watch-runs", type=click.IntRange(min=1), default=None, hidden=True,
              help="with --watch: stop after this many gradings (scripts and tests)")
@interface_option()
@click.option("--renderer", metavar="software|native", default=None,
              help="software (default): Mesa's software renderer, as the course grades; native: this "
                   "machine's own driver (verdicts may differ)")
@click.option("--repair-budget", "repair_budget", type=click.FloatRange(min=0.0, max=600.0), default=None,
              metavar="S", help="seconds spent looking for the edit of your code that makes a failing check pass "
              "(default 2; 0: none)")
@click.option("--lang", "lang", metavar="LANG", default=None, callback=lambda ctx, param, value: _language(value),
              help="the terminal report's language, e.g. cs (default: the lab's [feedback] language, else the "
                   "locale, else English)")
def check_command(lab, submission, outputs, timeout, hidden, seed, no_diagnose, watch, watch_runs, interface,
                  renderer, repair_budget, lang) -> None:
    """Grade the shaders in SUBMISSION against LAB, term by term."""
    from .commands.cache import untrusted_cache_note

    untrusted_cache_note(submission)  # before the worker is taken: a cache inside SUBMISSION is never read
    # The launcher's early worker was started before this option was read, with our environment
    # then: a worker for the renderer asked for replaces it.
    worker = _spawn_worker(dict(os.environ) if _use_renderer(renderer) else None)
    from .report import console  # noqa: F401 - imported (rich) while the worker starts, not after it
    from .model.seeds import local_seed
    from .report.sinks import sink

    seed = local_seed(seed, hidden)
    with tempfile.TemporaryDirectory(prefix="glgrade-") as tmp:
        images = any(path and sink(name).needs_images for name, path in outputs.items())
        artifacts = Path(tmp) if images else None
        if watch:
            result = _watch(worker, lab, submission, outputs, timeout, hidden, seed, artifacts, not no_diagnose,
                            watch_runs, interface, repair_budget, lang)
        else:
            spec, result = _grade(lab, submission, timeout, hidden, seed, artifacts, not no_diagnose, worker,
                                  interface, repair_budget)
            _report(result, outputs, hidden, _spoken(lang, spec))
    sys.exit(EXIT_PASS if result is not None and result.passed else EXIT_FAIL)


def _language(value):
    """``--lang``: a language glgrade has a catalogue for (report/i18n.py)."""
    if value is None:
        return None
    from .report.i18n import _base, available

    if _base(value) not in available():
        raise click.BadParameter(f"{value!r}: glgrade speaks {', '.join(available())}")
    return _base(value)


def _spoken(lang, spec) -> str:
    """The report's language: --lang, else the lab's [feedback] language, else the locale."""
    from .report.i18n import resolve

    return resolve(lang, getattr(spec, "feedback_language", None))


def _watch(worker, lab_id, submission, outputs, timeout, hidden, seed, artifacts, diagnose, max_runs, interface=None,
           repair_budget=None, lang=None):
    import time

    from .isolation.watch import watch

    try:
        lab = _lab_and_folder(lab_id, submission, interface)
    except BaseException:
        worker.close()
        raise

    runs = [0]

    def show(result, files) -> None:
        runs[0] += 1
        if files:
            click.echo(f"\n-- {time.strftime('%H:%M:%S')} {', '.join(files[:5])}{' ...' if len(files) > 5 else ''} "
                       "changed: graded again")
        _report(result, outputs, hidden, _spoken(lang, lab))
        if max_runs is None or runs[0] < max_runs:
            click.echo(f"-- watching {submission} for changes (Ctrl-C stops)", err=True)

    return watch(lab, Path(submission), show, timeout=timeout, include_hidden=hidden, seed=seed,
                 artifacts=artifacts, diagnose=diagnose, max_runs=max_runs, worker=worker,
                 repair_budget=repair_budget)


@main.command("submit")
@click.argument("lab")
@click.argument("submission", type=click.Path(path_type=Path))
@click.option("-o", "--output", type=click.Path(dir_okay=False, path_type=Path), required=True)
@click.option("--timeout", type=SECONDS, default=60.0, show_default=True)
def submit_command(lab, submission, output, timeout) -> None:
    """Check SUBMISSION, then pack the lab's files with a manifest (hashes, versions, result)."""
    from .classroom.bundle import write_bundle
    from .commands.cache import untrusted_cache_note
    from .report.sinks import sinks

    untrusted_cache_note(submission)
    spec, result = _grade(lab, submission, timeout, False, None, None, True)
    for terminal in sinks("terminal"):
        terminal.write_result(result, None, show_hidden=False)
    write_bundle(spec, submission, result, output)
    click.echo(f"wrote {output} ({result.score:g}/{result.max_score:g})")
    sys.exit(EXIT_PASS if result.passed else EXIT_FAIL)


from .commands.batch import batch_command, export_command  # noqa: E402
from .commands.course import init_command, validate_command  # noqa: E402
from .commands.deploy import gradescope_package_command  # noqa: E402
from .commands.doctor import doctor_command  # noqa: E402
from .commands.render import render_command  # noqa: E402
from .commands.platforms import gradescope_command, prairielearn_command  # noqa: E402
from .commands.interface import interface_command  # noqa: E402

main.add_command(render_command)
main.add_command(batch_command)
main.add_command(interface_command)
main.add_command(export_command)
main.add_command(gradescope_command)
main.add_command(prairielearn_command)
main.add_command(gradescope_package_command)
main.add_command(init_command)
main.add_command(validate_command)
main.add_command(doctor_command)

from .commands.bench import bench_command  # noqa: E402

main.add_command(bench_command)


if __name__ == "__main__":  # pragma: no cover
    main()
