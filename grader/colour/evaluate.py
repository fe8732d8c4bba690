"""Running the student's colour functions on the GPU (or llvmpipe).

For each function the grader builds its own small fragment shader::

    #version 330 core
    #line 1 1                 <- the student's colour.glsl, numbered from 1
    ... colour.glsl ...
    #line 1000000 0           <- the grader's code, numbered from GRADER_LINE
    layout(location = 0) out vec4 glgrade_output;
    uniform sampler2D glgrade_input;
    void main() { glgrade_output = <the function applied to texelFetch(...)>; }

and draws one full-screen triangle into an RGBA32F target the size of the
input texture (one grid point per pixel).  The ``#line`` directives make the
compiler report errors by the student's own line numbers.  Errors are told
apart by *line number* (grader code from GRADER_LINE on), not by the source
string number: Mesa 22 reports some expression errors inside the student's
code with source string 0 (its parser does not carry the source number into
the locations of multi-token rules), while the line numbers are right.
tests/colour/test_evaluate.py checks both on the running driver.

Whether colour.glsl compiles at all is decided once, on a *file program*
whose main calls nothing; then each function's own program can only fail
because of that function (missing, another signature, a helper only
declared).  A ``#version`` line the student wrote anyway is blanked (kept as
an empty line so that the numbering holds).
"""
from __future__ import annotations

import re
from dataclasses import dataclass, field
from typing import Optional

import numpy as np

from ..gl.program import ProgramBuildError, build_program
from ..gl.texel_pass import TexelPass
from ..model.message import say
from ..model.shader import ShaderSource
from ..model.result import Verdict
from ..model.text import printable
from ..model.verdicts import VerdictKind

STUDENT_FILE = "colour.glsl"
STUDENT_SOURCE = 1
GRADER_SOURCE = 0


@dataclass(frozen=True)
class Signature:
    name: str
    returns: str  # "float", "vec3" or "vec4"
    argument: str  # parameter name shown to students

    @property
    def components(self) -> int:
        return {"float": 1, "vec3": 3, "vec4": 4}[self.returns]

    @property
    def declaration(self) -> str:
        return f"{self.returns} {self.name}(vec3 {self.argument})"

    def call(self, arg: str) -> str:
        c = f"{self.name}({arg})"
        if self.returns == "float":
            return f"vec4({c}, 0.0, 0.0, 0.0)"
        if self.returns == "vec3":
            return f"vec4({c}, 0.0)"
        return c


SIGNATURES = {
    s.name: s
    for s in (
        Signature("luminance", "float", "rgb"),
        Signature("rgb_to_cmy", "vec3", "rgb"),
        Signature("rgb_to_cmyk", "vec4", "rgb"),
        Signature("rgb_to_hls", "vec3", "rgb"),
        Signature("hls_to_rgb", "vec3", "hls"),
        Signature("srgb_to_linear", "vec3", "c"),
        Signature("linear_to_srgb", "vec3", "c"),
        Signature("linear_rgb_to_xyz", "vec3", "rgb"),
        Signature("xyz_to_xyY", "vec3", "XYZ"),
    )
}

VERTEX_SHADER = """#version 330 core
// One triangle covering the viewport: (-1,-1), (3,-1), (-1,3).
void main() {
    vec2 p = vec2(float((gl_VertexID << 1) & 2), float(gl_VertexID & 2));
    gl_Position = vec4(p * 2.0 - 1.0, 0.0, 1.0);
}
"""

GRADER_LINE = 1_000_000  # the grader's code is numbered from here (a 256 KB file has fewer lines)

_MAIN = """layout(location = 0) out vec4 glgrade_output;
uniform sampler2D glgrade_input;
void main() {
    vec3 glgrade_x = texelFetch(glgrade_input, ivec2(gl_FragCoord.xy), 0).xyz;
    glgrade_output = %s;
}
"""
_VERSION = re.compile(r"^[ \t]*#[ \t]*version\b.*$", re.M)
# Error lines: Mesa "1:4(2): error: ..." (also "preprocessor error"), others
# "ERROR: 1:4: ..." and "1(4) : error C0000: ...".
_ERROR_LINES = (
    re.compile(r"^\s*(?P<src>\d+):(?P<line>\d+)\(\d+\):\s*(?:preprocessor\s+)?error:\s*(?P<msg>.*)$", re.I),
    re.compile(r"^\s*ERROR:\s*(?P<src>\d+):(?P<line>\d+):\s*(?P<msg>.*)$", re.I),
    re.compile(r"^\s*(?P<src>\d+)\((?P<line>\d+)\)\s*:\s*error\s*\w*:\s*(?P<msg>.*)$", re.I),
)


def student_body(student_text: str) -> str:
    body = _VERSION.sub("", student_text)
    return body if body.endswith("\n") else body + "\n"


def fragment_shader(student_text: str, function: str | None) -> str:
    """The grader's test shader for ``function`` around colour.glsl (``None``: a main that calls nothing)."""
    call = SIGNATURES[function].call("glgrade_x") if function else "vec4(glgrade_x, 0.0)"
    return (
        "#version 330 core\n"
        f"#line 1 {STUDENT_SOURCE}\n" + student_body(student_text)
        + f"#line {GRADER_LINE} {GRADER_SOURCE}\n" + _MAIN % call
    )


@dataclass
class LogError:
    line: Optional[int]
    message: str


def parse_errors(log: str) -> list[LogError]:
    out = []
    for raw in log.splitlines():
        for pat in _ERROR_LINES:
            m = pat.match(raw)
            if m:
                out.append(LogError(int(m.group("line")), printable(m.group("msg").strip())))  # #error may carry escapes
                break
    return out


@dataclass
class BuildFailure:
    """Why a test program did not build.

    ``kind``: "student" (colour.glsl itself does not compile; ``verdicts``
    point into it) or "missing" (this function is not there, has another
    signature, or calls something only declared).
    """

    kind: str
    message: object  # a message (model/message.py) or the compiler's own text
    verdicts: list[Verdict] = field(default_factory=list)
    log: str = ""


def _file_verdict(message: str, line: Optional[int]) -> Verdict:
    return Verdict(id=VerdictKind.COMPILE_ERROR, message=message, stage="fragment", file=STUDENT_FILE, line=line)


def classify_file_error(exc: ProgramBuildError, student_text: str) -> BuildFailure:
    """colour.glsl did not build on its own (the file program): verdicts with its line numbers."""
    n_lines = max(1, student_body(student_text).count("\n"))
    verdicts: list[Verdict] = []
    if exc.kind == VerdictKind.LINK_ERROR:
        m = re.search(r"unresolved reference to function [`'\"]?(\w+)", exc.log)
        body = " ".join(v.message for v in exc.verdicts).strip()
        msg = say("colour.glsl declares `{name}` but does not define it", name=m.group(1)) if m else \
            say("colour.glsl does not link: {log}", log=body)
        verdicts.append(Verdict(id=VerdictKind.LINK_ERROR, message=msg, stage="fragment", file=STUDENT_FILE))
    grader_errors = []
    for e in parse_errors(exc.log):
        if e.line is not None and e.line >= GRADER_LINE:
            grader_errors.append(e.message)
        else:
            verdicts.append(_file_verdict(e.message, min(e.line, n_lines) if e.line is not None else None))
    # Errors in the grader's own lines are consequences of something in colour.glsl:
    # name the cause once instead of listing the compiler's follow-up errors.
    if grader_errors:
        text = " ".join(grader_errors)
        if "main" in text and ("redefin" in text or "redeclar" in text):
            verdicts.append(_file_verdict(say("colour.glsl must not define main(): the grader's own test shaders "
                                              "provide it"), None))
        elif "glgrade_" in text:
            verdicts.append(_file_verdict(say("colour.glsl must not use names starting with glgrade_ (the grader's "
                                              "own)"), None))
        elif any("syntax error" in m for m in grader_errors) and not verdicts:
            msg = say("colour.glsl ends inside a definition (is a closing brace missing?): {log}", log=grader_errors[0])
            verdicts.append(_file_verdict(msg, n_lines))
        elif not verdicts:
            verdicts.append(_file_verdict(grader_errors[0], None))
    if not verdicts:  # a log format we do not know: keep it whole rather than lose it
        verdicts.append(_file_verdict(exc.log.strip(), None))
    return BuildFailure("student", say("colour.glsl did not compile"), verdicts, exc.log)


def classify_function_error(exc: ProgramBuildError, function: str) -> BuildFailure:
    """The file compiles, but the test program of ``function`` does not: the function is missing or differs."""
    sig = SIGNATURES[function]
    m = re.search(r"unresolved reference to function [`'\"]?(\w+)", exc.log)
    if m:
        missing = m.group(1)
        what = f"`{sig.declaration}`" if missing == function else say("`{missing}` (which {function} calls)",
                                                                       missing=missing, function=function)
        return BuildFailure("missing", say("colour.glsl declares but does not define {what}.", what=what),
                            log=exc.log)
    errors = [e.message for e in parse_errors(exc.log)]
    first = errors[0] if errors else " ".join(v.message for v in exc.verdicts).strip()
    if first.endswith(":") and len(errors) > 1:  # "no matching function ...; candidates are:" + the candidate
        first = f"{first} {errors[1]}"
    return BuildFailure(
        "missing",
        say("colour.glsl has no `{declaration}`: it is missing or has another signature (the compiler says: {log}).",
            declaration=sig.declaration, log=first),
        log=exc.log,
    )


class FunctionEvaluator:
    """Builds test programs and evaluates them on (N, 3) float32 inputs; owns its GL objects
    (the programs here, the pass's in gl/texel_pass.py)."""

    def __init__(self, ctx):
        self.ctx = ctx
        self._pass = TexelPass(ctx)
        self._programs: list = []

    def build(self, student_text: str, function: str | None, file: str = STUDENT_FILE):
        """Compile and link the test program of ``function`` (``None``: the file program);
        raises ProgramBuildError."""
        vs = ShaderSource("vertex", VERTEX_SHADER, "glgrade-colour.vert")
        fs = ShaderSource("fragment", fragment_shader(student_text, function), file)
        prog = build_program(self.ctx, vs, fs, program=function or "colour")
        self._programs.append(prog)
        return prog

    def run(self, program, function: str, inputs: np.ndarray) -> np.ndarray:
        """(N, C) float32 outputs of the function for the (N, 3) inputs (any leading shape)."""
        return self._pass.run(program, inputs, SIGNATURES[function].components, "glgrade_input")

    def discard(self, program) -> None:
        """Release one program built here (and its vertex array) before the rest: the repair
        search builds a program for every edit it tries."""
        self._pass.forget(program)
        if program in self._programs:
            self._programs.remove(program)
        program.release()

    def evaluate(self, student_text: str, function: str, inputs: np.ndarray) -> np.ndarray:
        return self.run(self.build(student_text, function), function, inputs)

    def release(self) -> None:
        self._pass.release()
        for p in self._programs:
            p.release()
        self._programs.clear()
