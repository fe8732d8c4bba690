"""A disk cache of arrays that are slow to make and the same every time: what a cold start skips.

Three kinds of entries (one folder each):

- ``geometry``: a mesh's triangles (io/meshes.py).  Building them takes trimesh,
  whose import (through scipy.spatial) was most of a cold ``glgrade check``.
  The arrays depend only on the MeshSpec, the mesh file's bytes, the code that
  builds them and trimesh's version.
- ``scenes``: a grading scene's warm state (grading/warm_cache.py): the
  geometry probe, the reference renders and the comparison masks, which
  depend on the scene, the reference shaders, the renderer (driver and
  version) and glgrade's own code.
- ``colour``: the colour lab's expected values (colour/expected.py), which
  depend on the sample points, glgrade's code and colour-science's version
  (whose import was most of a cold colour check).

Each entry is stored under a key hashed from exactly what decides its arrays:
a changed scene, mesh file, shader, driver or grader gives a new key, and a
stale entry is never read again (it is simply left behind).

The cache is an optimisation, never a source of truth, so nothing it holds is
trusted blindly:

- It lives in ``$GLGRADE_CACHE_DIR``, else ``$XDG_CACHE_HOME/glgrade``, else
  ``~/.cache/glgrade`` (folders ``geometry/``, ``scenes/``, ``colour/``; io/cache_files.py
  has the folders' rules, which toml_cache.py's ``toml/`` shares), created private (0700).  A
  folder or file that is not owned by this user, or that others may write, is
  not used: someone who could write there could change what a shader is
  graded on.  ``GLGRADE_CACHE_DIR=off`` turns the cache off.
- Entries are read into memory whole (at most MAX_ENTRY_BYTES) and parsed as
  FORMAT below says: a JSON header places raw arrays whose dtypes are the
  reader's, so nothing in a file can run code or allocate; an entry must
  carry this install's HMAC over its key and content (cache_files.py: the
  secret is a private file outside the cache, which a forger who can write
  entries cannot read), hold exactly the expected arrays (names, dtypes,
  shapes) and name its own key.  Anything else (truncated, corrupt, forged,
  renamed, from another version or install) counts as a miss and is rebuilt.
- Writers write a private temporary file in the folder and rename it into
  place (atomic on POSIX), so concurrent workers never see half an entry; two
  writers of one key write the same bytes, and the last rename wins.
- Any error of the cache itself (read-only home, full disk) is a miss: the
  geometry is built with trimesh as before and grading goes on.
- It stays small: each folder is kept under ``$GLGRADE_CACHE_MB`` (default 512)
  megabytes by removing the entries used least recently (a hit touches its
  entry), checked at a process's first write to it.  Deleting the folder is
  always safe.
"""
from __future__ import annotations

import hashlib
import json
import math
from functools import lru_cache
from pathlib import Path
from typing import Mapping, Optional

import numpy as np

from . import cache_files

# An entry's content (after cache_files' MAC line) is a line of JSON ({"format", "key",
# "arrays": [[name, shape], ...]}), then each array's bytes in that order, its dtype the
# reader's schema's.  Format 1 was an .npz (a zip), whose reading was 1.3 ms of an entry's
# 1.5 ms, and .npy records cost 0.3 ms an array in NumPy's header parser: a cold check reads
# about 40 entries of 1 to 5 arrays.  Format 3 carried a CRC-32, which found damage but not
# forgery; format 4 carries none, as the MAC over the whole entry finds both (HMAC-SHA256
# of the 7 MB a cold check reads: 5 ms of CPU time under load, the CRC 3 ms).
FORMAT = "glgrade-arrays-4"
SUFFIX = ".arrays"
OLD_SUFFIXES = (".npz",)  # format 1's entries: never read, pruned like the others
MAX_ENTRY_BYTES = 256 * 1024 * 1024  # far above any lab mesh; a bigger file is not ours

# name -> (dtype, shape), a shape's None standing for any length
Schema = Mapping[str, tuple[str, tuple[Optional[int], ...]]]


MAX_HEADER_BYTES = 64 * 1024


def _read_entry(data: bytes, schema: Schema) -> Optional[tuple[dict, dict[str, np.ndarray]]]:
    """An entry's header and its arrays (read-only views of ``data``), or None when it is
    not one of ours or does not hold exactly ``schema``'s arrays.

    The header only places the arrays: their dtypes are the schema's, never the file's,
    and every size is checked against the bytes there are, so no header can make NumPy
    read past the data or allocate anything."""
    end = data.find(b"\n", 0, MAX_HEADER_BYTES)
    if end < 0:
        return None
    header = json.loads(data[:end].decode("utf-8"))
    listed = header.get("arrays") if isinstance(header, dict) else None
    if not isinstance(listed, list) or len(listed) != len(schema):
        return None
    arrays, offset = {}, end + 1
    for item in listed:
        if not (isinstance(item, list) and len(item) == 2 and isinstance(item[0], str) and isinstance(item[1], list)):
            return None
        name, shape = item
        if name not in schema or name in arrays or len(shape) != len(schema[name][1]):
            return None
        if not all(type(n) is int and n >= 0 for n in shape):
            return None
        if any(want is not None and got != want for got, want in zip(shape, schema[name][1])):
            return None
        dtype = np.dtype(schema[name][0])
        count = math.prod(shape)
        if offset + count * dtype.itemsize > len(data):
            return None
        arrays[name] = np.frombuffer(data, dtype=dtype, count=count, offset=offset).reshape(shape)
        offset += count * dtype.itemsize
    if offset != len(data):  # bytes after the last array
        return None
    return header, arrays


def load(key: str, schema: Schema, kind: str = "geometry") -> Optional[dict[str, np.ndarray]]:
    """The arrays stored under ``key`` if a trustworthy, intact entry exists, else None."""
    folder = cache_files.usable_folder(kind, create=False)
    if folder is None:
        return None
    data = cache_files.read_entry(folder / f"{key}{SUFFIX}", MAX_ENTRY_BYTES)
    if data is None:
        return None
    try:
        entry = _read_entry(data, schema)
    except Exception:  # corrupt or foreign: a miss, rebuilt by the caller
        return None
    if entry is None:
        return None
    header, stored = entry
    if header.get("format") != FORMAT or header.get("key") != key:
        return None
    return stored


def encode(key: str, arrays: Mapping[str, np.ndarray]) -> bytes:
    """An entry's content (FORMAT), which cache_files.write_entry seals with the install's MAC."""
    names = sorted(arrays)
    contiguous = {name: np.ascontiguousarray(arrays[name]) for name in names}
    header = {"format": FORMAT, "key": key, "arrays": [[name, list(contiguous[name].shape)] for name in names]}
    return b"".join([json.dumps(header).encode("utf-8"), b"\n", *(contiguous[n].tobytes() for n in names)])


def store(key: str, arrays: Mapping[str, np.ndarray], kind: str = "geometry") -> bool:
    """Write ``arrays`` under ``key`` atomically; False (and no error) when the cache cannot be written."""
    folder = cache_files.usable_folder(kind, create=True)
    if folder is None:
        return False
    return cache_files.write_entry(folder, f"{key}{SUFFIX}", encode(key, arrays), SUFFIX, OLD_SUFFIXES)


def prune(folder: Path, limit: Optional[int] = None) -> int:
    """cache_files.prune of an array folder (its ``.npz`` entries of format 1 included)."""
    return cache_files.prune(folder, (SUFFIX, *OLD_SUFFIXES), limit)


@lru_cache(maxsize=1)
def package_stamp() -> str:
    """A stamp of glgrade's source and numpy's version: glgrade's version, the package's
    folder and every module's path, size and modification time.  The sizes and times are
    what Python itself trusts to tell whether a module's compiled bytecode is still its
    source; reading and hashing the 800 KB of source was 6-8 ms of every worker's start.
    Where the times carry nothing (a package built with every time set alike, as Nix and
    reproducible builds do), the modules' contents are hashed instead."""
    from .. import __version__

    package = Path(__file__).resolve().parents[1]
    h = hashlib.sha256(f"numpy {np.__version__}|glgrade {__version__}|{package}".encode())
    paths = sorted(package.rglob("*.py"))
    stats = [p.stat() for p in paths]
    by_content = len({st.st_mtime_ns for st in stats}) <= 1
    for path, st in zip(paths, stats):
        h.update(f"{path.relative_to(package)}|{st.st_size}|".encode())
        h.update(path.read_bytes() if by_content else f"{st.st_mtime_ns}\n".encode())
    return h.hexdigest()


def _normal(name: str) -> str:
    return name.lower().replace("_", "-").replace(".", "-")


@lru_cache(maxsize=8)
def distribution_stamp(module: str, distribution: Optional[str] = None) -> str:
    """Which installed version of ``module`` (from ``distribution``, default the same name) would
    be imported, found without importing it: the ``*.dist-info`` folder's name beside it, else
    its package file's path, time and size."""
    import importlib.util

    found = importlib.util.find_spec(module)
    if found is None or not found.submodule_search_locations:
        return f"{module}: absent"
    package = Path(list(found.submodule_search_locations)[0])
    want = _normal(distribution or module)
    dists = sorted(p.name for p in package.parent.glob("*.dist-info") if _normal(p.name.split("-")[0]) == want)
    if dists:
        return ",".join(dists)
    init = package / "__init__.py"
    st = init.stat()
    return f"{init}:{st.st_mtime_ns}:{st.st_size}"


def file_sha256(path: Path) -> str:
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()
