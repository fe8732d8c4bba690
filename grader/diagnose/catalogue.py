"""reference_shaders/mutants/catalogue.toml -> Mutant records -> mutated sources."""
from __future__ import annotations

import tomllib
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path
from typing import Optional

from ..model.shader import Patch, ShaderSource
from ..io.locations import reference_dir
from ..io.shaders import reference_sources, reference_texts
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
    programs: tuple[str, ...]  # reference programs it applies to
    patches: tuple[Patch, ...] = ()
    use: Optional[str] = None  # replace the program by another reference program

    def applies_to(self, program: str) -> bool:
        return program in self.programs

    def sources(self, program: str, texts: Optional[dict[str, str]] = None) -> tuple[ShaderSource, ShaderSource]:
        """The mutated version of reference ``program``."""
        if not self.applies_to(program):
            raise ValueError(f"mutant {self.id} does not apply to program {program!r}")
        if self.use:
            return reference_sources(self.use, texts=texts)
        stage_files = {f"{program}.vert", f"{program}.frag", "lighting.glsl"}
        relevant = tuple(p for p in self.patches if p.file in stage_files)
        return reference_sources(program, relevant, texts=texts)


def catalogue_path() -> Path:
    return reference_dir() / "mutants" / "catalogue.toml"


def load_catalogue(path: Optional[Path] = None) -> dict[str, Mutant]:
    path = Path(path or catalogue_path())
    return dict(_load(str(path)))


@lru_cache(maxsize=4)
def _load(src: str) -> tuple[tuple[str, Mutant], ...]:
    data = tomllib.loads(Path(src).read_text(encoding="utf-8"))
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
            patches.append(Patch(p["file"], p["find"], p["replace"], int(p.get("count", 1))))
        if bool(patches) == bool(m.get("use")):
            raise LabError(src, where + "patch", "a mutant has either patches or `use`, not both or neither")
        out[m["id"]] = Mutant(m["id"], m["message"], tuple(m["programs"]), tuple(patches), m.get("use"))
    return tuple(out.items())


def mutant_texts() -> dict[str, str]:
    """The reference files that patches apply to (read once per call site)."""
    return reference_texts()
