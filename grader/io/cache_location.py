"""Where glgrade's disk cache lives (io/array_cache.py has the cache itself).

Apart from the cache so that the CLI can tell a worker where it is (isolation/sandbox.py
pins it before the worker's XDG_CACHE_HOME is made private) without importing NumPy
before the worker is spawned.
"""
from __future__ import annotations

import os
from collections.abc import Mapping
from pathlib import Path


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
