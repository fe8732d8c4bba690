"""The ``glgrade`` console script: a grading worker first, then the command line.

``glgrade check`` spends most of a cold start in its worker (a fresh, isolated
Python that imports NumPy and moderngl and makes an EGL context).  Started here,
before click and the commands are imported, the worker's start overlaps the
CLI's own (its imports and the lab, about 0.1 s of a 0.4 s check); ``cli._spawn_worker``
takes it over.
Only for ``check`` as the first word: options before it (``--course``) change
the worker's environment, and other commands start their workers themselves.
"""
from __future__ import annotations

import os
import sys


def main() -> None:
    args = sys.argv[1:]
    # Only where a worker can start (start_worker): elsewhere the command says why, as an error.
    if args[:1] == ["check"] and not {"-h", "--help"} & set(args) and os.name == "posix":
        from .isolation.spawn import start_early

        start_early()
    from .cli import main as cli

    cli()


if __name__ == "__main__":  # pragma: no cover
    main()
