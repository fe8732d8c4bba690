"""A catalogue of known mistakes (TOML) -> Mutant records -> mutated sources.

One schema serves every kind of lab: each ``[[mutant]]`` has an id, the
message a student reads, the ``programs`` it applies to and either patches
of the reference files or ``use`` of another reference program.  For the
lighting labs (reference_shaders/mutants/catalogue.toml) the programs are
reference shader pairs; for the colour lab (reference_shaders/colour/mutants.toml)
they are the functions of colour.glsl, each graded by its own test program.
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path
from typing import Optional

from ..model.shader import Patch, ShaderSource
from ..io.locations import reference_dirs
from ..io.shaders import apply_patches, reference_sources
from ..io import toml_cache
from ..model.errors import LabError

# A uniform that a lab may leave out, and the catalogue mistake of reading it anyway.  The
# mutant renders what the student sees (the uniform at zero); a student's program that
# really reads it (its active uniforms say so) is this mistake, whatever its picture.
UNPROVIDED_UNIFORM_MUTANTS = {"Nmatrix": "normal-matrix-uniform-missing"}

_MUTANT_KEYS = {"id", "message", "programs", "patch", "use"}
_PATCH_KEYS = {"file", "find", "replace", "count"}


@dataclass(frozen=True)
class Mutant:
    id: str
    message: str
    programs: tuple[str, ...]  # reference programs (colour lab: functions) it applies to
    patches: tuple[Patch, ...] = ()
    use: Optional[str] = None  # replace the program by another reference program

    def applies_to(self, program: str) -> bool:
        return program in self.programs

    def patched(self, texts: dict[str, str]) -> dict[str, str]:
        """The reference files ``texts`` with this mistake's patches applied."""
        return apply_patches(texts, self.patches)

    def sources(self, program: str, texts: Optional[dict[str, str]] = None,
                fades: bool = True) -> tuple[ShaderSource, ShaderSource]:
        """The mutated version of reference ``program`` (``fades``: as io/shaders.py's reference_sources)."""
        if not self.applies_to(program):
            raise ValueError(f"mutant {self.id} does not apply to program {program!r}")
        if self.use:
            return reference_sources(self.use, texts=texts, fades=fades)
        stage_files = {f"{program}.vert", f"{program}.frag", "lighting.glsl"}
        relevant = tuple(p for p in self.patches if p.file in stage_files)
        return reference_sources(program, relevant, texts=texts, fades=fades)


def catalogue_paths() -> tuple[Path, ...]:
    """The built-in catalogue first, then a course's own (its entries add to or replace those)."""
    return tuple(p for p in (d / "mutants" / "catalogue.toml" for d in reversed(reference_dirs())) if p.is_file())


def catalogue_path() -> Path:
    paths = catalogue_paths()
    return paths[0] if paths else reference_dirs()[-1] / "mutants" / "catalogue.toml"


def _load_file(path: Path) -> dict[str, Mutant]:
    try:
        mtime = path.stat().st_mtime
    except FileNotFoundError:
        raise LabError(str(path), "-", "file not found") from None
    return dict(_load(str(path), mtime))


def load_catalogue(path: Optional[Path] = None) -> dict[str, Mutant]:
    """A catalogue of mistakes, by id: the lighting labs' by default (the built-in one,
    with a course's own entries added or replacing built-in ones of the same id); the
    colour lab's (reference_shaders/colour/mutants.toml) has the same schema."""
    if path is not None:
        return _load_file(Path(path))
    merged: dict[str, Mutant] = {}
    for p in catalogue_paths() or (catalogue_path(),):
        merged.update(_load_file(p))
    return merged


@lru_cache(maxsize=8)
def _load(src: str, mtime: float) -> tuple[tuple[str, Mutant], ...]:
    # mtime is part of the cache key so that an edited catalogue is read again
    try:
        data = toml_cache.loads(Path(src).read_text(encoding="utf-8"))
    except toml_cache.TOMLSyntaxError as exc:
        raise LabError(src, "-", f"not valid TOML: {exc}") from None
    out: dict[str, Mutant] = {}
    for i, m in enumerate(data.get("mutant", [])):
        where = f"mutant[{i}]."
        for key in m:
            if key not in _MUTANT_KEYS:
                raise LabError(src, where + key, "unknown key")
        for key in ("id", "message", "programs"):
            if key not in m:
                raise LabError(src, where + key, "is required")
        if m["id"] in out:
            raise LabError(src, where + "id", f"duplicate mutant id {m['id']!r}")
        patches = []
        for j, p in enumerate(m.get("patch", [])):
            for key in p:
                if key not in _PATCH_KEYS:
                    raise LabError(src, f"{where}patch[{j}].{key}", "unknown key")
            for key in ("file", "find", "replace"):
                if key not in p:
                    raise LabError(src, f"{where}patch[{j}].{key}", "is required")
            patches.append(Patch(p["file"], p["find"], p["replace"], int(p.get("count", 1))))
        if bool(patches) == bool(m.get("use")):
            raise LabError(src, where + "patch", "a mutant has either patches or `use`, not both or neither")
        out[m["id"]] = Mutant(m["id"], m["message"], tuple(m["programs"]), tuple(patches), m.get("use"))
    return tuple(out.items())
