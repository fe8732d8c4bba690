"""Options that several commands share, written once (each command may say its own help): the
grading request's options, read by one decorator (``grading_options``) into one
model/request.py ``GradingOptions``; and the option types: what a limit, a seed or a size may be, refused with click's own usage error
(exit 2, one line, no traceback) before anything is graded.

A value the grader would accept and then fail on (a NaN timeout, a negative seed, a memory
limit too small for the grader itself) would otherwise become a verdict about a student.
"""
from __future__ import annotations

import math

import click
from click.core import ParameterSource

from ..model.seeds import seed_problem

# A limit below what the grader itself needs before any shader runs fails every student,
# correct ones included.  That need is measured once per machine and install
# (isolation/need.py: the built-in reference graded from a cold cache with no limit, its peak
# address space plus a margin), so a limit given on the command line below it is refused here,
# as the teacher's setting; the default limit is not measured, and a failure under it is
# still the grader's when the lab's reference fails the same way (isolation/sandbox.py).
MIN_TIMEOUT_S = 0.1


class Seconds(click.ParamType):
    """A wall-clock limit: a finite number of seconds, at least MIN_TIMEOUT_S."""

    name = "seconds"

    def convert(self, value, param, ctx):
        if isinstance(value, float):
            seconds = value
        else:
            try:
                seconds = float(str(value).strip())
            except ValueError:
                self.fail(f"{value!r} is not a number of seconds", param, ctx)
        if not math.isfinite(seconds) or seconds < MIN_TIMEOUT_S:
            self.fail(f"{value} is not a time limit: give a finite number of seconds, at least {MIN_TIMEOUT_S:g}",
                      param, ctx)
        return seconds


class MemoryLimit(click.ParamType):
    """An address-space limit in MB: 0 for none, else at least what the grader itself needs on
    this machine (measured: isolation/need.py) when the limit is given on the command line."""

    name = "mb"

    def convert(self, value, param, ctx):
        try:
            mb = value if isinstance(value, int) else int(str(value).strip())
        except ValueError:
            self.fail(f"{value!r} is not a whole number of megabytes", param, ctx)
        if mb < 0:
            self.fail(f"{mb} is not a memory limit: give a number of megabytes, or 0 for no limit", param, ctx)
        if mb == 0 or (ctx is not None and param is not None
                       and ctx.get_parameter_source(param.name) is ParameterSource.DEFAULT):
            return mb
        from ..isolation.need import grader_need

        need = grader_need()
        if mb < need.mb:
            peak = f"its peak is {need.peak_mb:.0f} MB of address space, " if need.peak_mb else ""
            self.fail(f"{mb} MB is too little for the grader itself, before any shader runs: grading the built-in "
                      f"reference needs {need.mb} MB here ({peak}{need.how}): give at least {need.mb}, or 0 for "
                      "no limit", param, ctx)
        return mb


class Seed(click.ParamType):
    """A seed of the hidden checks' variations: a whole number from 0 to 2**63 - 1."""

    name = "seed"

    def convert(self, value, param, ctx):
        try:
            seed = value if isinstance(value, int) else int(str(value).strip())
        except ValueError:
            self.fail(f"{value!r} is not a whole number", param, ctx)
        problem = seed_problem(seed)
        if problem:
            self.fail(problem, param, ctx)
        return seed


SECONDS, MEMORY, SEED = Seconds(), MemoryLimit(), Seed()

INTERFACE_HELP = "the interface profile the shaders are written to (default: the lab's; see glgrade interface)"


# -- the grading request's options, one decorator for every command that grades ----------------

_PREFIX = "grading_option_"


class Asked:
    """One command-line option of the grading request: its click declaration and the fields of
    ``model/request.py``'s ``GradingOptions`` it sets (``fields(value) -> {field: value}``)."""

    def __init__(self, name: str, decls: tuple, fields, **click_kwargs):
        self.name, self.decls, self.fields, self.click_kwargs = name, decls, fields, click_kwargs

    def option(self):
        return click.option(*self.decls, f"{_PREFIX}{self.name}", **self.click_kwargs)


def _limits(field: str):
    return lambda value, asked: {"limits": {**asked.get("limits", {}), field: value}}


def timeout(default: float = 60.0, help: str = "wall-clock limit in seconds", type=SECONDS) -> Asked:
    return Asked("timeout", ("--timeout",), _limits("timeout"), type=type, default=default, show_default=True,
                 help=help)


def memory(help: str = "address-space limit per worker process, MB (0: none)") -> Asked:
    from ..isolation.spawn import DEFAULT_MEMORY_MB

    return Asked("memory", ("--memory",), _limits("memory_mb"), type=MEMORY, default=DEFAULT_MEMORY_MB,
                 show_default=True, help=help)


def hidden(default: bool, help: str, show_default: bool = True) -> Asked:
    return Asked("hidden", ("--hidden/--no-hidden",), lambda v, a: {"include_hidden": bool(v)}, default=default,
                 show_default=show_default, help=help)


def seed(help: str, type=SEED, envvar=None) -> Asked:
    return Asked("seed", ("--seed",), lambda v, a: {"seed": v}, type=type, default=None, envvar=envvar,
                 show_envvar=envvar is not None, help=help)


def no_diagnose() -> Asked:
    return Asked("no_diagnose", ("--no-diagnose",), lambda v, a: {"diagnose": not v}, is_flag=True,
                 help="skip matching failures against the mistake catalogue")


def images() -> list[Asked]:
    return [Asked("images", ("--images/--no-images",), lambda v, a: {"images": bool(v)}, default=True,
                  show_default=True, help="write the failed checks' pictures for the HTML feedback"),
            Asked("all_images", ("--all-images",), lambda v, a: {"passed_images": bool(v)}, is_flag=True,
                  help="pictures of the passed checks too (slower: most of a passing submission's time is "
                       "encoding them)")]


def interface(help: str = INTERFACE_HELP) -> Asked:
    return Asked("interface", ("--interface",), lambda v, a: {"interface": v}, metavar="NAME|FILE", default=None,
                 help=help)


def renderer() -> Asked:
    return Asked("renderer", ("--renderer",), lambda v, a: {"renderer": v}, metavar="software|native",
                 default=None, help="software (default): Mesa's software renderer, as the course grades; native: "
                 "this machine's own driver (verdicts may differ)")


def repair_budget(default, help: str) -> Asked:
    return Asked("repair_budget", ("--repair-budget",), lambda v, a: {"repair_budget": v},
                 type=click.FloatRange(min=0.0, max=600.0), default=default, show_default=default is not None,
                 metavar="S", help=help)


def _language(ctx, param, value):
    """``--lang``: a language glgrade has a catalogue for (report/i18n.py)."""
    if value is None:
        return None
    from ..report.i18n import _base, available

    if _base(value) not in available():
        raise click.BadParameter(f"{value!r}: glgrade speaks {', '.join(available())}")
    return _base(value)


def language() -> Asked:
    return Asked("lang", ("--lang",), lambda v, a: {"language": v}, metavar="LANG", default=None,
                 callback=_language, help="the terminal report's language, e.g. cs (default: the lab's "
                 "[feedback] language, else the locale, else English)")


def grading_options(*asked, **fixed):
    """The grading request's options of one command, declared once here: ``asked`` (``timeout()``,
    ``hidden(...)``, ... in the order ``--help`` lists them, lists flattened) become click options,
    and the command's callback receives one ``options`` (model/request.py's ``GradingOptions``:
    ``fixed`` fields, then what was asked) instead of each value."""
    flat = [a for item in asked for a in (item if isinstance(item, list) else [item])]

    def apply(command):
        import functools

        @functools.wraps(command)
        def callback(*args, **kwargs):
            from ..model.request import GradingOptions, WorkerLimits

            values: dict = dict(fixed)
            for a in flat:
                values.update(a.fields(kwargs.pop(f"{_PREFIX}{a.name}"), values))
            if "limits" in values:
                values["limits"] = WorkerLimits(**values["limits"])
            return command(*args, options=GradingOptions(**values), **kwargs)

        for a in reversed(flat):
            callback = a.option()(callback)
        return callback

    return apply
