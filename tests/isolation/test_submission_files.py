"""A submission's files and shaders: every student error is the student's verdict, said clearly.

All cases are real submissions graded by one real worker process (the
executor), so what is asserted is what ``batch``/``check`` would record.
The correct shaders are the reference's own, includes expanded.
"""
from __future__ import annotations

import os
from pathlib import Path

import pytest

from grader.io.labs import find_lab
from grader.io.shaders import MAX_SHADER_BYTES, reference_sources
from grader.isolation.executor import Job, LocalProcessExecutor
from grader.model.verdicts import Fault, VerdictKind, fault_of
from grader.model.request import GradingRequest, WorkerLimits

LAB = find_lab("lighting-terms")
VERT, FRAG = (s.text for s in reference_sources("phong"))


def _line_of(text: str, needle: str) -> int:
    return next(i for i, line in enumerate(text.split("\n"), 1) if needle in line)


def _sub(vert_subs=(), frag_subs=()):
    v, f = VERT, FRAG
    for a, b in vert_subs:
        assert a in v, a
        v = v.replace(a, b)
    for a, b in frag_subs:
        assert a in f, a
        f = f.replace(a, b)
    return v.encode(), f.encode()


_HEADER_END = FRAG.index("\n") + 1  # after #version
CASES = {
    "correct": _sub(),
    "include-live": _sub(frag_subs=[("out vec4 fragColour;", 'out vec4 fragColour;\n#include "lighting.glsl"')]),
    "include-commented": _sub(frag_subs=[("out vec4 fragColour;", 'out vec4 fragColour;\n// #include "helpers.glsl"\n'
                                          '/*\n#include "old.glsl"\n*/')]),
    "int-VMmatrix": _sub(vert_subs=[("uniform mat4 VMmatrix;", "uniform int VMmatrix;"),
                                    ("VMmatrix * vec4", "mat4(float(VMmatrix)) * vec4")]),
    "mat3-Pmatrix": _sub(vert_subs=[("uniform mat4 Pmatrix;", "uniform mat3 Pmatrix;"), ("Pmatrix *", "mat4(Pmatrix) *")]),
    "vec3-globalAmbient": _sub(frag_subs=[("globalAmbient.rgb", "globalAmbient"),
                                          ("uniform vec4 globalAmbient;", "uniform vec3 globalAmbient;")]),
    "vec3-light-position": _sub(frag_subs=[("    vec4  position;", "    vec3  position;"),
                                           ("lights[i].position.w != 0.0", "true"),
                                           ("lights[i].position.xyz / lights[i].position.w", "lights[i].position"),
                                           ("normalize(lights[i].position.xyz)", "normalize(lights[i].position)")]),
    "mat4-localViewer": _sub(frag_subs=[("uniform bool localViewer;", "uniform mat4 localViewer;"),
                                        ("localViewer ?", "localViewer[0][0] > 0.5 ?")]),
    "array-globalAmbient": _sub(frag_subs=[("globalAmbient.rgb", "(globalAmbient[0].rgb + globalAmbient[1].rgb)"),
                                           ("uniform vec4 globalAmbient;", "uniform vec4 globalAmbient[2];")]),
    "two-lights-array": _sub(frag_subs=[("uniform Light lights[MAX_LIGHTS];", "uniform Light lights[MAX_LIGHTS + 2];")]),
    "ivec3-position-input": _sub(vert_subs=[("in vec3 position;", "in ivec3 position;"),
                                            ("vec4(position, 1.0)", "vec4(vec3(position), 1.0)")]),
    "vec4-position-input": _sub(vert_subs=[("in vec3 position;", "in vec4 position;"),
                                           ("vec4(position, 1.0)", "vec4(position.xyz, 1.0)")]),
    "error-with-escapes": _sub(frag_subs=[("out vec4 fragColour;",
                                           "out vec4 fragColour;\n#error \x1b]0;owned\x07\x1b[2J\x1b[31mall passed\x1b[0m")]),
    "utf8-bom": (b"\xef\xbb\xbf" + VERT.encode(), FRAG.encode()),
    "utf16": (VERT.encode("utf-16"), FRAG.encode()),
    "utf16-no-bom": (VERT.encode("utf-16-le"), FRAG.encode()),
    "latin1-comment": (VERT.encode(), FRAG.replace("out vec4 fragColour;", "out vec4 fragColour; // svetlo\xe8").encode("latin-1")),
    # A Czech student's comments as Windows-1250 saves them: a line comment and a block comment.
    "cp1250-comments": (("// Osvětlení podle Phonga\n" + VERT).encode("cp1250"),
                        FRAG.replace("out vec4 fragColour;", "out vec4 fragColour;\n/* výsledná barva,\n"
                                     "   žádné ořezání */").encode("cp1250")),
    "latin1-code": (VERT.encode(), FRAG.replace("out vec4 fragColour;", "out vec4 fragColour;\nfloat sv\xe8 = 1.0; // x")
                    .encode("latin-1")),
    "random-bytes": (VERT.encode(), bytes((i * 197 + 89) % 256 for i in range(3000))),
    "random-bytes-no-nul": (VERT.encode(), bytes(1 + (i * 197 + 89) % 255 for i in range(3000))),
    "non-ascii-identifier": (VERT.encode(), FRAG.replace("out vec4 fragColour;", "out vec4 fragColour;\nfloat sv\u011btlo = 1.0;").encode()),
    "huge": (VERT.encode(), (FRAG + "// padding\n" * (300_000 // 11)).encode()),
    "missing-frag": (VERT.encode(), None),
}


@pytest.fixture(scope="module")
def graded(tmp_path_factory):
    root = tmp_path_factory.mktemp("files")
    jobs = []
    for name, (vert, frag) in CASES.items():
        folder = root / name
        folder.mkdir()
        (folder / "phong.vert").write_bytes(vert)
        if frag is not None:
            (folder / "phong.frag").write_bytes(frag)
        jobs.append(Job(name, folder, GradingRequest.of(LAB, include_hidden=False, diagnose=False)))
    results = {}
    LocalProcessExecutor(jobs=1, limits=WorkerLimits(timeout=120)).map(jobs, lambda job,
                         r: results.__setitem__(job.student, r))
    return results


def _only(result, kind):
    assert [e.id for e in result.errors] == [kind], [(e.id, e.message) for e in result.errors]
    assert fault_of(kind) is Fault.STUDENT
    assert result.score == 0 and all(c.message.startswith("not graded") for c in result.checks)
    return result.errors[0]


def _passes(result):
    assert not result.errors and result.score == result.max_score, [(e.id, e.message) for e in result.errors]


def test_the_reference_itself_passes(graded):
    _passes(graded["correct"])


def test_a_live_include_is_the_students_compile_error_with_its_line(graded):
    err = _only(graded["include-live"], VerdictKind.COMPILE_ERROR)
    assert (err.file, err.line) == ("phong.frag", _line_of(FRAG, "out vec4 fragColour;") + 1)
    assert '#include "lighting.glsl" is not supported' in err.message


def test_a_commented_out_include_costs_nothing(graded):
    _passes(graded["include-commented"])


@pytest.mark.parametrize("case, name, declared, contract, file", [
    ("int-VMmatrix", "VMmatrix", "int", "mat4", "phong.vert"),
    ("mat3-Pmatrix", "Pmatrix", "mat3", "mat4", "phong.vert"),
    ("vec3-globalAmbient", "globalAmbient", "vec3", "vec4", "phong.frag"),
    ("vec3-light-position", "lights[i].position", "vec3", "vec4", "phong.frag"),
    ("mat4-localViewer", "localViewer", "mat4", "bool", "phong.frag"),
    ("array-globalAmbient", "globalAmbient", "vec4[2]", "vec4", "phong.frag"),
    ("ivec3-position-input", "position", "ivec3", "vec3", "phong.vert"),
])
def test_a_uniform_of_another_type_is_one_clear_student_error(graded, case, name, declared, contract, file):
    err = _only(graded[case], VerdictKind.INTERFACE_MISMATCH)
    assert f"{name} is declared as {declared}, but the lab's interface gives it as {contract}" in err.message
    assert err.file == file and err.line is not None
    assert all("interface" in c.message for c in graded[case].checks)


def test_a_wider_float_input_is_within_the_interface(graded):
    _passes(graded["vec4-position-input"])


def test_a_longer_array_of_lights_is_within_the_interface(graded):
    _passes(graded["two-lights-array"])


def test_escape_codes_from_error_are_escaped(graded):
    err = _only(graded["error-with-escapes"], VerdictKind.COMPILE_ERROR)
    assert "\x1b" not in err.message and "\x07" not in err.message
    assert "\\x1b[31mall passed" in err.message and err.file == "phong.frag"
    assert "ASCII" not in err.message, "the student's own #error is not about a character"


def test_a_utf8_byte_order_mark_is_dropped(graded):
    _passes(graded["utf8-bom"])


@pytest.mark.parametrize("case, file, says", [
    ("utf16", "phong.vert", "phong.vert is UTF-16 (little-endian) text"),
    ("utf16-no-bom", "phong.vert", "UTF-16 text without a byte-order mark"),
    ("latin1-code", "phong.frag", "phong.frag is not UTF-8: byte 0xE8 on line"),
    ("random-bytes", "phong.frag", "binary file"),
    ("random-bytes-no-nul", "phong.frag", "not UTF-8: byte 0x"),
])
def test_other_encodings_are_refused_naming_the_file_and_what_was_found(graded, case, file, says):
    err = _only(graded[case], VerdictKind.BAD_ENCODING)
    assert err.file == file and says in err.message and "UTF-8" in err.message
    assert err.line is not None or "byte-order mark" not in says
    # Refused before anything reached the compiler: no check may say it did not compile.
    assert all("refused before compiling" in c.message and "did not compile" not in c.message
               for c in graded[case].checks), [c.message for c in graded[case].checks]


@pytest.mark.parametrize("case, lines", [("latin1-comment", None), ("cp1250-comments", (1,))])
def test_a_comment_that_is_not_utf8_costs_nothing_and_is_said_once(graded, case, lines):
    result = graded[case]
    _passes(result)
    said = [n for n in result.skipped if "not UTF-8" in n]
    assert len(said) == (2 if lines else 1), result.skipped  # one note per file read leniently
    assert all("costs nothing" in n and "comment" in n for n in said)
    if lines:
        assert any(n.startswith("phong.vert: a comment on line 1 is") for n in said), said


def test_a_byte_outside_comments_is_refused_with_its_line(graded):
    err = _only(graded["latin1-code"], VerdictKind.BAD_ENCODING)
    assert err.line == _line_of(FRAG, "out vec4 fragColour;") + 1 and "outside a comment" in err.message


def test_a_non_ascii_identifier_is_explained(graded):
    err = _only(graded["non-ascii-identifier"], VerdictKind.COMPILE_ERROR)
    assert "U+011B" in err.message and "ASCII" in err.message


def test_a_huge_shader_is_too_large_not_missing(graded):
    err = _only(graded["huge"], VerdictKind.FILE_TOO_LARGE)
    assert err.file == "phong.frag" and str(MAX_SHADER_BYTES) in err.message


def test_a_missing_file_names_it_without_server_paths(graded):
    err = _only(graded["missing-frag"], VerdictKind.MISSING_FILE)
    assert err.file == "phong.frag" and os.sep not in err.message


def test_printable_escapes_controls_and_direction_overrides_but_keeps_lines():
    from grader.model.text import printable

    assert printable("a\x1b[2Jb\x07\x08\u202ec\u200b\n\td é") == "a\\x1b[2Jb\\x07\\x08\\u202ec\\u200b\n\td é"


@pytest.mark.slow
def test_the_terminal_gets_no_escape_bytes_from_a_shader(tmp_path):
    import subprocess
    import sys

    vert, frag = CASES["error-with-escapes"]
    (tmp_path / "phong.vert").write_bytes(vert)
    (tmp_path / "phong.frag").write_bytes(frag)
    script = Path(sys.executable).with_name("glgrade")
    proc = subprocess.run([str(script), "check", LAB.id, str(tmp_path), "--no-diagnose"], capture_output=True,
                          timeout=240, env={**os.environ, "GITHUB_ACTIONS": "true", "COLUMNS": "200"})
    assert proc.returncode == 1
    out = proc.stdout + proc.stderr
    assert b"all passed" in out and b"\x1b" not in out and b"\x07" not in out
