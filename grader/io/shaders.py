"""Shader files -> sources: the references (with their includes and optional
mutations applied) and a student's submission."""
from __future__ import annotations

import os
import re
from pathlib import Path
from typing import Iterable, Optional

from ..model.message import NOTHING, Message, say, sayn
from ..model.errors import SubmissionFileError
from ..model.scene import MAX_LIGHTS
from ..model.shader import Patch, ShaderSource
from ..model.spots import spot_fades_glsl
from ..model.verdicts import VerdictKind
from .locations import reference_dirs

_INCLUDE = re.compile(r'^[ \t]*#include[ \t]+"(?P<name>[^"]+)"[ \t]*$', re.M)
# Student files larger than this are refused before they reach the compiler.
MAX_SHADER_BYTES = 256 * 1024


class PatchError(ValueError):
    pass


def _expand(name: str, texts: dict[str, str], depth: int = 0) -> str:
    if depth > 8:
        raise ValueError(f"#include nested too deeply in {name}")
    return _INCLUDE.sub(lambda m: _expand(m.group("name"), texts, depth + 1), texts[name])


def reference_texts(base: Optional[Path] = None) -> dict[str, str]:
    """Reference file name -> text: from ``base``, or the built-in references overlaid
    by a course's reference_shaders/ (a course file of the same name replaces the built-in)."""
    texts: dict[str, str] = {}
    for folder in ([base] if base else reversed(reference_dirs())):
        texts.update({p.name: p.read_text(encoding="utf-8") for p in sorted(folder.glob("*"))
                      if p.suffix in (".vert", ".frag", ".glsl")})
    return texts


def apply_patches(texts: dict[str, str], patches: Iterable[Patch]) -> dict[str, str]:
    out = dict(texts)
    for p in patches:
        if p.file not in out:
            raise PatchError(f"patch names unknown reference file {p.file!r}")
        n = out[p.file].count(p.find)
        if n != p.count:
            raise PatchError(f"{p.file}: expected {p.count} occurrence(s) of {p.find!r}, found {n}")
        out[p.file] = out[p.file].replace(p.find, p.replace)
    return out


def reference_sources(
    name: str, patches: Iterable[Patch] = (), texts: Optional[dict[str, str]] = None, fades: bool = True
) -> tuple[ShaderSource, ShaderSource]:
    """The reference program ``name`` (phong, gouraud, flat), includes expanded.  ``fades``: as
    grading draws it, with the courses' spot fades; without, as a submission copies it (a
    student's program given glgrade's own fade uniforms would read what no interface sets)."""
    texts = apply_patches(texts if texts is not None else reference_texts(), patches)
    stage = _with_fades if fades else (lambda text: text)
    return (
        ShaderSource("vertex", stage(_expand(f"{name}.vert", texts)), f"{name}.vert"),
        ShaderSource("fragment", stage(_expand(f"{name}.frag", texts)), f"{name}.frag"),
    )


_SPOT_FADE_USE = re.compile(r"\bSPOT_FADE\(")


def _with_fades(text: str) -> str:
    """A reference stage that draws spots, given every registered fall-off (model/spots.py)
    after its #version line; #line keeps its own line numbers.  Written here, not in
    lighting.glsl, so that the registry is the one place a model is added, and a copy of
    lighting.glsl (a correct submission) stays OpenGL's equation."""
    if not _SPOT_FADE_USE.search(text):
        return text
    first, _, rest = text.partition("\n")
    return f"{first}\n{spot_fades_glsl(MAX_LIGHTS)}#line 2\n{rest}"


def read_student_file(folder: Path, name: str) -> str:
    """The text of one submitted shader file, or SubmissionFileError saying what is wrong with it."""
    return read_student_file_noted(folder, name)[0]


def read_student_file_noted(folder: Path, name: str) -> tuple[str, Optional[str]]:
    """read_student_file, and the note to give the student when a comment was read leniently."""
    path = Path(folder) / name
    if not path.is_file():
        raise SubmissionFileError(VerdictKind.MISSING_FILE, name,
                                  say("the submission has no {file}{what}", file=name, what=_not_a_file(path)))
    size = path.stat().st_size
    if size > MAX_SHADER_BYTES:
        raise SubmissionFileError(VerdictKind.FILE_TOO_LARGE, name,
                                  say("{file} has {size} bytes, more than the {limit} a shader may have", file=name,
                                      size=size, limit=MAX_SHADER_BYTES))
    return decode_shader_noted(path.read_bytes(), name)


def _not_a_file(path: Path) -> Message:
    """What is at ``path`` instead of a shader file (a folder, a dangling symlink, a pipe), as the
    end of "the submission has no phong.frag"; nothing when nothing is there."""
    import stat

    try:
        st = os.lstat(path)
    except OSError:
        return NOTHING
    if stat.S_ISDIR(st.st_mode):
        return say(" file: {name} is a folder", name=path.name)
    if stat.S_ISLNK(st.st_mode):
        return say(" file: {name} is a symlink to nothing readable", name=path.name)
    what = say("a named pipe (FIFO)") if stat.S_ISFIFO(st.st_mode) else \
        say("a socket") if stat.S_ISSOCK(st.st_mode) else say("a device")
    return say(" file: {name} is {what}, not a regular file", name=path.name, what=what)


# Byte-order marks of encodings a shader cannot be in, longest first (UTF-32 LE starts like UTF-16 LE).
_FOREIGN_BOMS = ((b"\xff\xfe\x00\x00", "UTF-32 (little-endian)"), (b"\x00\x00\xfe\xff", "UTF-32 (big-endian)"),
                 (b"\xff\xfe", "UTF-16 (little-endian)"), (b"\xfe\xff", "UTF-16 (big-endian)"))
_SAVE_AS = say("save it as UTF-8 (or plain ASCII) text; GLSL is ASCII outside comments")
# A GLSL comment: // to the end of the line, /* to */ (an unclosed one runs to the end, as the
# compiler reads it).  GLSL has no string literals, so nothing else can hide a "//".
_COMMENT = re.compile(r"//[^\n]*|/\*.*?(?:\*/|\Z)", re.S)
_ESCAPED = re.compile("[\udc80-\udcff]")  # a byte that is not UTF-8, as errors="surrogateescape" keeps it


def decode_shader(data: bytes, name: str) -> str:
    """decode_shader_noted's text (for callers that show no notes: the text is the same)."""
    return decode_shader_noted(data, name)[0]


def decode_shader_noted(data: bytes, name: str) -> tuple[str, Optional[str]]:
    """GLSL text from a file's bytes, and a note for the student (None: nothing to say).

    UTF-8, a UTF-8 byte-order mark dropped (it means nothing to GLSL, and Mesa
    would report it as an unexplained preprocessor error).  Bytes that are not
    UTF-8 *inside comments* cost nothing: a comment is never compiled, and
    students write theirs in their own language, often saved as Windows-1250 or
    Latin-1 by an editor that was never asked.  They are read as U+FFFD (what
    the byte meant is not guessed: no one reads it) and the note says so once.
    The code itself stays strict: a byte that is not UTF-8 outside a comment
    refuses the file, with its line.

    Other encodings are refused with what was found: a UTF-16/32 mark, NUL bytes
    (UTF-16 without a mark, or a binary file).
    """
    if data.startswith(b"\xef\xbb\xbf"):
        data = data[3:]
    for bom, encoding in _FOREIGN_BOMS:
        if data.startswith(bom):
            raise SubmissionFileError(VerdictKind.BAD_ENCODING, name, say("{file} is {encoding} text; {save}",
                                                                          file=name, encoding=encoding, save=_SAVE_AS))
    if b"\x00" in data:
        nul = data.index(b"\x00")
        line = data.count(b"\n", 0, nul) + 1
        what = say("UTF-16 text without a byte-order mark") if _looks_utf16(data) else say("a binary file, not text")
        raise SubmissionFileError(VerdictKind.BAD_ENCODING, name,
                                  say("{file} contains NUL bytes (the first on line {line}): it looks like {what}; "
                                      "{save}", file=name, line=line, what=what, save=_SAVE_AS), line)
    try:
        return data.decode("utf-8"), None
    except UnicodeDecodeError:
        pass
    text = data.decode("utf-8", errors="surrogateescape")
    # Control bytes, or a third of the bytes high, is no text (a comment in Czech has a few
    # per cent of accented letters, and the code around it none).
    controls = sum(b < 0x20 and b not in b"\t\n\r\f\v" for b in data) / max(1, len(data))
    binary = controls > 0.02 or sum(b >= 0x80 for b in data) / max(1, len(data)) > 0.3
    comments = [m.span() for m in _COMMENT.finditer(text)] if not binary else []
    outside = next((m for m in _ESCAPED.finditer(text)
                    if not any(a <= m.start() < b for a, b in comments)), None)
    if outside is not None or binary:
        at = (outside or _ESCAPED.search(text)).start()
        line = text.count("\n", 0, at) + 1
        bad = f"{ord(text[at]) - 0xDC00:02X}"
        if binary:
            what = say("it looks like a binary file, not text")
        else:
            what = say("outside a comment, where GLSL allows only ASCII; perhaps Windows-1250/1252 or Latin-1 text")
        raise SubmissionFileError(VerdictKind.BAD_ENCODING, name,
                                  say("{file} is not UTF-8: byte 0x{byte} on line {line} ({what}); {save}", file=name,
                                      byte=bad, line=line, what=what, save=_SAVE_AS), line)
    lines = sorted({text.count("\n", 0, m.start()) + 1 for m in _ESCAPED.finditer(text)})
    first = f"{ord(_ESCAPED.search(text).group(0)) - 0xDC00:02X}"
    shown = ", ".join(map(str, lines[:5])) + (", ..." if len(lines) > 5 else "")
    many = len(lines) > 1
    note = sayn("{name}: a comment on line {lines} is not UTF-8 (byte 0x{byte}: perhaps Windows-1250/1252 or "
                "Latin-1); comments are not compiled, so this costs nothing (the code itself is UTF-8)",
                "{name}: comments on lines {lines} are not UTF-8 (byte 0x{byte}: perhaps Windows-1250/1252 or "
                "Latin-1); comments are not compiled, so this costs nothing (the code itself is UTF-8)",
                len(lines), name=name, lines=shown, byte=first)
    return _ESCAPED.sub("\ufffd", text), note


def _looks_utf16(data: bytes) -> bool:
    """Mostly ASCII with every other byte NUL."""
    sample = data[:4096]
    return len(sample) >= 4 and (sample[1::2].count(0) > 0.8 * len(sample[1::2])
                                 or sample[0::2].count(0) > 0.8 * len(sample[0::2]))


def student_sources(folder: Path, vertex: str, fragment: str) -> tuple[ShaderSource, ShaderSource]:
    """The two stages of a submitted program; a note of a leniently read comment rides on its source."""
    out = []
    for stage, name in (("vertex", vertex), ("fragment", fragment)):
        text, note = read_student_file_noted(folder, name)
        out.append(ShaderSource(stage, text, name, (note,) if note else ()))
    return out[0], out[1]
