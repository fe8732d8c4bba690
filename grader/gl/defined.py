"""GLSL's undefined built-in values given one value on every driver, before the text reaches it.

GLSL leaves some built-ins undefined for some arguments, and drivers really differ there:
``pow(x, y)`` for x < 0 (llvmpipe, like GPUs, NaN; softpipe C's powf, (-0.5)^3 = -0.125)
and for x = 0 (0, or 1 for 0^0), ``smoothstep(e0, e1, x)`` for e0 = e1 (0, or 1 where x >
e0). A spot factor taken before its cone test is then a failing check on one machine and a
passing one on the other. So each such call inside a function is made ``glgrade_<name>``
(``BUILTINS``: one entry per built-in), which gives the grading renderer's values where GLSL
gives none and the built-in's own everywhere else. On llvmpipe that is what the built-in
already gives at run time, so the grade there is unchanged; only a literal pow exponent 0
with x < 0, which llvmpipe's compiler folds to 1, is NaN now (docs/oracles.md, "Across
drivers").

Left as they are, because every driver already agrees on them:

- a pow whose exponent is 1, 2 or 4 as a literal or a ``const float`` of the file:
  compilers turn it into products (``pow(d, 2.0)`` is d * d on llvmpipe and softpipe
  alike, negative d included);
- a call outside any function (a global constant's initialiser), which the compiler's
  front end folds the same way on every Mesa driver.

The helpers are written on the line where the first function using one begins, so every
line keeps its number; a compile error naming a helper is read back with the built-in's
name (``plain_names``). A text the scan cannot place the helpers in safely (the first such
function inside an ``#if`` block) is handed over unchanged: the driver's own built-ins then.
"""
from __future__ import annotations

import re
from dataclasses import dataclass
from typing import Callable

_NUMBER = re.compile(r"^[+]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?(?:f|F|lf|LF)?$")
_LOWERED_EXPONENTS = {1.0, 2.0, 4.0}
_CONST = re.compile(r"\bconst\s+(?:(?:highp|mediump|lowp)\s+)?float\s+(\w+)\s*=\s*([^;,]+?)\s*;")
PREFIX = "glgrade_"  # of each helper's name: glgrade_pow for pow
_DOUBLES = re.compile(r"\b(?:double|dvec[234])\b")


def _vector_forms(name: str, params: str, scalar_call: str) -> str:
    """The vec2-vec4 overloads of a float helper, component by component."""
    out = []
    for n in (2, 3, 4):
        args = params.format(t=f"vec{n}")
        parts = ", ".join(scalar_call.format(c=c) for c in "xyzw"[:n])
        out.append(f"vec{n} {name}({args}) {{ return vec{n}({parts}); }}")
    return " ".join(out)


@dataclass(frozen=True)
class UndefinedBuiltin:
    """A built-in whose value GLSL leaves undefined for some arguments, where drivers differ.

    ``helper`` is GLSL on one line defining ``glgrade_<name>`` for every overload the
    built-in has in float types, with the grading renderer's (llvmpipe's) values where GLSL
    gives none; ``wraps(args, code, lowered)`` says whether a call needs it at all."""

    name: str
    arity: int
    helper: str
    wraps: Callable[[list[str], str, set[str]], bool]

    @property
    def defined_name(self) -> str:
        return PREFIX + self.name


# pow(x, y): undefined for x < 0, and for x = 0 with y <= 0. llvmpipe, like GPUs, computes
# exp2(y * log2(x)): NaN for x < 0, 0 for x = 0 whatever y; softpipe calls C's powf:
# (-0.5)^3 = -0.125, 0^0 = 1, 0^-2 = inf. Exponents 1, 2 and 4 (a literal or a const float)
# every compiler turns into products, negative bases included: those calls stay.
POW = UndefinedBuiltin(
    "pow", 2,
    "float glgrade_pow(float glgrade_b, float glgrade_e) { if (glgrade_b < 0.0) { float glgrade_z = glgrade_b - glgrade_b; "
    "return glgrade_z / glgrade_z; } return glgrade_b == 0.0 ? 0.0 : pow(glgrade_b, glgrade_e); } "
    + _vector_forms("glgrade_pow", "{t} glgrade_b, {t} glgrade_e", "glgrade_pow(glgrade_b.{c}, glgrade_e.{c})"),
    lambda args, code, lowered: not _is_lowered(args[1].strip(), lowered))

# smoothstep(e0, e1, x): undefined for e0 >= e1. Both drivers follow the formula for e0 > e1
# (a mirrored ramp, which courses use on purpose: smoothstep(outer, inner, cos)); at
# e0 == e1, a division by zero, llvmpipe gives 0 and softpipe 1 where x > e0. Calls in a
# text that uses doubles stay, so that no dvec overload goes missing.
SMOOTHSTEP = UndefinedBuiltin(
    "smoothstep", 3,
    "float glgrade_smoothstep(float glgrade_e0, float glgrade_e1, float glgrade_x) { return glgrade_e0 == glgrade_e1 ? 0.0 "
    ": smoothstep(glgrade_e0, glgrade_e1, glgrade_x); } "
    + _vector_forms("glgrade_smoothstep", "{t} glgrade_e0, {t} glgrade_e1, {t} glgrade_x",
                    "glgrade_smoothstep(glgrade_e0.{c}, glgrade_e1.{c}, glgrade_x.{c})") + " "
    + " ".join(f"vec{n} glgrade_smoothstep(float glgrade_e0, float glgrade_e1, vec{n} glgrade_x) {{ return "
               f"glgrade_e0 == glgrade_e1 ? vec{n}(0.0) : smoothstep(glgrade_e0, glgrade_e1, glgrade_x); }}"
               for n in (2, 3, 4)),
    lambda args, code, lowered: not _DOUBLES.search(code))

BUILTINS = (POW, SMOOTHSTEP)
_CALLS = {b.name: re.compile(rf"\b{b.name}\s*\(") for b in BUILTINS}


def defined_text(text: str) -> str:
    """``text`` with each call a driver may compute its own way made its ``glgrade_`` helper."""
    if not any(b.name in text for b in BUILTINS):
        return text
    code = without_comments(text)
    layout = _Layout(code)
    lowered = {m.group(1) for m in _CONST.finditer(code) if _is_lowered(m.group(2), ())}
    wrapped: dict[int, UndefinedBuiltin] = {}
    for builtin in BUILTINS:
        for m in _CALLS[builtin.name].finditer(code):
            if _needs_definition(code, m, layout, lowered, builtin):
                wrapped[m.start()] = builtin
    if not wrapped:
        return text
    at = layout.helper_position(min(wrapped))
    if at is None:
        return text
    helpers = "".join(b.helper + " " for b in BUILTINS if b in wrapped.values())
    out, last = [], 0
    for pos in sorted(set(wrapped) | {at}):
        out.append(text[last:pos])
        if pos == at:
            out.append(helpers)
        if pos in wrapped:
            out.append(PREFIX)
        last = pos
    out.append(text[last:])
    return "".join(out)


def plain_names(log: str) -> str:
    """A driver's log with the helpers' names read back as the student's built-ins."""
    for builtin in BUILTINS:
        log = log.replace(builtin.defined_name, builtin.name)
    return log


def _needs_definition(code: str, match: re.Match, layout: "_Layout", lowered: set[str],
                      builtin: UndefinedBuiltin) -> bool:
    args = _arguments(code, match.end())
    if args is None or len(args) != builtin.arity:
        return False  # not a call glgrade can read: the compiler says what it is
    if layout.depth_at(match.start()) == 0 and not layout.in_directive(match.start()):
        return False  # a global initialiser: Mesa's front end folds it alike on every driver
    return builtin.wraps(args, code, lowered)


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


# A comment, leftmost first: a line comment up to its newline, a block comment through its
# "*/" (or to the end of an unclosed one).  GLSL has no string literals to skip.
_COMMENT = re.compile(r"//[^\n]*|/\*.*?(?:\*/|\Z)", re.S)


def without_comments(text: str) -> str:
    """``text`` with every comment's characters blanked, newlines kept, so positions hold."""
    return _COMMENT.sub(lambda m: re.sub(r"[^\n]", " ", m.group()), text)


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
