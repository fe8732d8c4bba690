"""A disk cache of arrays that are slow to make and the same every time: what a cold start skips.

Two kinds of entries (one folder each):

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
  ``~/.cache/glgrade`` (folders ``geometry/``, ``scenes/``), created private (0700).  A
  folder or file that is not owned by this user, or that others may write, is
  not used: someone who could write there could change what a shader is
  graded on.  ``GLGRADE_CACHE_DIR=off`` turns the cache off.
- Entries are read into memory whole (at most MAX_ENTRY_BYTES) and parsed as
  FORMAT below says: a JSON header places raw arrays whose dtypes are the
  reader's, so nothing in a file can run code or allocate; an entry must
  hold exactly the expected arrays (names, dtypes, shapes), name its own key
  and carry the CRC-32 of its arrays.  Anything else (truncated, corrupt,
  renamed, from another version) counts as a miss and is rebuilt.  The CRC
  finds a damaged file, not a forged one: whoever could write the folder could
  write any digest, which is why the folder must be private.
- Writers write a private temporary file in the folder and rename it into
  place (atomic on POSIX), so concurrent workers never see half an entry; two
  writers of one key write the same bytes, and the last rename wins.
- Any error of the cache itself (read-only home, full disk) is a miss: the
  geometry is built with trimesh as before and grading goes on.
- It stays small: each folder is kept under ``$GLGRADE_CACHE_MB`` (default 256)
  megabytes by removing the entries used least recently (a hit touches its
  entry), checked at a process's first write to it.  Deleting the folder is
  always safe.
"""
from __future__ import annotations

import hashlib
import json
import math
import os
import stat
import tempfile
import zlib
from functools import lru_cache
from pathlib import Path
from typing import Mapping, Optional

import numpy as np

from .cache_location import cache_root

# An entry is one file: a line of JSON ({"format", "key", "digest", "arrays": [[name,
# shape], ...]}), then each array's bytes in that order, its dtype the reader's schema's.
# Format 1 was an .npz (a zip), whose reading was 1.3 ms of an entry's 1.5 ms, and .npy
# records cost 0.3 ms an array in NumPy's header parser: a cold check reads about 40
# entries of 1 to 5 arrays.  Format 3 carries a CRC-32 instead of a SHA-256: the 7 MB a
# cold check reads took 6 ms to hash and take 2 ms.
FORMAT = "glgrade-arrays-3"
SUFFIX = ".arrays"
MAX_ENTRY_BYTES = 256 * 1024 * 1024  # far above any lab mesh; a bigger file is not ours
DEFAULT_LIMIT_MB = 256
_pruned: set = set()  # the folders this process has pruned

# name -> (dtype, shape), a shape's None standing for any length
Schema = Mapping[str, tuple[str, tuple[Optional[int], ...]]]
KINDS = ("geometry", "scenes", "colour")


def cache_dir(kind: str = "geometry") -> Optional[Path]:
    """The folder of one kind of entry, or None when the cache is off."""
    if kind not in KINDS:
        raise ValueError(f"unknown cache kind {kind!r}")
    root = cache_root()
    return None if root is None else root / kind


def _private(st: os.stat_result) -> bool:
    return st.st_uid == os.geteuid() and not (st.st_mode & (stat.S_IWGRP | stat.S_IWOTH))


def _usable_dir(kind: str, create: bool) -> Optional[Path]:
    folder = cache_dir(kind)
    if folder is None:
        return None
    try:
        if create:
            folder.mkdir(parents=True, exist_ok=True, mode=0o700)
        st = os.lstat(folder)
    except OSError:
        return None
    if not stat.S_ISDIR(st.st_mode) or not _private(st):
        return None
    return folder


def digest(key: str, arrays: Mapping[str, np.ndarray]) -> str:
    """CRC-32 over the key and every array's name, dtype, shape and bytes, as 8 hex digits."""
    crc = zlib.crc32(key.encode())
    for name in sorted(arrays):
        a = np.ascontiguousarray(arrays[name])
        crc = zlib.crc32(f"|{name}|{a.dtype.str}|{a.shape}|".encode(), crc)
        crc = zlib.crc32(a.reshape(-1).view(np.uint8), crc)  # the array's own memory, not a copy
    return f"{crc:08x}"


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
    folder = _usable_dir(kind, create=False)
    if folder is None:
        return None
    path = folder / f"{key}{SUFFIX}"
    try:
        fd = os.open(path, os.O_RDONLY | getattr(os, "O_NOFOLLOW", 0))
    except OSError:
        return None
    try:
        with os.fdopen(fd, "rb") as f:
            st = os.fstat(f.fileno())
            if not stat.S_ISREG(st.st_mode) or not _private(st) or st.st_size > MAX_ENTRY_BYTES:
                return None
            data = f.read(st.st_size + 1)
        entry = _read_entry(data, schema) if len(data) == st.st_size else None  # not changed while read
    except Exception:  # corrupt or foreign: a miss, rebuilt by the caller
        return None
    if entry is None:
        return None
    header, stored = entry
    if header.get("format") != FORMAT or header.get("key") != key:
        return None
    if header.get("digest") != digest(key, stored):
        return None
    try:
        os.utime(path)  # used now: the last to be pruned
    except OSError:
        pass
    return stored


def encode(key: str, arrays: Mapping[str, np.ndarray], digest_: Optional[str] = None) -> bytes:
    """An entry's bytes (FORMAT); ``digest_`` replaces the true digest (tests forge entries with it)."""
    names = sorted(arrays)
    contiguous = {name: np.ascontiguousarray(arrays[name]) for name in names}
    header = {"format": FORMAT, "key": key, "digest": digest_ or digest(key, contiguous),
              "arrays": [[name, list(contiguous[name].shape)] for name in names]}
    return b"".join([json.dumps(header).encode("utf-8"), b"\n", *(contiguous[n].tobytes() for n in names)])


def store(key: str, arrays: Mapping[str, np.ndarray], kind: str = "geometry") -> bool:
    """Write ``arrays`` under ``key`` atomically; False (and no error) when the cache cannot be written."""
    folder = _usable_dir(kind, create=True)
    if folder is None:
        return False
    data = encode(key, arrays)
    tmp = None
    try:
        with tempfile.NamedTemporaryFile(dir=folder, prefix=".tmp-", suffix=SUFFIX, delete=False) as f:
            tmp = f.name
            f.write(data)
        os.replace(tmp, folder / f"{key}{SUFFIX}")
        if folder not in _pruned:  # once per process and folder: listing a full folder costs
            _pruned.add(folder)    # milliseconds, and one process adds a few megabytes at most
            prune(folder)
        return True
    except OSError:
        if tmp is not None:
            try:
                os.unlink(tmp)
            except OSError:
                pass
        return False


def _limit_bytes() -> int:
    try:
        return max(1, int(float(os.environ.get("GLGRADE_CACHE_MB", DEFAULT_LIMIT_MB)) * 1024 * 1024))
    except ValueError:
        return DEFAULT_LIMIT_MB * 1024 * 1024


def prune(folder: Path, limit: Optional[int] = None) -> int:
    """Remove the least recently used entries while ``folder`` holds more than ``limit`` bytes
    (down to three quarters of it); the number removed."""
    limit = _limit_bytes() if limit is None else limit
    entries = []
    try:
        with os.scandir(folder) as it:
            for e in it:
                if (e.name.endswith((SUFFIX, ".npz")) and not e.name.startswith(".")  # .npz: format 1's
                        and e.is_file(follow_symlinks=False)):
                    st = e.stat(follow_symlinks=False)
                    entries.append((st.st_mtime_ns, st.st_size, e.path))
    except OSError:
        return 0
    total = sum(size for _, size, _ in entries)
    if total <= limit:
        return 0
    removed = 0
    for _, size, path in sorted(entries):
        if total <= limit * 3 // 4:
            break
        try:
            os.unlink(path)
        except OSError:
            continue
        total -= size
        removed += 1
    return removed


@lru_cache(maxsize=1)
def package_stamp() -> str:
    """A stamp of glgrade's source (every module of the package: its path, size and
    modification time) and numpy's version.  The sizes and times are what Python itself
    trusts to tell whether a module's compiled bytecode is still its source; reading and
    hashing the 800 KB of source was 6-8 ms of every worker's start."""
    package = Path(__file__).resolve().parents[1]
    h = hashlib.sha256(f"numpy {np.__version__}".encode())
    for path in sorted(package.rglob("*.py")):
        st = path.stat()
        h.update(f"{path.relative_to(package)}|{st.st_size}|{st.st_mtime_ns}\n".encode())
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
