"""What a driver compiled although the GLSL version a file is written in does not have it.

Mesa, like NVIDIA's driver, accepts a float's ``f`` suffix (``0.0f``) in every version;
GLSL 1.10 and GLSL ES 1.00 have none (1.20 and ES 3.00 added it), and strict compilers
(some WebGL implementations) refuse the file.  A student whose file compiled here is told
so as a note that costs nothing; the tokens are read from the tree (tree-sitter), so a
``1.0f`` in a comment is not one.  A regular expression screens first: a file with no
such token never loads the parser.
"""
from __future__ import annotations

import re
from typing import Optional

from ..model import course_words as words
from ..model.message import Message, say, sayn

# A float literal with an f suffix: a fraction (1.0f, 1.f, .5f) or an exponent (1e3f).  An
# integer's 2f is no float in any version, and 0x1f is hexadecimal.
_FLOAT_F = r"(?:(?:\d+\.\d*|\.\d+)(?:[eE][+-]?\d+)?|\d+[eE][+-]?\d+)[fF]"
_SCREEN = re.compile(rf"(?<![\w.]){_FLOAT_F}(?![\w.])")
_WHOLE = re.compile(rf"{_FLOAT_F}")


def _without_f_versions(version: Optional[int], es: bool) -> Optional[tuple[str, str]]:
    """(the version, the one that added the suffix) where ``version`` has no f suffix."""
    if es and version in (None, 100):
        return "GLSL ES 1.00", "GLSL ES 3.00"
    if not es and version in (None, 110):
        return "GLSL 1.10", "GLSL 1.20"
    return None


def portable(literal: str) -> str:
    """``literal`` without its suffix: 0.0f -> 0.0, 1e3f -> 1e3 (a float still)."""
    return literal[:-1]


def suffixed_literals(text: str, file: str) -> list[tuple[int, str]]:
    """(line, literal) of every f-suffixed number of ``text``'s code (comments are not code; a
    macro's body is, as it is expanded where used)."""
    if not _SCREEN.search(text):
        return []
    from .glsl_ast import available, parse

    if not available():
        return []
    found = []
    for node in parse(text, file).root.walk():
        if node.type == "number_literal" and _WHOLE.fullmatch(node.text):
            found.append((node.line, node.text))
        elif node.type == "preproc_arg" and node.parent is not None and node.parent.type != "preproc_call":
            found.extend((node.line, m.group(0)) for m in _SCREEN.finditer(node.text))
    return found


def float_suffix_note(text: str, file: str, version: Optional[int], es: bool) -> Optional[Message]:
    """The note for a file that compiled although it writes ``0.0f`` in a version without it."""
    versions = _without_f_versions(version, es)
    if versions is None:
        return None
    found = suffixed_literals(text, file)
    if not found:
        return None
    lines = sorted({line for line, _ in found})
    where = sayn("line {lines}", "lines {lines}", len(lines),
                 lines=", ".join(map(str, lines[:6])) + (", ..." if len(lines) > 6 else ""))
    example = found[0][1]
    more = sayn(" and {n} more number like it", " and {n} more numbers like it", len(found) - 1) if len(found) > 1 else ""
    return say(words.FLOAT_SUFFIX_NOTE, file=file, where=where, more=more, example=example,
               version=versions[0], since=versions[1], portable=portable(example))


def float_suffix_hint(code_line: str, version: Optional[int], es: bool) -> Optional[Message]:
    """For a compile error on ``code_line`` (its code part) of a version without the suffix."""
    versions = _without_f_versions(version, es)
    m = _SCREEN.search(code_line) if versions else None
    if m is None:
        return None
    return say(words.FLOAT_SUFFIX_HINT, example=m.group(0), version=versions[0], since=versions[1],
               portable=portable(m.group(0)))
