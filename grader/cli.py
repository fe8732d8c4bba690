"""The glgrade command line: wiring only; every command calls a library function.

Exit codes: 0 all checks passed, 1 some failed, 2 could not grade (bad
usage, missing files, no EGL).
"""
from __future__ import annotations

import os
import sys
import tempfile
from dataclasses import replace
from pathlib import Path

import click

from . import __version__
from .commands import options
from .commands.options import grading_options
from .model.errors import GraderError

EXIT_PASS, EXIT_FAIL, EXIT_ERROR = 0, 1, 2


def _fail(message: str) -> None:
    click.echo(f"glgrade: {message}", err=True)
    sys.exit(EXIT_ERROR)


class _Group(click.Group):
    """Turns the grader's own errors into exit code 2 with a one-line message; a command of
    ``lazy`` (name -> its module under grader/commands/ and its name there) is imported when
    first asked for."""

    lazy: dict[str, tuple[str, str]] = {}

    def list_commands(self, ctx):
        return sorted({*self.commands, *self.lazy})

    def get_command(self, ctx, name):
        if name not in self.commands and name in self.lazy:
            import importlib

            module, attr = self.lazy[name]
            command = getattr(importlib.import_module(f"{__package__}.commands.{module}"), attr)
            if command.name != name:  # a renamed command would be listed under a name that fails
                raise click.UsageError(f"glgrade's own command table is wrong: {name!r} is {command.name!r}")
            self.add_command(command)
        return super().get_command(ctx, name)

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


def _resolve(lab_id, submission, options):
    """The request of ``options`` grading ``lab_id`` (loaded once, with its profile), refused when
    ``submission`` cannot be graded by it."""
    from .io.labs import resolve_request
    from .io.submission import require_submission_folder

    request = resolve_request(lab_id, options)
    require_submission_folder(request.lab, submission)
    return request


def _grade(request, submission, worker=None):
    from .isolation.sandbox import grade_with_worker

    return grade_with_worker(worker or _spawn_worker(), request, Path(submission))


def _report(result, outputs: dict, request) -> None:
    """Every sink of report/sinks.py that this result goes to: the terminal and the environment's
    (GitHub's) always, a file sink when its option named a path (``outputs``: sink name -> path);
    the hidden checks shown when ``request`` graded them, in its language (report/i18n.py: --lang,
    else the lab's [feedback] language, else the locale) where a sink is translated."""
    from .report.i18n import resolve, speaking
    from .report.sinks import sinks

    hidden = request.include_hidden
    with speaking(resolve(request.language, request.lab.feedback_language)):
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
@grading_options(
    options.timeout(60.0, "wall-clock limit in seconds"),
    options.hidden(False, "also run hidden checks (teachers)", show_default=False),
    options.seed("seed for hidden checks that vary their scene"),
    options.no_diagnose(),
    options.interface(),
    options.renderer(),
    options.repair_budget(None, "seconds spent looking for the edit of your code that makes a failing check pass "
                          "(default 2; 0: none)"),
    options.language())
@click.option("--watch", is_flag=True, help="grade again each time a file in SUBMISSION is saved (Ctrl-C stops)")
@click.option("--watch-runs", type=click.IntRange(min=1), default=None, hidden=True,
              help="with --watch: stop after this many gradings (scripts and tests)")
def check_command(lab, submission, outputs, options, watch, watch_runs) -> None:
    """Grade the shaders in SUBMISSION against LAB, term by term."""
    from .commands.cache import untrusted_cache_note

    untrusted_cache_note(submission)  # before the worker is taken: a cache inside SUBMISSION is never read
    # The launcher's early worker was started before this option was read, with our environment
    # then: a worker for the renderer asked for replaces it.
    worker = _spawn_worker(dict(os.environ) if _use_renderer(options.renderer) else None)
    from .report import console  # noqa: F401 - imported (rich) while the worker starts, not after it
    from .model.seeds import local_seed
    from .report.sinks import sink

    with tempfile.TemporaryDirectory(prefix="glgrade-") as tmp:
        images = any(path and sink(name).needs_images for name, path in outputs.items())
        options = replace(options, seed=local_seed(options), images=images, artifacts=Path(tmp) if images else None)
        try:
            request = _resolve(lab, submission, options)
        except BaseException:
            worker.close()
            raise
        if watch:
            result = _watch(worker, request, submission, outputs, watch_runs)
        else:
            result = _grade(request, submission, worker)
            _report(result, outputs, request)
    sys.exit(EXIT_PASS if result is not None and result.passed else EXIT_FAIL)


def _watch(worker, request, submission, outputs, max_runs):
    import time

    from .isolation.watch import watch

    runs = [0]

    def show(result, files) -> None:
        runs[0] += 1
        if files:
            click.echo(f"\n-- {time.strftime('%H:%M:%S')} {', '.join(files[:5])}{' ...' if len(files) > 5 else ''} "
                       "changed: graded again")
        _report(result, outputs, request)
        if max_runs is None or runs[0] < max_runs:
            click.echo(f"-- watching {submission} for changes (Ctrl-C stops)", err=True)

    return watch(request, Path(submission), show, max_runs=max_runs, worker=worker)


@main.command("submit")
@click.argument("lab")
@click.argument("submission", type=click.Path(path_type=Path))
@click.option("-o", "--output", type=click.Path(dir_okay=False, path_type=Path), required=True)
@grading_options(options.timeout(60.0, None))
def submit_command(lab, submission, output, options) -> None:
    """Check SUBMISSION, then pack the lab's files with a manifest (hashes, versions, result)."""
    from .classroom.bundle import write_bundle
    from .commands.cache import untrusted_cache_note
    from .report.sinks import sinks

    untrusted_cache_note(submission)
    request = _resolve(lab, submission, options)
    result = _grade(request, submission)
    for terminal in sinks("terminal"):
        terminal.write_result(result, None, show_hidden=False)
    write_bundle(request.lab, submission, result, output)
    click.echo(f"wrote {output} ({result.score:g}/{result.max_score:g})")
    sys.exit(EXIT_PASS if result.passed else EXIT_FAIL)


# The commands of grader/commands/, each imported when it is asked for (its name, or the list
# that --help shows): `glgrade check`, whose parent runs beside its worker's start, imported all
# eight modules before (classroom/platforms.py and the course templates among them) for nothing.
_Group.lazy.update({
    "render": ("render", "render_command"),
    "batch": ("batch", "batch_command"),
    "interface": ("interface", "interface_command"),
    "export": ("batch", "export_command"),
    "gradescope": ("platforms", "gradescope_command"),
    "prairielearn": ("platforms", "prairielearn_command"),
    "gradescope-package": ("deploy", "gradescope_package_command"),
    "init": ("course", "init_command"),
    "validate": ("course", "validate_command"),
    "doctor": ("doctor", "doctor_command"),
    "bench": ("bench", "bench_command"),
})


if __name__ == "__main__":  # pragma: no cover
    main()
