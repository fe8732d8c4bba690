"""The ``glgrade`` console script: a grading worker first, then the command line.

``glgrade check`` spends most of a cold start in its worker (a fresh, isolated
Python that imports NumPy and moderngl and makes an EGL context).  Started here,
before click and the commands are imported, the worker's start overlaps the
CLI's own (its imports and the lab, about 0.1 s of a 0.4 s check); ``cli._spawn_worker``
takes it over.
Only for ``check`` and ``batch`` as the first word: options before it (``--course``)
change the worker's environment, and other commands start their workers themselves.
``batch`` starts as many as its executor will (``--jobs``, else one per usable CPU), each
with its slot; a class smaller than that, or a ``--memory`` of its own, starts its own and
the early ones are discarded.
"""
from __future__ import annotations

import os
import sys


def main() -> None:
    args = sys.argv[1:]
    # Only where a worker can start (start_worker): elsewhere the command says why, as an error.
    if args[:1] in (["check"], ["batch"]) and not {"-h", "--help"} & set(args) and os.name == "posix":
        from .isolation.spawn import start_early, usable_cpus

        if args[0] == "check":
            start_early()
        elif not {"--executor", "--only"} & {a.split("=", 1)[0] for a in args}:
            start_early(_jobs(args[1:]) or usable_cpus())
    from .cli import main as cli

    cli()


def _jobs(args: list[str]) -> int:
    """``batch``'s --jobs/-j as given (0: not given, or not a number: the command says so)."""
    for i, arg in enumerate(args):
        if arg in ("--jobs", "-j") and i + 1 < len(args):
            value = args[i + 1]
        elif arg.startswith("--jobs="):
            value = arg.split("=", 1)[1]
        elif arg.startswith("-j") and len(arg) > 2:
            value = arg[2:]
        else:
            continue
        return int(value) if value.isdigit() and 0 < int(value) <= 64 else 0
    return 0


if __name__ == "__main__":  # pragma: no cover
    main()
