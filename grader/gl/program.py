"""Compiling shader programs, with errors as data (stage, file, line, message).

Mesa reports ``0:LINE(COL): error: MESSAGE`` under a ``vertex_shader`` /
``fragment_shader`` heading; other drivers write ``ERROR: 0:LINE: MESSAGE``
or ``0(LINE) : error``.  Both are parsed so that a student sees the line of
their own file, not a raw driver log.
"""
from __future__ import annotations

import re
from dataclasses import dataclass, field

from ..model.result import Verdict
from ..model.shader import ShaderSource

_STAGE_HEADINGS = {"vertex_shader": "vertex", "fragment_shader": "fragment", "geometry_shader": "geometry"}
_LINE_PATTERNS = (
    re.compile(r"^\s*\d+:(?P<line>\d+)\((?P<col>\d+)\):\s*(?P<sev>error|warning):\s*(?P<msg>.*)$", re.I),
    re.compile(r"^\s*(?P<sev>ERROR|WARNING):\s*\d+:(?P<line>\d+):\s*(?P<msg>.*)$", re.I),
    re.compile(r"^\s*\d+\((?P<line>\d+)\)\s*:\s*(?P<sev>error|warning)\s*\w*:\s*(?P<msg>.*)$", re.I),
)


@dataclass
class ProgramBuildError(Exception):
    """Compiling or linking failed; ``verdicts`` are ready for the result."""

    kind: str  # "compile-error" or "link-error"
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
    lines = text.splitlines()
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
    ``sources`` maps stage to the text compiled, for the lines shown with each error.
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
                text = (sources or {}).get(stage or "")
                verdicts.append(
                    Verdict(
                        id="compile-error",
                        message=m.group("msg").strip(),
                        stage=stage,
                        file=file,
                        line=int(m.group("line")),
                        program=program,
                        source=source_excerpt(text, int(m.group("line"))) if text else (),
                    )
                )
                break
    return verdicts


def build_program(ctx, vertex: ShaderSource, fragment: ShaderSource, program: str | None = None):
    """Compile and link; raise ProgramBuildError with structured verdicts on failure."""
    import moderngl

    files = {"vertex": vertex.file, "fragment": fragment.file}
    try:
        return ctx.program(vertex_shader=vertex.text, fragment_shader=fragment.text)
    except moderngl.Error as exc:
        log = str(exc)
        if "Linker failed" in log or "link" in log.lower().split("\n", 1)[0]:
            lines = [ln.strip() for ln in log.splitlines()[1:]]
            # Drop the driver's headings ("Program", "=======") and empty lines.
            lines = [ln for ln in lines if ln and ln.strip("=") and ln.lower() != "program"]
            msg = " ".join(ln.removeprefix("error: ") for ln in lines) or "the vertex and fragment shaders do not link"
            raise ProgramBuildError(
                "link-error",
                [Verdict(id="link-error", message=msg, file=f"{vertex.file} + {fragment.file}", program=program)],
                log,
            ) from None
        verdicts = parse_compiler_log(log, files, program, {"vertex": vertex.text, "fragment": fragment.text})
        if not verdicts:  # a log format we do not know: keep it whole rather than lose it
            verdicts = [Verdict(id="compile-error", message=log.strip(), program=program)]
        raise ProgramBuildError("compile-error", verdicts, log) from None
