"""GLSL's undefined ``pow`` given one value on every driver, before the text reaches it.

GLSL leaves ``pow(x, y)`` undefined for x < 0, and for x = 0 with y <= 0, and drivers
really differ there. llvmpipe, like GPUs, computes exp2(y * log2(x)): NaN for x < 0, and
0 for x = 0 whatever y. softpipe calls C's ``powf``: (-0.5)^3 = -0.125, 0^0 = 1,
0^-2 = inf. A spot factor taken before its cone test is then a failing check on one
machine and a passing one on the other. So each call is made ``glgrade_pow``, which gives
the grading renderer's values: NaN for x < 0, 0 for x = 0, ``pow`` for x > 0. On llvmpipe
that is what ``pow`` already gives at run time, so the grade there is unchanged; only a
literal exponent 0 with x < 0, which llvmpipe's compiler folds to 1, is NaN now
(docs/oracles.md, "Across drivers").

Left as they are, because every driver already agrees on them:

- a call whose exponent is 1, 2 or 4 as a literal or a ``const float`` of the file:
  compilers turn it into products (``pow(d, 2.0)`` is d * d on llvmpipe and softpipe
  alike, negative d included);
- a call outside any function (a global constant's initialiser), which the compiler's
  front end folds the same way on every Mesa driver.

The helper is written on the line where the first function using it begins, so every
line keeps its number; a compile error naming ``glgrade_pow`` is read back as ``pow``
(``plain_names``). A text the scan cannot place the helper in safely (the first such
function inside an ``#if`` block) is handed over unchanged: the driver's own ``pow`` then.
"""
from __future__ import annotations

import re

HELPER = "glgrade_pow"
_CALL = re.compile(r"\bpow\s*\(")
_NUMBER = re.compile(r"^[+]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?(?:f|F|lf|LF)?$")
_LOWERED_EXPONENTS = {1.0, 2.0, 4.0}
_CONST = re.compile(r"\bconst\s+(?:(?:highp|mediump|lowp)\s+)?float\s+(\w+)\s*=\s*([^;,]+?)\s*;")
_HELPER_TEXT = (
    "float glgrade_pow(float glgrade_b, float glgrade_e) { if (glgrade_b < 0.0) { float glgrade_z = glgrade_b - glgrade_b; "
    "return glgrade_z / glgrade_z; } return glgrade_b == 0.0 ? 0.0 : pow(glgrade_b, glgrade_e); } "
    + " ".join(f"vec{n} glgrade_pow(vec{n} glgrade_b, vec{n} glgrade_e) {{ return vec{n}("
               + ", ".join(f"glgrade_pow(glgrade_b.{c}, glgrade_e.{c})" for c in "xyzw"[:n]) + "); }"
               for n in (2, 3, 4))
    + " ")


def defined_text(text: str) -> str:
    """``text`` with each ``pow`` that a driver may compute its own way made ``glgrade_pow``."""
    if "pow" not in text:
        return text
    code = _without_comments(text)
    layout = _Layout(code)
    lowered = {m.group(1) for m in _CONST.finditer(code) if _is_lowered(m.group(2), ())}
    wrapped = [m.start() for m in _CALL.finditer(code) if _needs_definition(code, m, layout, lowered)]
    if not wrapped:
        return text
    at = layout.helper_position(min(wrapped))
    if at is None:
        return text
    out, last = [], 0
    for pos in sorted(set(wrapped + [at])):
        out.append(text[last:pos])
        if pos == at:
            out.append(_HELPER_TEXT)
        if pos in wrapped:
            out.append("glgrade_")
        last = pos
    out.append(text[last:])
    return "".join(out)


def plain_names(log: str) -> str:
    """A driver's log with the helper's name read back as the student's ``pow``."""
    return log.replace(HELPER, "pow")


def _needs_definition(code: str, match: re.Match, layout: "_Layout", lowered: set[str]) -> bool:
    args = _arguments(code, match.end())
    if args is None or len(args) != 2:
        return False  # not a call glgrade can read: the compiler says what it is
    if layout.depth_at(match.start()) == 0 and not layout.in_directive(match.start()):
        return False  # a global initialiser
    exponent = args[1].strip()
    return not _is_lowered(exponent, lowered)


def _is_lowered(exponent: str, lowered) -> bool:
    if exponent in lowered:
        return True
    return bool(_NUMBER.match(exponent)) and float(exponent.rstrip("fFlL")) in _LOWERED_EXPONENTS


def _arguments(code: str, start: int) -> list[str] | None:
    """The top-level arguments of the call whose "(" ends just before ``start``."""
    end = _close(code, start)
    if end is None:
        return None
    args, depth, last = [], 0, start
    for i in range(start, end - 1):
        ch = code[i]
        if ch in "([":
            depth += 1
        elif ch in ")]":
            depth -= 1
        elif ch == "," and depth == 0:
            args.append(code[last:i])
            last = i + 1
    args.append(code[last:end - 1])
    return args


def _close(code: str, start: int) -> int | None:
    """The index just past the ")" that closes the "(" before ``start``; None if unclosed."""
    depth = 1
    for i in range(start, len(code)):
        if code[i] in "([":
            depth += 1
        elif code[i] in ")]":
            depth -= 1
            if depth == 0:
                return i + 1
        elif code[i] in ";{}":
            return None
    return None


def _without_comments(text: str) -> str:
    """``text`` with every comment's characters blanked, newlines kept, so positions hold."""
    out = list(text)
    i, n = 0, len(text)
    while i < n:
        if text.startswith("//", i):
            j = text.find("\n", i)
            j = n if j < 0 else j
        elif text.startswith("/*", i):
            j = text.find("*/", i + 2)
            j = n if j < 0 else j + 2
        else:
            i += 1
            continue
        for k in range(i, j):
            if out[k] != "\n":
                out[k] = " "
        i = j
    return "".join(out)


class _Layout:
    """Brace depth, preprocessor lines and conditionals of a comment-free text."""

    def __init__(self, code: str):
        self.code = code
        self.depth = [0] * (len(code) + 1)
        self.directive = [False] * (len(code) + 1)
        self.conditional = [0] * (len(code) + 1)
        self.functions: list[tuple[int, int]] = []  # (declaration start, index after its closing brace)
        depth = conditional = 0
        boundary = 0  # where the current top-level declaration may begin
        opened = None
        pos = 0
        for line in code.splitlines(keepends=True):
            stripped = line.lstrip()
            if stripped.startswith("#") or (pos > 0 and self.directive[pos - 1] and code[pos - 2:pos] == "\\\n"):
                word = re.match(r"#\s*(\w+)", stripped)
                if word and word.group(1) in ("if", "ifdef", "ifndef"):
                    conditional += 1
                elif word and word.group(1) == "endif":
                    conditional = max(conditional - 1, 0)
                for k in range(pos, pos + len(line)):
                    self.directive[k], self.depth[k], self.conditional[k] = True, depth, conditional
                pos += len(line)
                if depth == 0:
                    boundary = pos
                continue
            for k, ch in enumerate(line, pos):
                self.depth[k], self.conditional[k] = depth, conditional
                if ch == "{":
                    if depth == 0:
                        before = code[boundary:k].rstrip()
                        opened = (boundary, before.endswith(")"))
                    depth += 1
                elif ch == "}":
                    depth = max(depth - 1, 0)
                    if depth == 0:
                        if opened and opened[1]:
                            self.functions.append((opened[0], k + 1))
                        opened = None
                        boundary = k + 1
                elif ch == ";" and depth == 0:
                    boundary = k + 1
            pos += len(line)

    def depth_at(self, i: int) -> int:
        return self.depth[i]

    def in_directive(self, i: int) -> bool:
        return self.directive[i]

    def helper_position(self, first_use: int) -> int | None:
        """Where the helper goes: the first function ending after ``first_use``, at its first character."""
        for start, end in self.functions:
            if end > first_use:
                at = start
                while at < len(self.code) and self.code[at].isspace():
                    at += 1
                return at if self.conditional[at] == 0 else None
        return None
