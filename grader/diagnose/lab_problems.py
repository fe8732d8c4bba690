"""What ``glgrade validate`` finds in a lighting lab without rendering: the lighting kind's
static problems (io/lab_kinds.py names this module's ``lighting_problems``).

The reference programs exist, each scene loads (a scene that loads with a warning is worth
a look, not an error), and every mistake the lab lists is in the catalogue and applies to
one of the lab's reference programs.
"""
from __future__ import annotations

import warnings

from ..io.scenes import SceneWarning, load_scene_by_name
from ..io.shaders import reference_texts
from ..model.errors import SceneError
from ..model.lab import LabSpec
from .catalogue import load_catalogue


def lighting_problems(lab: LabSpec) -> tuple[list[tuple[str, str]], list[str]]:
    """([(key in lab.toml, why)], [warnings]) of ``lab``."""
    problems: list[tuple[str, str]] = []
    warned: list[str] = []
    texts = reference_texts()
    for i, p in enumerate(lab.programs):
        for suffix in ("vert", "frag"):
            if f"{p.reference}.{suffix}" not in texts:
                problems.append((f"programs[{i}].reference",
                                 f"no reference shader {p.reference}.{suffix} in any reference_shaders/ folder"))
    seen: set[str] = set()
    for i, c in enumerate(lab.checks):
        if c.scene in seen:
            continue  # a broken scene is said once, at the first check that uses it
        seen.add(c.scene)
        try:
            with warnings.catch_warnings(record=True) as caught:
                warnings.simplefilter("always", SceneWarning)
                load_scene_by_name(c.scene)
        except SceneError as exc:
            problems.append((f"checks[{i}].scene", str(exc)))
            continue
        # worth a look, not an error: OpenGL decides by rounding
        warned += [str(w.message) for w in caught if issubclass(w.category, SceneWarning)]
    catalogue = load_catalogue()
    references = {p.reference for p in lab.programs}
    for where, ids in [("mutants", lab.mutants)] + [(f"checks[{i}].mutants", c.mutants) for i, c in enumerate(lab.checks)]:
        for j, m in enumerate(ids):
            if m == "*":
                continue
            if m not in catalogue:
                problems.append((f"{where}[{j}]", f"{m!r} is not in the catalogue of mistakes"))
            elif not any(catalogue[m].applies_to(r) for r in references):
                problems.append((f"{where}[{j}]", f"{m!r} applies to {list(catalogue[m].programs)}, "
                                                  f"none of this lab's reference programs {sorted(references)}"))
    return problems, warned
