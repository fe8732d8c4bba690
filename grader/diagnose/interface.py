"""The two stages' declared interfaces, read from the GLSL text.

Mesa links a fragment input that no vertex output matches (or one the vertex
shader declares but never assigns) without a word, and the input then reads
as zero or garbage: ``vNormal`` read, ``vNorm`` written, and every lit pixel
goes dark for a reason no picture shows.  The names are read from the
declarations here, after comments are removed; the driver's introspection
does not list varyings outside transform feedback.

The reading is conservative: an input counts as written when the vertex
shader mentions its name anywhere but its declaration (an assignment, an
``out`` argument, a macro), so a finding is only made when the name is not
there at all.  Interface blocks are matched by block name, as GLSL does.
"""
from __future__ import annotations

import re
from dataclasses import dataclass

_COMMENTS = re.compile(r"//[^\n]*|/\*.*?\*/", re.S)
_QUALIFIERS = r"(?:(?:flat|smooth|noperspective|centroid|sample|invariant|precise|highp|mediump|lowp)\s+)*"
_LAYOUT = r"(?:layout\s*\([^)]*\)\s*)?"
# "in vec3 a, b[2];" at global scope (also with interpolation qualifiers, layout, "varying")
_DECL = re.compile(
    r"(?:^|[;}\n])\s*" + _LAYOUT + _QUALIFIERS + r"(?P<dir>in|out|varying|attribute)\s+" + _QUALIFIERS
    + r"(?P<type>[A-Za-z_]\w*)\s+(?P<names>[A-Za-z_]\w*(?:\s*\[[^\]]*\])?(?:\s*,\s*[A-Za-z_]\w*(?:\s*\[[^\]]*\])?)*)\s*;"
)
_BLOCK = re.compile(r"(?:^|[;}\n])\s*" + _LAYOUT + r"(?P<dir>in|out)\s+(?P<block>[A-Za-z_]\w*)\s*\{(?P<body>[^}]*)\}\s*(?P<inst>[A-Za-z_]\w*)?")


def strip_comments(text: str) -> str:
    return _COMMENTS.sub(lambda m: " " if m.group(0).startswith("/*") else "", text)


@dataclass(frozen=True)
class Variable:
    name: str
    type: str  # "vec3", or "block" for an interface block


@dataclass(frozen=True)
class StageInterface:
    inputs: tuple[Variable, ...]
    outputs: tuple[Variable, ...]
    code: str  # the text without comments


def stage_interface(text: str, stage: str) -> StageInterface:
    """``stage`` is "vertex" or "fragment"; ``varying`` counts as out (vertex) or in (fragment)."""
    code = strip_comments(text)
    ins, outs = [], []
    for m in _DECL.finditer(code):
        direction = m.group("dir")
        if direction == "varying":
            direction = "out" if stage == "vertex" else "in"
        elif direction == "attribute":
            direction = "in"
        for raw in m.group("names").split(","):
            name = raw.split("[")[0].strip()
            (ins if direction == "in" else outs).append(Variable(name, m.group("type")))
    for m in _BLOCK.finditer(code):
        (ins if m.group("dir") == "in" else outs).append(Variable(m.group("block"), "block"))
    return StageInterface(tuple(ins), tuple(outs), code)


def _mentions(code: str, name: str) -> int:
    return len(re.findall(r"(?<![\w.])" + re.escape(name) + r"(?!\w)", code))


def unwritten_inputs(vertex_text: str, fragment_text: str) -> list[dict]:
    """Fragment inputs the fragment shader uses and the vertex shader never writes.

    Each is ``{"name", "type", "declared_in_vertex"}``; ``declared_in_vertex`` is
    True when the vertex shader declares the output but never assigns it.  Names
    that macros could build (``##``) make the reading unsure: then nothing is said.
    """
    vs = stage_interface(vertex_text, "vertex")
    fs = stage_interface(fragment_text, "fragment")
    if "##" in vs.code:
        return []
    out_names = {v.name for v in vs.outputs}
    found = []
    for var in fs.inputs:
        if var.type == "block" or var.name.startswith("gl_"):
            continue  # blocks: members are matched by the linker, which reports mismatches
        used = _mentions(fs.code, var.name) > 1  # more than its declaration
        if not used:
            continue
        if var.name not in out_names:
            found.append({"name": var.name, "type": var.type, "declared_in_vertex": False})
        elif _mentions(vs.code, var.name) <= 1:
            found.append({"name": var.name, "type": var.type, "declared_in_vertex": True})
    return found


def unread_outputs_like(vertex_text: str, fragment_text: str, name: str) -> list[str]:
    """Vertex outputs that no fragment input reads and that look like ``name`` (vNorm for vNormal)."""
    vs = stage_interface(vertex_text, "vertex")
    read = {v.name for v in stage_interface(fragment_text, "fragment").inputs}
    low = name.lower()
    out = []
    for v in vs.outputs:
        o = v.name.lower()
        if v.name not in read and (o in low or low in o or _common_prefix(o, low) >= 3):
            out.append(v.name)
    return out


def _common_prefix(a: str, b: str) -> int:
    n = 0
    for x, y in zip(a, b):
        if x != y:
            break
        n += 1
    return n


def unwritten_outputs(fragment_text: str) -> list[dict]:
    """Fragment outputs that the shader never mentions beyond their declaration."""
    fs = stage_interface(fragment_text, "fragment")
    if "##" in fs.code:
        return []
    return [{"name": v.name, "type": v.type} for v in fs.outputs
            if v.type != "block" and _mentions(fs.code, v.name) <= 1]


def fragment_outputs(fragment_text: str) -> tuple[Variable, ...]:
    """The fragment shader's declared outputs (what it writes to the colour buffer)."""
    return stage_interface(fragment_text, "fragment").outputs
