"""Options that several commands share, written once (each command may say its own help), and
the option types: what a limit, a seed or a size may be, refused with click's own usage error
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


def interface_option(help: str = INTERFACE_HELP):
    """``--interface NAME|FILE``: the profile the students' shaders are graded through
    (``io/labs.find_lab(lab, interface)``)."""
    return click.option("--interface", "interface", metavar="NAME|FILE", default=None, help=help)
