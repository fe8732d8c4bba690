"""The disk cache's folders and files: where they are, whether they can be trusted, how an
entry is read and written, how big a folder may grow.

The entries themselves are array_cache.py's (arrays: geometry, scene state, colour
values) and toml_cache.py's (parsed TOML).  This module needs nothing but the standard
library, so that the command line can tell a worker where the cache is (isolation/spawn.py
pins it before the worker's XDG_CACHE_HOME is made private) and read parsed TOML without
importing NumPy.
"""
from __future__ import annotations

import os
import stat
import tempfile
from collections.abc import Mapping
from pathlib import Path

KINDS = ("geometry", "scenes", "colour", "toml")  # one folder each
# Per folder.  Grading the submission corpus of all five built-in labs filled ``scenes/`` with
# about 255 MB (warm state, mistakes' renders, probes' colours), so 256 pruned a course's
# own working set while it graded.
DEFAULT_LIMIT_MB = 512
_pruned: set = set()  # the folders this process has pruned


def cache_root(environ: Mapping[str, str] | None = None) -> Path | None:
    """The cache's folder under ``environ`` (default: this process's), or None when the cache is off."""
    environ = os.environ if environ is None else environ
    env = environ.get("GLGRADE_CACHE_DIR")
    if env is not None and env.strip().lower() in ("", "off", "0", "none"):
        return None
    if env:
        base = Path(env)
    else:
        xdg = environ.get("XDG_CACHE_HOME")
        home = Path(environ["HOME"]) if environ.get("HOME") else Path.home()
        base = Path(xdg) / "glgrade" if xdg else home / ".cache" / "glgrade"
    return base


def cache_dir(kind: str) -> Path | None:
    """The folder of one kind of entry, or None when the cache is off."""
    if kind not in KINDS:
        raise ValueError(f"unknown cache kind {kind!r}")
    root = cache_root()
    return None if root is None else root / kind


def is_private(st: os.stat_result) -> bool:
    """Owned by this user, and nobody else may write it: someone who could write an entry
    could change what a shader is graded against."""
    return st.st_uid == os.geteuid() and not (st.st_mode & (stat.S_IWGRP | stat.S_IWOTH))


def usable_folder(kind: str, create: bool) -> Path | None:
    """``kind``'s folder when it is a private directory (made so when ``create``), else None."""
    folder = cache_dir(kind)
    if folder is None:
        return None
    try:
        if create:
            folder.mkdir(parents=True, exist_ok=True, mode=0o700)
        st = os.lstat(folder)
    except OSError:
        return None
    if not stat.S_ISDIR(st.st_mode) or not is_private(st):
        return None
    return folder


def read_entry(path: Path, max_bytes: int) -> bytes | None:
    """The whole of the entry at ``path`` when it is a private regular file (no symlink
    followed) of at most ``max_bytes`` that did not change while read, else None.  A hit
    touches it: the entries used least recently are the first pruned."""
    try:
        fd = os.open(path, os.O_RDONLY | getattr(os, "O_NOFOLLOW", 0))
    except OSError:
        return None
    try:
        with os.fdopen(fd, "rb") as f:
            st = os.fstat(f.fileno())
            if not stat.S_ISREG(st.st_mode) or not is_private(st) or st.st_size > max_bytes:
                return None
            data = f.read(st.st_size + 1)
    except OSError:
        return None
    if len(data) != st.st_size:
        return None
    try:
        os.utime(path)
    except OSError:
        pass
    return data


def write_entry(folder: Path, name: str, data: bytes, suffix: str, prune_suffixes: tuple[str, ...] = ()) -> bool:
    """Write ``data`` as ``folder/name`` atomically (a temporary file renamed into place: a
    reader sees a whole entry or none); False, and no error, when it cannot be written.
    The first write of a process to a folder prunes it of entries ending in ``suffix`` (and
    in ``prune_suffixes``: an older format's)."""
    tmp = None
    try:
        with tempfile.NamedTemporaryFile(dir=folder, prefix=".tmp-", suffix=suffix, delete=False) as f:
            tmp = f.name
            f.write(data)
        os.replace(tmp, folder / name)
    except OSError:
        if tmp is not None:
            try:
                os.unlink(tmp)
            except OSError:
                pass
        return False
    if folder not in _pruned:  # once per process and folder: listing a full folder costs
        _pruned.add(folder)    # milliseconds, and one process adds a few megabytes at most
        prune(folder, (suffix, *prune_suffixes))
    return True


def limit_bytes() -> int:
    try:
        return max(1, int(float(os.environ.get("GLGRADE_CACHE_MB", DEFAULT_LIMIT_MB)) * 1024 * 1024))
    except ValueError:
        return DEFAULT_LIMIT_MB * 1024 * 1024


def prune(folder: Path, suffixes: tuple[str, ...], limit: int | None = None) -> int:
    """Remove the least recently used entries (files ending in one of ``suffixes``) while
    ``folder`` holds more than ``limit`` bytes (down to three quarters of it); the number removed."""
    limit = limit_bytes() if limit is None else limit
    entries = []
    try:
        with os.scandir(folder) as it:
            for e in it:
                if e.name.endswith(suffixes) and not e.name.startswith(".") and e.is_file(follow_symlinks=False):
                    st = e.stat(follow_symlinks=False)
                    entries.append((st.st_mtime_ns, st.st_size, e.path))
    except OSError:
        return 0
    total = sum(size for _, size, _ in entries)
    if total <= limit:
        return 0
    removed = 0
    for _, size, path in sorted(entries):
        if total <= limit * 3 // 4:
            break
        try:
            os.unlink(path)
        except OSError:
            continue
        total -= size
        removed += 1
    return removed
