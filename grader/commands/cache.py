"""The one line a command prints when the disk cache is not used because it may not be trusted.

The cache's rules are grader/io/cache_files.py's (``root_problem``); a refused cache only makes
grading slower, never different, so this is a warning on stderr, once per process, not an error.
"""
from __future__ import annotations

import os

import click

from ..io import cache_files

_warned: set = set()


def untrusted_cache_note(*submission_folders: "os.PathLike | str") -> None:
    """Mark ``submission_folders`` as never holding or held by the cache, then say on stderr,
    once, why the cache is not used when it is not trusted."""
    for folder in submission_folders:
        cache_files.exclude(folder)
    root = cache_files.cache_root()
    problem = None if root is None else cache_files.root_problem(root)
    if problem is not None and str(root) not in _warned:
        _warned.add(str(root))
        click.echo(f"glgrade: not using the disk cache {root}: {problem}. Grading goes on without it, only "
                   "slower (docs/cache.md, \"Where\")", err=True)
