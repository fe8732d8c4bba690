"""One table of a scene file being read: typed readers that fail with the file and the dotted key.

``SceneTable("scenes/a.toml", "lights[1]", data).number("spot_cutoff")`` returns
the number or raises SceneError(file, "lights[1].spot_cutoff", why); ``warn``
emits a SceneWarning for a legal value whose OpenGL result is undefined.
"""
from __future__ import annotations

import difflib
import math
import warnings
from pathlib import Path
from typing import Any, Iterable, Optional

import numpy as np

from ..model.errors import SceneError
from . import toml_cache


class SceneWarning(UserWarning):
    """A legal value whose OpenGL result is undefined or outside fixed-function limits."""


_MISSING: Any = object()
FLOAT32_MAX = float(np.finfo(np.float32).max)  # uniforms are float32: larger numbers become inf
FLOAT32_TINY = float(np.finfo(np.float32).tiny)  # smallest normal float32


def closest(word: str, options: Iterable[str]) -> str:
    close = difflib.get_close_matches(word, sorted(options), n=1)
    return f"did you mean {close[0]!r}?" if close else "expected one of: " + ", ".join(sorted(options))


def kind_name(v: Any) -> str:
    names = {bool: "a boolean", str: "a string", dict: "a table", list: "an array"}
    return names.get(type(v), "a number" if isinstance(v, (int, float)) else type(v).__name__)


class SceneTable:
    """One TOML table being read: knows its file and dotted prefix; typed readers fail with both."""

    def __init__(self, source: str, prefix: str, data: Any):
        self.source, self.prefix, self.data = source, prefix, data

    def key(self, k: str) -> str:
        return f"{self.prefix}.{k}" if self.prefix else k

    def fail(self, k: str, why: str):
        raise SceneError(self.source, self.key(k), why)

    def warn(self, k: str, why: str) -> None:
        warnings.warn(f"{self.source}: {self.key(k)}: {why}", SceneWarning, stacklevel=4)

    def only(self, allowed: Iterable[str], other: Optional[dict[str, str]] = None) -> None:
        """Reject keys outside ``allowed``; ``other`` maps keys valid elsewhere to a reason."""
        allowed = tuple(allowed)
        for k in self.data:
            if k not in allowed:
                self.fail(k, (other or {}).get(k) or "unknown key; " + closest(k, allowed))

    def has(self, k: str) -> bool:
        return k in self.data
    def raw(self, k: str, default: Any = _MISSING) -> Any:
        if k in self.data:
            return self.data[k]
        if default is _MISSING:
            self.fail(k, "required key is missing")
        return default

    # -- typed readers ---------------------------------------------------
    def _num(self, k: str, v: Any, what: str = "") -> float:
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            self.fail(k, f"expected a number{what}, got {kind_name(v)}")
        if not math.isfinite(v):
            self.fail(k, f"{v}{what} is not a finite number")
        if abs(v) > FLOAT32_MAX:
            self.fail(k, f"{v:g}{what} is outside float32's range (|x| <= {FLOAT32_MAX:.4g}): "
                         "the shaders would see infinity")
        return float(v)

    def number(self, k: str, default: Any = _MISSING, lo: Optional[float] = None) -> float:
        v = self.raw(k, default)
        if k not in self.data:
            return v
        x = self._num(k, v)
        if lo is not None and x < lo:
            self.fail(k, f"must be >= {lo:g}, got {x:g}")
        return x

    def integer(self, k: str, default: Any = _MISSING, lo: int = 1) -> int:
        v = self.raw(k, default)
        if isinstance(v, bool) or not isinstance(v, int):
            self.fail(k, f"expected an integer, got {v!r}" if isinstance(v, float) else
                      f"expected an integer, got {kind_name(v)}")
        if v < lo:
            self.fail(k, f"must be >= {lo}, got {v}")
        return v

    def vec(self, k: str, n: int | tuple[int, ...], default: Any = _MISSING,
            nonzero: bool = False) -> tuple[float, ...]:
        v = self.raw(k, default)
        if k not in self.data:
            return v
        sizes = (n,) if isinstance(n, int) else n
        if not isinstance(v, list) or len(v) not in sizes:
            got = f"{len(v)} numbers" if isinstance(v, list) else kind_name(v)
            self.fail(k, f"expected an array of {' or '.join(map(str, sizes))} numbers, got {got}")
        v = tuple(self._num(k, x, f" (element {i})") for i, x in enumerate(v))
        if nonzero and not any(v[:3]):
            self.fail(k, "must not be the zero vector (it has no direction)")
        return v

    def colour(self, k: str, default: Any = _MISSING, hi: Optional[float] = None) -> tuple:
        c = self.vec(k, (3, 4), default)
        if k in self.data:
            if min(c) < 0.0:
                self.fail(k, f"colour components must be >= 0, got {list(c)}")
            if hi is not None and max(c) > hi:
                self.fail(k, f"colour components must be <= {hi:g}, got {list(c)}")
        return c if len(c) == 4 else (*c, 1.0)

    def string(self, k: str, default: Any = _MISSING, choices: Optional[Iterable[str]] = None) -> str:
        v = self.raw(k, default)
        if k in self.data and not isinstance(v, str):
            self.fail(k, f"expected a string, got {kind_name(v)}")
        if k in self.data and choices is not None and v not in choices:
            self.fail(k, f"unknown value {v!r}; " + closest(v, choices))
        return v

    def boolean(self, k: str, default: bool) -> bool:
        v = self.raw(k, default)
        return v if isinstance(v, bool) else self.fail(k, f"expected true or false, got {kind_name(v)}")

    def table(self, k: str, allowed: Optional[Iterable[str]] = None) -> "SceneTable":
        v = self.raw(k, {})
        if not isinstance(v, dict):
            self.fail(k, f"expected a table [{self.key(k)}], got {kind_name(v)}")
        t = SceneTable(self.source, self.key(k), v)
        if allowed is not None:
            t.only(allowed)
        return t

    def tables(self, k: str) -> list["SceneTable"]:
        v = self.raw(k, [])
        if not isinstance(v, list) or not all(isinstance(x, dict) for x in v):
            self.fail(k, f"expected an array of tables [[{self.key(k)}]], got {kind_name(v)}")
        return [SceneTable(self.source, f"{self.key(k)}[{i}]", x) for i, x in enumerate(v)]


def read_toml(path: Path) -> dict:
    try:
        return toml_cache.loads(Path(path).read_bytes().decode("utf-8"))
    except FileNotFoundError:
        raise SceneError(str(path), "<file>", "file not found") from None
    except UnicodeDecodeError as e:
        raise SceneError(str(path), "<toml>", f"not valid TOML: not UTF-8 ({e})") from None
    except toml_cache.TOMLSyntaxError as e:
        raise SceneError(str(path), "<toml>", f"not valid TOML: {e}") from None


def floats(a) -> tuple[float, ...]:
    return tuple(float(x) for x in a)
