"""Text from untrusted places made safe to show: terminal control codes escaped.

A shader's ``#error`` line, a driver log or a file name can carry ESC
sequences (colours, cursor moves, a terminal title, an OSC 8 link), a bell,
backspaces that overwrite what was printed before them, or Unicode
direction overrides that make the text read differently from what it is.
Everything a submission can put into a message passes through
``printable`` where the message is made, so every sink (terminal, JSON,
HTML, CI annotations) receives the same harmless text; newlines and tabs
are kept.
"""
from __future__ import annotations

import unicodedata

_KEEP = {"\n", "\t"}


def _escape(ch: str) -> str:
    code = ord(ch)
    return f"\\x{code:02x}" if code < 0x100 else f"\\u{code:04x}"


def printable(text: str) -> str:
    """``text`` with control and format characters (C0, DEL, C1, bidi overrides,
    zero-width marks) written as ``\\xNN`` / ``\\uNNNN`` escapes."""
    if text.isprintable():
        return text
    out = []
    for ch in text:
        if ch in _KEEP or ch == " ":
            out.append(ch)
        elif unicodedata.category(ch) in ("Cc", "Cf", "Cs", "Co", "Cn", "Zl", "Zp"):
            out.append(_escape(ch))
        else:
            out.append(ch)
    return "".join(out)


def one_line(text: str) -> str:
    """``printable(text)`` with newlines, carriage returns and tabs escaped too: a name shown
    where a line break would start another row or field (a CSV cell, an HTML title)."""
    text = printable(text)
    if "\n" in text or "\t" in text:
        text = text.replace("\n", "\\x0a").replace("\t", "\\x09")
    return text


def printable_tree(value):
    """``printable`` applied to every string in nested dicts and lists (a result's JSON
    form), for sinks that print to a terminal."""
    if isinstance(value, str):
        return printable(value)
    if isinstance(value, dict):
        return {printable_tree(k): printable_tree(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [printable_tree(v) for v in value]
    return value
