"""Shader files -> sources: the references (with their includes and optional
mutations applied) and a student's submission."""
from __future__ import annotations

import re
from pathlib import Path
from typing import Iterable, Optional

from ..model.errors import SubmissionError
from ..model.shader import Patch, ShaderSource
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
    path = Path(folder) / name
    if not path.is_file():
        raise SubmissionError(f"{folder}: missing {name}")
    if path.stat().st_size > MAX_SHADER_BYTES:
        raise SubmissionError(f"{path}: {path.stat().st_size} bytes is too large for a shader")
    return path.read_text(encoding="utf-8", errors="replace")


def student_sources(folder: Path, vertex: str, fragment: str) -> tuple[ShaderSource, ShaderSource]:
    return (
        ShaderSource("vertex", read_student_file(folder, vertex), vertex),
        ShaderSource("fragment", read_student_file(folder, fragment), fragment),
    )
