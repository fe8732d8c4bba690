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

    try:
        cli()
    except SystemExit as stop:
        _exit_now(stop.code)
    _exit_now(0)


def _exit_now(code) -> None:
    """Leave as ``sys.exit(code)`` would, less the interpreter's teardown: with NumPy, matplotlib
    and a class's results loaded, freeing every module and object took 0.15-0.23 s after a
    batch had done and said everything (0.01 s now).  What the teardown would still do first
    is done: the other threads are waited for, the exit handlers run (worker folders removed,
    logs closed), the streams flushed."""
    import atexit
    import threading

    if code is None:
        status = 0
    elif isinstance(code, int):
        status = code
    else:
        sys.stderr.write(f"{code}\n")
        status = 1
    for thread in threading.enumerate():
        if thread is not threading.current_thread() and not thread.daemon:
            thread.join()
    atexit._run_exitfuncs()
    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
        except (OSError, ValueError):  # a closed pipe or stream: nothing more can reach it
            pass
    os._exit(status)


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
