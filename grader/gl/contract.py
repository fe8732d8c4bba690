"""A compiled program's uniforms and attributes checked against the lab's interface.

glgrade uploads each quantity as the type the interface gives it (``mat4
VMmatrix``, ``vec4 globalAmbient``, a ``vec4`` light position, ...).  A
student who declares one with another type (``uniform int VMmatrix``,
``uniform mat3 Pmatrix``, ``vec3 position`` in their Light struct) wrote a
program that cannot receive it: that is the student's error, named with the
uniform, the declared type and the interface's type, not an upload that
fails inside the grader.

The contract is read from the reference programs themselves (the interface
is what the references declare, docs: the shader-interface contract), as
the active uniforms and attributes of every reference program a lab uses.
Names are compared per struct member with the array index taken out
(``lights[3].position`` is ``lights[].position``).  Only names the contract
has are checked: a name the student adds is never bound and stays zero, and
a name the student leaves out is fine.  A uniform array is checked for its
element type and its length (``uniform vec4 globalAmbient[2]`` cannot take
the one vec4 glgrade uploads); an array of structs (``lights``) is checked
per member, since a compiler reports each element's members on their own
and only the elements used.  A
vertex input may be a wider float vector than the interface's (``in vec4
position`` is filled with w = 1).
"""
from __future__ import annotations

import re
from dataclasses import dataclass
from typing import Iterable, Mapping

from ..model.result import Verdict
from ..model.shader import ShaderSource
from ..model.text import printable
from ..model.verdicts import VerdictKind

# GLenum -> GLSL type name (OpenGL 4.5 core, table 7.3), the types a uniform or input can have.
GL_TYPES = {
    0x1404: "int", 0x1405: "uint", 0x1406: "float", 0x140A: "double",
    0x8B50: "vec2", 0x8B51: "vec3", 0x8B52: "vec4",
    0x8B53: "ivec2", 0x8B54: "ivec3", 0x8B55: "ivec4",
    0x8B56: "bool", 0x8B57: "bvec2", 0x8B58: "bvec3", 0x8B59: "bvec4",
    0x8B5A: "mat2", 0x8B5B: "mat3", 0x8B5C: "mat4",
    0x8B65: "mat2x3", 0x8B66: "mat2x4", 0x8B67: "mat3x2", 0x8B68: "mat3x4", 0x8B69: "mat4x2", 0x8B6A: "mat4x3",
    0x8DC6: "uvec2", 0x8DC7: "uvec3", 0x8DC8: "uvec4",
    0x8FFC: "dvec2", 0x8FFD: "dvec3", 0x8FFE: "dvec4",
    0x8F46: "dmat2", 0x8F47: "dmat3", 0x8F48: "dmat4",
    0x8B5D: "sampler1D", 0x8B5E: "sampler2D", 0x8B5F: "sampler3D", 0x8B60: "samplerCube",
}
_INDEX = re.compile(r"\[\d+\]")


def type_name(gl_type: int) -> str:
    return GL_TYPES.get(int(gl_type), f"GL type 0x{int(gl_type):04X}")


@dataclass(frozen=True)
class Declared:
    """One uniform or input as a linked program reports it."""

    name: str  # the program's name, "lights[2].position", "VMmatrix"
    key: str  # the contract's name, "lights[].position"
    kind: str  # "uniform" or "input"
    type: str  # GLSL type name
    array_length: int


def declared(program) -> list[Declared]:
    """The active uniforms and vertex inputs of a moderngl program."""
    import moderngl

    out = []
    for name in program:
        member = program[name]
        if isinstance(member, moderngl.Uniform):
            kind = "uniform"
        elif isinstance(member, moderngl.Attribute):
            kind = "input"
        else:  # uniform blocks, varyings, subroutines: not part of the interface
            continue
        base = name[:-3] if name.endswith("[0]") else name  # GL names an array uniform "x[0]"
        out.append(Declared(base, _INDEX.sub("[]", base), kind, type_name(member.gl_type), int(member.array_length)))
    return out


@dataclass(frozen=True)
class Contract:
    """What the interface gives each name: (kind, key) -> (type, array length)."""

    entries: Mapping[tuple[str, str], tuple[str, int]]

    @classmethod
    def from_programs(cls, programs: Iterable, leave_out: Iterable[str] = ()) -> "Contract":
        """The union of the reference programs' interfaces, minus names the lab does not provide."""
        skip = set(leave_out)
        entries: dict[tuple[str, str], tuple[str, int]] = {}
        for program in programs:
            for d in declared(program):
                if d.key not in skip:
                    entries.setdefault((d.kind, d.key), (d.type, d.array_length))
        return cls(entries)


def interface_mismatches(program, contract: Contract, sources: Iterable[ShaderSource],
                         program_name: str | None = None) -> list[Verdict]:
    """One INTERFACE_MISMATCH verdict per contract name the program declares differently."""
    sources = list(sources)
    seen: set[tuple[str, str]] = set()
    verdicts = []
    for d in declared(program):
        want = contract.entries.get((d.kind, d.key))
        if want is None or (d.kind, d.key) in seen:
            continue
        want_type, want_len = want
        if _accepts(d, want_type) and d.array_length == want_len:
            continue
        seen.add((d.kind, d.key))
        got = d.type + (f"[{d.array_length}]" if d.array_length > 1 else "")
        wanted = want_type + (f"[{want_len}]" if want_len > 1 else "")
        shown = d.key.replace("[]", "[i]")
        where, line = _declaration(sources, d)
        what = "uniform" if d.kind == "uniform" else "input"
        verdicts.append(Verdict(
            VerdictKind.INTERFACE_MISMATCH,
            printable(f"{what} {shown} is declared as {got}, but the lab's interface gives it as {wanted}: "
                      f"declare it as `{wanted.split('[')[0]} {shown.split('.')[-1].split('[')[0]}`"
                      + (" in the struct" if "." in shown else "")),
            stage=where.stage if where else None, file=where.file if where else None, line=line,
            program=program_name,
        ))
    return verdicts


def _accepts(d: Declared, want_type: str) -> bool:
    """Uniforms: the very type.  Inputs: a float vector at least as wide (GL fills a
    vec4 input from three floats with w = 1)."""
    if d.type == want_type:
        return True
    widths = {"float": 1, "vec2": 2, "vec3": 3, "vec4": 4}
    return d.kind == "input" and want_type in widths and widths.get(d.type, 0) >= widths[want_type]


def _declaration(sources: list[ShaderSource], d: Declared):
    """The source and line that declare ``d`` (for a struct member, the struct's uniform)."""
    top = d.key.split(".")[0].split("[")[0]
    keyword = "uniform" if d.kind == "uniform" else "in"
    pattern = re.compile(rf"\b{keyword}\b[^;]*?\b{re.escape(top)}\b")
    stages = [s for s in sources if d.kind == "uniform" or s.stage == "vertex"]
    for src in stages:
        for i, text in enumerate(src.text.split("\n"), start=1):
            if pattern.search(text.split("//", 1)[0]):
                return src, i
    return (stages[0], None) if len(stages) == 1 else (None, None)


def build_checked_program(ctx, vertex: ShaderSource, fragment: ShaderSource, contract: Contract,
                          program: str | None = None):
    """Compile and link, then check the interface; ProgramBuildError (compile, link or
    interface-mismatch verdicts) when the program cannot be drawn as the lab's."""
    from .program import ProgramBuildError, build_program

    from ..io.glsl_declarations import read_declarations
    from .outputs import output_mismatches

    built = build_program(ctx, vertex, fragment, program=program)
    outputs = [d.name.split("[")[0] for d in read_declarations(fragment.text, fragment.file, "fragment").items
               if d.storage == "output"]
    mismatches = interface_mismatches(built, contract, (vertex, fragment), program) + output_mismatches(
        built, fragment, outputs, program)
    if mismatches:
        built.release()
        raise ProgramBuildError(VerdictKind.INTERFACE_MISMATCH, mismatches)
    return built
