"""A float's f suffix in GLSL 1.10 / GLSL ES 1.00, read from the tree's tokens (io/glsl_portability.py)."""
from __future__ import annotations

import pytest

from grader.io.glsl_portability import float_suffix_note, suffixed_literals

TEXT = """/* 9.0f in a block comment */
#define K 2.5f
void main() {
    float x = 0.0f + 1.F + .5f + 3e2f; // 4.0f in a comment
    int y = 0x1f;
    gl_FragColor = vec4(x * K);
}
"""


def test_only_float_literals_of_the_code_count_macro_bodies_included():
    assert suffixed_literals(TEXT, "a.frag") == [(2, "2.5f"), (4, "0.0f"), (4, "1.F"), (4, ".5f"), (4, "3e2f")]
    assert suffixed_literals("void main() { gl_FragColor = vec4(0.0); } // 1.0f\n", "a.frag") == []


@pytest.mark.parametrize("version, es, said", [
    (None, False, "GLSL 1.10 (it came in GLSL 1.20)"), (110, False, "GLSL 1.10 (it came in GLSL 1.20)"),
    (100, True, "GLSL ES 1.00 (it came in GLSL ES 3.00)"), (120, False, None), (330, False, None), (300, True, None)])
def test_the_note_names_the_version_without_the_suffix_and_only_there(version, es, said):
    note = float_suffix_note(TEXT, "a.frag", version, es)
    if said is None:
        assert note is None
    else:
        note = note.english  # a message: its English words
        assert note.startswith("a.frag: 2.5f and 4 more numbers like it on lines 2, 4: the f suffix is not valid "
                               + said), note
        assert note.endswith("write 2.5 to be portable")
