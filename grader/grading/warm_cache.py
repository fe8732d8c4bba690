"""A grading scene's warm state kept on disk, so that a cold ``glgrade check`` starts warm.

What a GradingSession computes once per scene and keeps (scene_state.py) is
the same in every process on the same machine: the geometry probe, the
reference and mutant renders, and the comparison masks.  A fresh worker
(every ``glgrade check``) would pay for them again: the reference program's
compile and JIT, the probe's and references' draws, the float64 oracle of
the masks.  They are stored here, in io/array_cache.py's private cache
(folder ``scenes/``), under keys hashed from everything that decides them:

- the scene as graded (every value of the resolved Scene, at its grading
  resolution and variation) and its meshes' cache keys (their files' bytes);
- the shader sources drawn (reference or mutant), with the program name and term;
- the renderer (GL_RENDERER, GL_VERSION, GL_VENDOR: driver, LLVM and Mesa
  versions) and every Mesa setting in the environment (``LP_*``, ``GALLIVM_*``,
  ``MESA_*``, ``GALLIUM_*``, ``LIBGL_*``);
- glgrade's own code (every module of the package, hashed) and numpy's version.

Two small facts about the reference programs are kept as well (contract_key,
pace_key): the interface each declares and the CPU time of its pace sample
(grading/pace.py), so that a worker whose scenes are cached compiles none of
glgrade's own programs.

So an entry can only be found by the computation that made it (glgrade's code as
it is on disk: a process that patches grading functions at run time must make its
sessions with ``disk_cache=False``, as ``glgrade bench`` does to time the work itself).  The student's
shaders are never cached: they are compiled and drawn every time.  Entries are
checked as io/array_cache.py says (private folder, the install's MAC, exact arrays); a
bad or missing one is computed again, exactly as without the cache.
"""
from __future__ import annotations

import hashlib
import json
import os
from functools import lru_cache
from pathlib import Path
from typing import Optional

import numpy as np

from ..compare.masks import CompareMasks
from ..gl.render import GeometryProbe, RenderedImage
from ..io import array_cache
from ..io.locations import reference_dir
from ..io.meshes import soup_key
from ..model.scene import Scene

KIND = "scenes"
MESA_PREFIXES = ("LP_", "GALLIVM_", "MESA_", "GALLIUM_", "LIBGL_")


code_stamp = array_cache.package_stamp


def _mesa_settings() -> str:
    return repr(sorted((k, v) for k, v in os.environ.items() if k.startswith(MESA_PREFIXES)))


def _sha(*parts: str) -> str:
    return hashlib.sha256("\n".join(parts).encode()).hexdigest()


@lru_cache(maxsize=4)
def _internal_shaders(folder: Path) -> str:
    """The grader's own programs (the probe's among them): data files, not code, so hashed here."""
    h = hashlib.sha256()
    for path in sorted(folder.rglob("*")) if folder.is_dir() else ():
        if path.is_file():
            h.update(str(path.relative_to(folder)).encode())
            h.update(path.read_bytes())
    return h.hexdigest()


def scene_key(scene: Scene, renderer: str) -> Optional[str]:
    """The key of everything computed for ``scene`` on ``renderer`` (None: a mesh file cannot be read)."""
    try:
        meshes = [soup_key(o.mesh, None) for o in scene.objects]
    except OSError:
        return None
    return _sha(array_cache.FORMAT, "scene", code_stamp(), renderer, _mesa_settings(),
                _internal_shaders(reference_dir() / "internal"), repr(scene), *meshes)


def _shape(scene: Scene) -> tuple[int, int]:
    return scene.height, scene.width


JSON = ("uint8", (None,))  # the schema of a JSON value stored as an entry's array


def _json_array(value) -> np.ndarray:
    return np.frombuffer(json.dumps(value, sort_keys=True).encode("utf-8"), dtype=np.uint8)


def _from_json_array(array: np.ndarray):
    """The JSON value an entry's array holds, or None when it holds none."""
    try:
        return json.loads(array.tobytes().decode("utf-8"))
    except (UnicodeDecodeError, ValueError):
        return None


# -- the probe ----------------------------------------------------------------------


def load_probe(key: Optional[str], scene: Scene) -> Optional[GeometryProbe]:
    if key is None:
        return None
    h, w = _shape(scene)
    got = array_cache.load(_sha(key, "probe"), {
        "position": ("float32", (h, w, 3)), "normal": ("float32", (h, w, 3)), "object_id": ("int32", (h, w)),
        "primitive_id": ("int32", (h, w)), "depth": ("float32", (h, w))}, KIND)
    if got is None:
        return None
    return GeometryProbe(*(np.array(got[n]) for n in ("position", "normal", "object_id", "primitive_id", "depth")))


def store_probe(key: Optional[str], probe: GeometryProbe) -> None:
    if key is not None:
        array_cache.store(_sha(key, "probe"), {
            "position": probe.position, "normal": probe.normal, "object_id": probe.object_id,
            "primitive_id": probe.primitive_id, "depth": probe.depth}, KIND)


# -- reference and mutant renders -----------------------------------------------------


def render_key(key: Optional[str], what: str, program: str, term: str, sources) -> Optional[str]:
    """``what``: "reference" or "mutant:<id>", followed for a diagnosis probe by its lighting and
    materials; ``sources``: the ShaderSources drawn."""
    if key is None:
        return None
    return _sha(key, "render", what, program, term, *(s.text for s in sources))


def load_render(rkey: Optional[str], scene: Scene) -> Optional[RenderedImage]:
    if rkey is None:
        return None
    h, w = _shape(scene)
    got = array_cache.load(rkey, {"colour": ("float32", (h, w, 4)), "depth": ("float32", (h, w))}, KIND)
    if got is None:
        return None
    return RenderedImage(np.array(got["colour"]), np.array(got["depth"]), {"cached": 1.0})


def store_render(rkey: Optional[str], image: RenderedImage) -> None:
    if rkey is not None:
        array_cache.store(rkey, {"colour": image.colour, "depth": image.depth}, KIND)


# -- comparison masks -----------------------------------------------------------------


def load_masks(key: Optional[str], scene: Scene, program: str, term: str) -> Optional[CompareMasks]:
    if key is None:
        return None
    h, w = _shape(scene)
    got = array_cache.load(_sha(key, "masks", program, term), {
        "coverage": ("bool", (h, w)), "band": ("bool", (h, w)), "dont_care": ("bool", (h, w)),
        "reasons": JSON}, KIND)
    if got is None:
        return None
    reasons = _from_json_array(got["reasons"])
    if not isinstance(reasons, dict) or not all(isinstance(k, str) and type(v) is int for k, v in reasons.items()):
        return None
    return CompareMasks(np.array(got["coverage"]), np.array(got["band"]), np.array(got["dont_care"]), reasons)


def store_masks(key: Optional[str], program: str, term: str, masks: CompareMasks) -> None:
    if key is None:
        return
    reasons = {str(k): int(v) for k, v in masks.dont_care_reasons.items()}
    array_cache.store(_sha(key, "masks", program, term), {
        "coverage": masks.coverage, "band": masks.band, "dont_care": masks.dont_care,
        "reasons": _json_array(reasons)}, KIND)


# -- what the reference programs are, without compiling them ------------------------------
#
# A cold worker whose scenes are all cached would still compile and JIT-compile every
# reference program (about 0.15 s each on llvmpipe, a third of a cold check) for two
# small facts: the interface the program declares (the contract a student's program is
# checked against) and the CPU time its pace sample takes.  Both are the same in every
# process on this machine, so they are kept here too.


def contract_key(renderer: str, sources, leave_out) -> str:
    """The key of a contract read from the programs of ``sources`` (one tuple of ShaderSources each)."""
    return _sha(array_cache.FORMAT, "contract", code_stamp(), renderer, _mesa_settings(),
                repr(sorted(leave_out)), *(s.text for program in sources for s in program))


def load_contract(ckey: Optional[str]):
    """The stored contract's entries ({(kind, key): (type, array length)}), or None."""
    if ckey is None:
        return None
    got = array_cache.load(ckey, {"entries": JSON}, KIND)
    rows = None if got is None else _from_json_array(got["entries"])
    try:
        return {(str(kind), str(key)): (str(gl_type), int(length)) for kind, key, gl_type, length in rows}
    except (ValueError, TypeError):  # no rows, or rows of another shape
        return None


def store_contract(ckey: Optional[str], entries) -> None:
    if ckey is None:
        return
    rows = sorted([kind, key, gl_type, int(length)] for (kind, key), (gl_type, length) in entries.items())
    array_cache.store(ckey, {"entries": _json_array(rows)}, KIND)


@lru_cache(maxsize=1)
def _processor() -> str:
    """This machine's processor model and count: a time depends on them, a render does not
    (a cache folder may be shared by machines over a network file system)."""
    model = ""
    try:
        with open("/proc/cpuinfo", encoding="utf-8", errors="replace") as f:
            model = next((line.split(":", 1)[1].strip() for line in f if line.startswith("model name")), "")
    except OSError:
        pass
    import platform

    return f"{model or platform.processor() or platform.machine()} x{os.cpu_count()}"


def pace_key(key: Optional[str], program: str, term: str, sources) -> Optional[str]:
    """The key of the reference's pace-sample time for one scene state, program and term, on
    this kind of processor."""
    if key is None:
        return None
    return _sha(key, "pace", _processor(), program, term, *(s.text for s in sources))


def load_pace(pkey: Optional[str]) -> Optional[float]:
    """The reference's sample CPU seconds stored by an earlier process, or None."""
    if pkey is None:
        return None
    got = array_cache.load(pkey, {"cpu_s": ("float64", (1,))}, KIND)
    if got is None:
        return None
    value = float(got["cpu_s"][0])
    return value if np.isfinite(value) and value >= 0 else None


def store_pace(pkey: Optional[str], cpu_s: float) -> None:
    if pkey is not None:
        array_cache.store(pkey, {"cpu_s": np.array([cpu_s], dtype=np.float64)}, KIND)
