"""TOML text from plain data: what ``glgrade init --profile`` writes (scenes, lab files).

The standard library reads TOML and does not write it; this writes the subset the
scene and lab formats use: tables, arrays of tables (with tables inside them, as
``[[objects]]`` holds ``[objects.mesh]``), strings, booleans, integers, floats and
arrays of those (arrays of arrays included).  What it writes, ``tomllib`` reads back
to the same data (tests/interfaces/test_course_adaptation.py).
"""
from __future__ import annotations

import json
import math
import re
from typing import Any, Mapping

_BARE = re.compile(r"^[A-Za-z0-9_-]+$")


def _key(k: str) -> str:
    return k if _BARE.match(k) else json.dumps(k)


def _value(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if not math.isfinite(v):
            raise ValueError(f"TOML has no {v!r} in the formats glgrade writes")
        return repr(v)
    if isinstance(v, str):
        if "\n" in v:
            return '"""' + v.replace("\\", "\\\\").replace('"""', '\\"\\"\\"') + '"""'
        return json.dumps(v, ensure_ascii=False)  # JSON's string escapes are TOML's basic-string escapes
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_value(x) for x in v) + "]"
    raise TypeError(f"cannot write {type(v).__name__} as TOML")


def _is_table(v: Any) -> bool:
    return isinstance(v, Mapping)


def _is_table_array(v: Any) -> bool:
    return isinstance(v, (list, tuple)) and bool(v) and all(isinstance(x, Mapping) for x in v)


def _table(data: Mapping, path: tuple[str, ...], out: list[str]) -> None:
    plain = [(k, v) for k, v in data.items() if not _is_table(v) and not _is_table_array(v)]
    for k, v in plain:
        out.append(f"{_key(k)} = {_value(v)}")
    for k, v in data.items():
        if _is_table(v):
            out.append("")
            out.append("[" + ".".join(_key(p) for p in path + (k,)) + "]")
            _table(v, path + (k,), out)
        elif _is_table_array(v):
            for item in v:
                out.append("")
                out.append("[[" + ".".join(_key(p) for p in path + (k,)) + "]]")
                _table(item, path + (k,), out)


def dumps(data: Mapping, header: str = "") -> str:
    """``data`` as TOML, after ``header`` (comment lines, each written with "# ")."""
    out = [f"# {line}".rstrip() for line in header.splitlines()]
    if out:
        out.append("")
    _table(data, (), out)
    return "\n".join(out).lstrip("\n") + "\n"
