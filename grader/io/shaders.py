"""Shader files -> sources: the references (with their includes and optional
mutations applied) and a student's submission."""
from __future__ import annotations

import os
import re
from pathlib import Path
from typing import Iterable, Optional

from ..model.errors import SubmissionFileError
from ..model.shader import Patch, ShaderSource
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
    name: str, patches: Iterable[Patch] = (), texts: Optional[dict[str, str]] = None
) -> tuple[ShaderSource, ShaderSource]:
    """The reference program ``name`` (phong, gouraud, flat), includes expanded."""
    texts = apply_patches(texts if texts is not None else reference_texts(), patches)
    return (
        ShaderSource("vertex", _expand(f"{name}.vert", texts), f"{name}.vert"),
        ShaderSource("fragment", _expand(f"{name}.frag", texts), f"{name}.frag"),
    )


def read_student_file(folder: Path, name: str) -> str:
    """The text of one submitted shader file, or SubmissionFileError saying what is wrong with it."""
    path = Path(folder) / name
    if not path.is_file():
        raise SubmissionFileError(VerdictKind.MISSING_FILE, name, f"the submission has no {name}{_not_a_file(path)}")
    size = path.stat().st_size
    if size > MAX_SHADER_BYTES:
        raise SubmissionFileError(VerdictKind.FILE_TOO_LARGE, name,
                                  f"{name} has {size} bytes, more than the {MAX_SHADER_BYTES} a shader may have")
    return decode_shader(path.read_bytes(), name)


def _not_a_file(path: Path) -> str:
    """What is at ``path`` instead of a shader file (a folder, a dangling symlink, a pipe), as the
    end of "the submission has no phong.frag"; "" when nothing is there."""
    import stat

    try:
        st = os.lstat(path)
    except OSError:
        return ""
    if stat.S_ISDIR(st.st_mode):
        return f" file: {path.name} is a folder"
    if stat.S_ISLNK(st.st_mode):
        return f" file: {path.name} is a symlink to nothing readable"
    what = "a named pipe (FIFO)" if stat.S_ISFIFO(st.st_mode) else "a socket" if stat.S_ISSOCK(st.st_mode) else "a device"
    return f" file: {path.name} is {what}, not a regular file"


# Byte-order marks of encodings a shader cannot be in, longest first (UTF-32 LE starts like UTF-16 LE).
_FOREIGN_BOMS = ((b"\xff\xfe\x00\x00", "UTF-32 (little-endian)"), (b"\x00\x00\xfe\xff", "UTF-32 (big-endian)"),
                 (b"\xff\xfe", "UTF-16 (little-endian)"), (b"\xfe\xff", "UTF-16 (big-endian)"))
_SAVE_AS = "save it as UTF-8 (or plain ASCII) text; GLSL is ASCII outside comments"


def decode_shader(data: bytes, name: str) -> str:
    """GLSL text from a file's bytes: UTF-8, a UTF-8 byte-order mark dropped (it means
    nothing to GLSL, and Mesa would report it as an unexplained preprocessor error).

    Other encodings are refused with what was found: a UTF-16/32 mark, NUL bytes
    (UTF-16 without a mark, or a binary file), or the first byte that is not UTF-8,
    with its line.
    """
    if data.startswith(b"\xef\xbb\xbf"):
        data = data[3:]
    for bom, encoding in _FOREIGN_BOMS:
        if data.startswith(bom):
            raise SubmissionFileError(VerdictKind.BAD_ENCODING, name, f"{name} is {encoding} text; {_SAVE_AS}")
    if b"\x00" in data:
        nul = data.index(b"\x00")
        line = data.count(b"\n", 0, nul) + 1
        what = "UTF-16 text without a byte-order mark" if _looks_utf16(data) else "a binary file, not text"
        raise SubmissionFileError(VerdictKind.BAD_ENCODING, name,
                                  f"{name} contains NUL bytes (the first on line {line}): it looks like {what}; {_SAVE_AS}",
                                  line)
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = data.count(b"\n", 0, exc.start) + 1
        bad = data[exc.start:exc.start + 1].hex().upper()
        share = sum(b >= 0x80 or (b < 0x20 and b not in b"\t\n\r\f\v") for b in data) / max(1, len(data))
        what = ("it looks like a binary file, not text" if share > 0.1
                else "perhaps Windows-1250/1252 or Latin-1 text")
        raise SubmissionFileError(VerdictKind.BAD_ENCODING, name,
                                  f"{name} is not UTF-8: byte 0x{bad} on line {line} ({what}); {_SAVE_AS}", line) from None


def _looks_utf16(data: bytes) -> bool:
    """Mostly ASCII with every other byte NUL."""
    sample = data[:4096]
    return len(sample) >= 4 and (sample[1::2].count(0) > 0.8 * len(sample[1::2])
                                 or sample[0::2].count(0) > 0.8 * len(sample[0::2]))


def student_sources(folder: Path, vertex: str, fragment: str) -> tuple[ShaderSource, ShaderSource]:
    return (
        ShaderSource("vertex", read_student_file(folder, vertex), vertex),
        ShaderSource("fragment", read_student_file(folder, fragment), fragment),
    )
