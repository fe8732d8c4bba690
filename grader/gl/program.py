"""Compiling shader programs, with errors as data (stage, file, line, message).

Mesa reports ``0:LINE(COL): error: MESSAGE`` under a ``vertex_shader`` /
``fragment_shader`` heading; other drivers write ``ERROR: 0:LINE: MESSAGE``
or ``0(LINE) : error``.  Both are parsed so that a student sees the line of
their own file, not a raw driver log.  Every message passes through
``printable``: a ``#error`` line may carry terminal escape codes.

``#include``: moderngl resolves ``#include "name"`` itself, from a table on
the context, anywhere in a line (comments and ``#if 0`` blocks included),
and raises KeyError for a name it does not know.  A submission is graded as
the files the lab names, each compiled on its own, so the text is handed to
the driver unresolved (``# include``, which moderngl leaves alone and Mesa
reads as the same directive): a live ``#include`` becomes the driver's
compile error with its line, a commented-out one costs nothing, and no
include table is shared between submissions.
"""
from __future__ import annotations

import functools
import re
import unicodedata
from dataclasses import dataclass, field

from ..model.message import Message, say, verbatim
from ..model.result import Verdict
from ..model.shader import ShaderSource
from ..model.text import printable
from ..model.verdicts import VerdictKind
from .defined import defined_text, plain_names
from .precision import full_precision_text

_STAGE_HEADINGS = {"vertex_shader": "vertex", "fragment_shader": "fragment", "geometry_shader": "geometry"}
# moderngl's include trigger; "# include" is the same directive to the GLSL preprocessor.
_MODERNGL_INCLUDE = re.compile(r"#(?=include)")
_INCLUDE_NOT_FOUND = re.compile(r'include\s*["<](?P<name>[^">]*)[">]\s*not found', re.I)
_LINE_PATTERNS = (
    # Mesa; its preprocessor says "preprocessor error:" (a BOM, #error, a bad directive).
    re.compile(r"^\s*\d+:(?P<line>\d+)\((?P<col>\d+)\):\s*(?:preprocessor\s+)?(?P<sev>error|warning):\s*(?P<msg>.*)$",
               re.I),
    re.compile(r"^\s*(?P<sev>ERROR|WARNING):\s*\d+:(?P<line>\d+):\s*(?P<msg>.*)$", re.I),
    re.compile(r"^\s*\d+\((?P<line>\d+)\)\s*:\s*(?P<sev>error|warning)\s*\w*:\s*(?P<msg>.*)$", re.I),
)


@dataclass
class ProgramBuildError(Exception):
    """Compiling or linking failed; ``verdicts`` are ready for the result."""

    kind: VerdictKind  # COMPILE_ERROR or LINK_ERROR
    verdicts: list[Verdict] = field(default_factory=list)
    log: str = ""

    def __str__(self) -> str:
        return "; ".join(v.message for v in self.verdicts) or self.log


# A source line shown in a report is cut at this length (a minified shader is one long line).
EXCERPT_COLUMNS = 160


def _printable(text: str) -> str:
    """Control characters (an escape sequence in a student's file) shown as \\xNN, never sent raw."""
    out = "".join(ch if ch.isprintable() or ch == "\t" else f"\\x{ord(ch):02x}" for ch in text.rstrip())
    return out if len(out) <= EXCERPT_COLUMNS else out[:EXCERPT_COLUMNS - 1] + "…"


def source_excerpt(text: str, line: int) -> tuple[tuple[int, str], ...]:
    """((number, text), ...): the code line before ``line`` (skipping blank lines) and ``line`` itself.

    Mesa reports some errors at the token after the mistake, which is often the next
    line (a missing semicolon), so the line before is shown too.
    """
    lines = _split_lines(text, True)
    if not 1 <= line <= len(lines):
        return ()
    shown = [line]
    before = line - 1
    while before >= 1 and not lines[before - 1].strip():
        before -= 1
    if before >= 1:
        shown.insert(0, before)
    return tuple((n, _printable(lines[n - 1])) for n in shown)


def parse_compiler_log(log: str, files: dict[str, str], program: str | None = None,
                       sources: dict[str, str] | None = None) -> list[Verdict]:
    """Turn a driver's compile log into one Verdict per error line.

    ``files`` maps stage ("vertex"/"fragment") to the file name shown to the student;
    ``sources`` maps stage to the text compiled, for the lines shown with each error
    and for hints about the line an error names.
    """
    verdicts: list[Verdict] = []
    stage = None
    for raw in log.splitlines():
        line = raw.strip()
        if line in _STAGE_HEADINGS:
            stage = _STAGE_HEADINGS[line]
            continue
        for pat in _LINE_PATTERNS:
            m = pat.match(line)
            if m and m.group("sev").lower() == "error":
                file = files.get(stage or "", None)
                line_no = int(m.group("line"))
                text = (sources or {}).get(stage or "")
                # The compiler's own words, as the driver prints them (escaped), in what glgrade adds.
                message = verbatim(printable(m.group("msg").strip()))
                if text:
                    text, line_no, renumbered = _file_line(text, line_no)
                    if renumbered:  # said before the hints: they name the file's own line
                        message = say("{message} ({renumbered})", message=message, renumbered=renumbered)
                message = _explain(message, text, line_no) if line_no is not None else message
                kind = VerdictKind.COMPILE_ERROR
                unsupported = _UNSUPPORTED_VERSION.search(m.group("msg"))
                if unsupported and unsupported.group("asked") in GLSL_VERSIONS:
                    # valid GLSL this renderer does not compile: the grading machine's limit, not the student's
                    kind = VerdictKind.GRADER_FAILED
                    message = say("{message} (GLSL {asked} is a version of GLSL that the OpenGL renderer grading "
                                  "here does not compile: the grading machine's limit, not a mistake in your shader)",
                                  message=message, asked=unsupported.group("asked"))
                verdicts.append(
                    Verdict(
                        id=kind,
                        message=message,
                        stage=stage,
                        file=file,
                        line=line_no,
                        program=program,
                        source=source_excerpt(text, line_no) if text and line_no is not None else (),
                    )
                )
                break
    return verdicts


_VERSION = re.compile(r"^\s*#\s*version\s+(\d+)(?:\s+(es|core|compatibility))?\s*$", re.M)
_LINE_DIRECTIVE = re.compile(r"^\s*#\s*line\b(?P<rest>.*)$")
_LINE_NUMBER = re.compile(r"^\s+(?P<n>\d+)(?:\s+\d+)?\s*(?://.*|/\*.*\*/\s*)?$")


def _file_line(text: str, reported: int) -> tuple[str, int | None, object]:
    """(the file's own text, the file's line the compiler's ``reported`` line is, what to add to
    the message) for a compiled ``text``, which may start with prepare_sources' ES_PREFIX.

    A ``#line N`` directive renumbers the lines after it, and the compiler reports the
    renumbered line (``#line 2147483647`` made an error on the next line "line
    2147483650"); the file's own line is found by numbering the lines as the compiler does
    (Mesa: after ``#line N`` the next line is N, or N + 1 for desktop GLSL before 3.30, as
    those versions' specifications say).  None when it cannot be told (a macro as the
    number, or no line has that number): then no line of the file is shown."""
    own, lines, skip, first, numbers = _numbering(text)
    if numbers is None:
        return own, reported, None  # numbered as the file is (our prefix numbers the file's lines from 1)
    numbered = numbers.get(reported, ())
    # Renumbered lines can share a number (#line 1 twice); an error is on a line with code.
    code = [i for i in numbered if lines[i - 1].strip() and not lines[i - 1].lstrip().startswith("#")] or numbered
    if len(code) != 1:
        which = (say("which line of the file that is cannot be told") if not code else
                 say("lines {lines} of the file all have that number", lines=", ".join(str(i - skip) for i in code)))
        return own, None, say("line {reported} as numbered by the #line directive on line {first}; {which}",
                              reported=reported, first=first, which=which)
    return own, code[0] - skip, say("the compiler says line {reported}, as the #line directive on line {first} "
                                    "renumbers the lines", reported=reported, first=first)


# A log names many lines of the same text (12,000 errors in one file): the text is numbered
# once, not once per error, which made a long log quadratic in the file's length.
@functools.lru_cache(maxsize=8)
def _numbering(text: str) -> tuple[str, tuple[str, ...], int, int, dict[int, list[int]] | None]:
    """(the file's own text, the compiled text's lines, how many of them are our prefix, the
    file's line of its first ``#line`` directive, {number the compiler gives: [lines of the
    compiled text]}); the last is None when no directive renumbers the lines."""
    from ..model.interface import ES_PREFIX

    ours = text.startswith(ES_PREFIX)
    own = text[len(ES_PREFIX):] if ours else text
    lines = tuple(text.split("\n"))
    skip = ES_PREFIX.count("\n") if ours else 0  # our prefix's lines, not the file's
    directives = [i for i, ln in enumerate(lines, start=1) if i > skip and _LINE_DIRECTIVE.match(ln)]
    if not directives:
        return own, lines, skip, 0, None
    v = _VERSION.search(text)
    version, es = (int(v.group(1)), v.group(2) == "es" or v.group(1) == "100") if v else (110, False)
    after = 0 if es or version >= 330 else 1
    number, numbers = 1, {}
    for i, ln in enumerate(lines, start=1):
        if i > skip:
            numbers.setdefault(number, []).append(i)
        directive = _LINE_DIRECTIVE.match(ln)
        if directive:
            n = _LINE_NUMBER.match(directive.group("rest"))
            if n is None:  # #line MACRO: the numbering after it is the preprocessor's to know
                break
            number = int(n.group("n")) + after
        else:
            number += 1
    return own, lines, skip, directives[0] - skip, numbers


@functools.lru_cache(maxsize=8)
def _split_lines(text: str, universal: bool) -> tuple[str, ...]:
    """``text``'s lines, split once per text however many errors name them (``universal``:
    str.splitlines' line ends, else only newlines, as the compiler counts)."""
    return tuple(text.splitlines() if universal else text.split("\n"))


def _explain(message: Message, source: str | None, line_no: int) -> Message:
    """The driver's message, plus what it cannot say: an unsupported #include, or a
    character GLSL does not allow outside comments on the line it complains about."""
    said = message.english
    inc = _INCLUDE_NOT_FOUND.search(said)
    if inc:
        return say('#include "{name}" is not supported: each shader file the lab names is compiled on its own, so '
                   'put that code into this file', name=inc.group("name"))
    if source is None or said.startswith("#error"):  # the student's own words, reported as they are
        return message
    lines = _split_lines(source, False)
    if not 1 <= line_no <= len(lines):
        return message
    if _INT_TO_FLOAT.search(said) and _INT_LITERAL.search(_code_part(lines[line_no - 1])):
        return say("{message} ({hint})", message=message, hint=_INT_TO_FLOAT_HINT)
    # Imported on a compile error only: whoever imports this module for its exceptions (the
    # CLI process does) must not pay for the model's NumPy.
    from ..io.glsl_portability import float_suffix_hint
    from ..model.interface import glsl_version

    suffix = float_suffix_hint(_code_part(lines[line_no - 1]), *glsl_version(source))
    if suffix is not None:  # a strict driver's refusal of 0.0f in GLSL 1.10 (Mesa takes it)
        return say("{message} ({hint})", message=message, hint=suffix)
    odd = next((ch for ch in _code_part(lines[line_no - 1]) if not (" " <= ch <= "~" or ch in "\t\r\f\v")), None)
    if odd is None:
        return message
    name = unicodedata.name(odd, None) or say("a control character")
    return say("{message} (line {line} contains {char}, U+{code} {name}; GLSL allows only ASCII characters outside "
               "comments)", message=message, line=line_no, char=_show(odd), code=format(ord(odd), "04X"), name=name)


# Mesa: "GLSL 4.50 is not supported. Supported versions are: 1.10, ..., 3.30, 1.00 ES, and 3.00 ES"
# (softpipe's OpenGL 3.3; a 4.60 shader on llvmpipe's 4.5).
_UNSUPPORTED_VERSION = re.compile(r"GLSL (?P<asked>\d\.\d\d(?: ES)?) is not supported\. Supported versions are")
GLSL_VERSIONS = frozenset({"1.10", "1.20", "1.30", "1.40", "1.50", "3.30", "4.00", "4.10", "4.20", "4.30", "4.40",
                           "4.50", "4.60", "1.00 ES", "3.00 ES", "3.10 ES", "3.20 ES"})

# Mesa is strict where some drivers (NVIDIA's) are lenient: GLSL 1.10 and GLSL ES convert no
# int to a float implicitly, so vec4 * 2, float x = 1 and pow(x, 2) are invalid there.  The
# verdict stands (the program is invalid GLSL); the student is told why it ran at home.
_INT_TO_FLOAT = re.compile(r"could not implicitly convert operands|initializer of type int cannot be assigned to "
                           r"variable of type (float|vec)|no matching function for call to `\w+\([^)]*\bint\b")
_INT_LITERAL = re.compile(r"(?<![\w.])\d+(?![\w.])")
_INT_TO_FLOAT_HINT = say("GLSL 1.10 and GLSL ES convert no int to a float implicitly: some drivers accept it "
                         "anyway, but it is invalid GLSL there; write the number as a float, 2.0 for 2, or float(n) "
                         "for an int variable")


def _show(ch: str):
    return printable(repr(ch)) if ch.isprintable() else say("an invisible character")


def _code_part(line: str) -> str:
    """The line without a ``//`` comment (block comments spanning lines are rare in the cases this serves)."""
    return re.sub(r"/\*.*?\*/", " ", line.split("//", 1)[0])


def driver_text(text: str) -> str:
    """Shader text as the driver gets it: moderngl's own #include handling disarmed, GLSL's
    undefined built-in values given one value on every driver (gl/defined.py), and GLSL ES's
    lower precisions computed at full precision (gl/precision.py)."""
    return full_precision_text(defined_text(_MODERNGL_INCLUDE.sub("# ", text)))


def build_program(ctx, vertex: ShaderSource, fragment: ShaderSource, program: str | None = None):
    """Compile and link; raise ProgramBuildError with structured verdicts on failure."""
    import moderngl

    files = {"vertex": vertex.file, "fragment": fragment.file}
    sources = {"vertex": vertex.text, "fragment": fragment.text}
    try:
        return ctx.program(vertex_shader=driver_text(vertex.text), fragment_shader=driver_text(fragment.text))
    except KeyError as exc:  # moderngl's include table, should a form slip past driver_text
        raise ProgramBuildError(VerdictKind.COMPILE_ERROR, [Verdict(
            VerdictKind.COMPILE_ERROR, say("#include is not supported ({name}): each shader file the lab names is "
                                           "compiled on its own", name=printable(str(exc.args[0] if exc.args else exc))),
            program=program)]) from None
    except moderngl.Error as exc:
        log = plain_names(str(exc))
        if "Linker failed" in log or "link" in log.lower().split("\n", 1)[0]:
            lines = [ln.strip() for ln in log.splitlines()[1:]]
            # Drop the driver's headings ("Program", "=======") and empty lines.
            lines = [ln for ln in lines if ln and ln.strip("=") and ln.lower() != "program"]
            driver = printable(" ".join(ln.removeprefix("error: ") for ln in lines))
            msg = verbatim(driver) if driver else say("the vertex and fragment shaders do not link")
            raise ProgramBuildError(
                VerdictKind.LINK_ERROR,
                [Verdict(id=VerdictKind.LINK_ERROR, message=msg, file=f"{vertex.file} + {fragment.file}", program=program)],
                log,
            ) from None
        verdicts = parse_compiler_log(log, files, program, sources)
        if not verdicts:  # a log format we do not know: keep it whole rather than lose it
            verdicts = [Verdict(id=VerdictKind.COMPILE_ERROR, message=printable(log.strip()), program=program)]
        raise ProgramBuildError(VerdictKind.COMPILE_ERROR, verdicts, log) from None
