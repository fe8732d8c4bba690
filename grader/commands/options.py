"""Options that several commands share, written once (each command may say its own help), and
the option types: what a limit, a seed or a size may be, refused with click's own usage error
(exit 2, one line, no traceback) before anything is graded.

A value the grader would accept and then fail on (a NaN timeout, a negative seed, a memory
limit too small for the grader itself) would otherwise become a verdict about a student.
"""
from __future__ import annotations

import math

import click

from ..model.seeds import seed_problem

# The address space the grader itself needs before any shader runs: a worker grading the
# lighting-terms lab from a cold cache (trimesh, SciPy, llvmpipe's threads) failed at 768 MB
# and passed at 900 on 2 CPUs with OpenBLAS held to one thread (isolation/spawn.py WORKER_ENV;
# 900 failed and 1000 passed before); more CPUs, more llvmpipe threads (docs/batch.md, "Memory").
# Below this no submission can be graded; above it, a limit still too low is found by
# grading the lab's reference under it (isolation/sandbox.py, limits_failure).
MIN_MEMORY_MB = 1024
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
    """An address-space limit in MB: 0 for none, else at least MIN_MEMORY_MB."""

    name = "mb"

    def convert(self, value, param, ctx):
        try:
            mb = value if isinstance(value, int) else int(str(value).strip())
        except ValueError:
            self.fail(f"{value!r} is not a whole number of megabytes", param, ctx)
        if mb != 0 and not MIN_MEMORY_MB <= mb:
            self.fail(f"{mb} MB is too little for the grader itself, before any shader runs (it needs about "
                      f"{MIN_MEMORY_MB} MB of address space, more on machines with many CPUs): give at least "
                      f"{MIN_MEMORY_MB}, or 0 for no limit", param, ctx)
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
