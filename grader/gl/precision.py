"""GLSL ES precision qualifiers computed at full precision on every driver.

``mediump`` and ``lowp`` let a driver compute with less than 32-bit floats, and drivers
really differ: Mesa's llvmpipe lowers a GLSL ES shader's mediump to 16-bit floats in places
(1000.3 reads back as 1000.5), softpipe and desktop GPUs compute every precision at 32 bits.
A correct WebGL-style shader (``precision mediump float;`` is the usual first line) then
fails against the float32 reference on one machine and passes on another: the grading
machine's limit, not the student's mistake. So each ``mediump`` and ``lowp`` outside a
comment reaches the driver as ``highp``, on the line it was on.

A student's shader is the more forgiving for it in one respect: GLSL ES refuses to link a
uniform declared in both stages with different precisions, and after this both are highp.
"""
from __future__ import annotations

import re

from .defined import without_comments

_LOWER = re.compile(r"\b(?:mediump|lowp)\b")


def full_precision_text(text: str) -> str:
    """``text`` with every precision qualifier below highp made highp (lines keep their numbers)."""
    if "mediump" not in text and "lowp" not in text:
        return text
    code = without_comments(text)
    out, last = [], 0
    for m in _LOWER.finditer(code):
        out.append(text[last:m.start()])
        # mediump keeps its columns ("highp" and two spaces); lowp's line shifts by one
        out.append("highp  " if m.group() == "mediump" else "highp")
        last = m.end()
    out.append(text[last:])
    return "".join(out)
