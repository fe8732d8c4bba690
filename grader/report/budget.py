"""Bounding the text of a results file that a platform limits in size (PrairieLearn: 1 MB).

A shader with 12,000 compile errors once gave a 1.18 MB results.json, which
PrairieLearn refuses; every string and list of strings in the file is therefore
cut, when the whole is too large, to a cap that halves until it fits. What is
cut is said where it was cut ("[11,950 more line(s) (560 kB) cut to keep ...]"), at a
line boundary, so a student reads the first errors in full and knows that there
were more. Image data (``url``) is not text and is left to the image budget.
"""
from __future__ import annotations

import json
from typing import Any, Callable

_NEVER_CUT = frozenset({"url"})  # image data URIs: budgeted by the reporter that adds them
_FIRST_STRING_CAP = 64 * 1024  # bytes of one string before anything else is tried
_FIRST_LIST_CAP = 200  # items of one list of strings
_MIN_STRING_CAP = 256
_MIN_LIST_CAP = 3


def size(d: Any) -> int:
    """Bytes of ``d`` as the reporters write it (compact UTF-8 JSON)."""
    return len(json.dumps(d, ensure_ascii=False, allow_nan=False).encode("utf-8"))


def _kb(n: int) -> str:
    return f"{n / 1000:.0f} kB" if n >= 1000 else f"{n} bytes"


def cut_text(text: str, max_bytes: int, why: str) -> str:
    """``text`` within about ``max_bytes`` (UTF-8), cut after a whole line, ending with what was cut and why."""
    raw = text.encode("utf-8")
    if len(raw) <= max_bytes:
        return text
    kept = raw[:max_bytes].decode("utf-8", "ignore")
    if "\n" in kept:
        kept = kept[:kept.rindex("\n")]
    rest = text[len(kept):]
    lines = rest.strip("\n").count("\n") + 1
    return f"{kept}\n[{lines:,} more line(s) ({_kb(len(rest.encode('utf-8')))}) cut {why}]"


def cut_list(items: list[str], max_items: int, why: str) -> list[str]:
    """The first ``max_items`` of ``items`` and, when some are cut, one item saying how many and why."""
    if len(items) <= max_items:
        return list(items)
    return list(items[:max_items]) + [f"[{len(items) - max_items:,} more cut {why}]"]


def _shrink(value: Any, string_cap: int, list_cap: int, why: str) -> Any:
    if isinstance(value, str):
        return cut_text(value, string_cap, why)
    if isinstance(value, list):
        if value and all(isinstance(x, str) for x in value):
            value = cut_list(value, list_cap, why)
        return [_shrink(x, string_cap, list_cap, why) for x in value]
    if isinstance(value, dict):
        return {k: v if k in _NEVER_CUT else _shrink(v, string_cap, list_cap, why) for k, v in value.items()}
    return value


def bounded(d: dict[str, Any], limit: int, why: str, measure: Callable[[Any], int] = size) -> dict[str, Any]:
    """``d`` (not changed) with its strings and string lists cut until ``measure`` of it is at most ``limit``.

    The caps start generous and halve, so a result that is merely long loses
    little and one with a flood of errors keeps the first of them. A result that
    does not fit even at the smallest caps is returned at those caps; the
    caller decides what else to leave out.
    """
    if measure(d) <= limit:
        return d
    string_cap, list_cap = _FIRST_STRING_CAP, _FIRST_LIST_CAP
    while True:
        out = _shrink(d, string_cap, list_cap, why)
        if measure(out) <= limit or (string_cap <= _MIN_STRING_CAP and list_cap <= _MIN_LIST_CAP):
            return out
        string_cap, list_cap = max(_MIN_STRING_CAP, string_cap // 2), max(_MIN_LIST_CAP, list_cap // 2)
