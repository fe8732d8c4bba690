"""Reference shaders (optionally mutated) written out as a student would submit them.

The references share lighting.glsl through #include, which students cannot
use, so the includes are expanded.  In labs that do not provide Nmatrix the
uniform is replaced by the shader computing it, as a student must.  Tests,
the benchmark and the batch tests use these as known-correct and
known-faulty submissions.
"""
from __future__ import annotations

from pathlib import Path
from typing import Optional

from ..io.shaders import reference_sources
from ..model.lab import LabSpec
from .catalogue import UNPROVIDED_UNIFORM_MUTANTS, load_catalogue

DERIVED_NMATRIX = "#define Nmatrix transpose(inverse(mat3(VMmatrix)))"


def write_reference_submission(lab: LabSpec, folder: Path, mutant: Optional[str] = None) -> Path:
    """Write the lab's files into ``folder``: the references, with ``mutant`` applied where it applies,
    as a student writes them (without the courses' spot fades grading draws the reference with)."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    m = load_catalogue()[mutant] if mutant else None
    # Reading a uniform the lab leaves out is written as the student makes it: the
    # reference as it is, reading Nmatrix, in a lab that does not provide it.
    reads_unprovided = mutant in UNPROVIDED_UNIFORM_MUTANTS.values() and not lab.provides_nmatrix
    for spec in lab.programs:
        if reads_unprovided:
            vs, fs = reference_sources(spec.reference, fades=False)
            for name, text in ((spec.vertex, vs.text), (spec.fragment, fs.text)):
                (folder / name).write_text(text)
            continue
        if m is not None and m.applies_to(spec.reference):
            vs, fs = m.sources(spec.reference, fades=False)
        else:
            vs, fs = reference_sources(spec.reference, fades=False)
        for name, text in ((spec.vertex, vs.text), (spec.fragment, fs.text)):
            if not lab.provides_nmatrix:
                text = text.replace("uniform mat3 Nmatrix;", DERIVED_NMATRIX)
            (folder / name).write_text(text)
    return folder
