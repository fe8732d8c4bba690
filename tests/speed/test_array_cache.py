"""The geometry cache: arrays equal to trimesh's, never trusted blindly, and no trimesh when it is warm."""
from __future__ import annotations

import inspect
import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from grader.io import array_cache, cache_files
from grader.io.locations import scenes_dir
from grader.io.meshes import (PRIMITIVE_PARAMETERS, _SOUP_SCHEMA, _build_soup, _soup, primitive_function,
                              read_mesh_file, soup_key)
from grader.model.scene import MeshSpec

from .entries import forge, plant

ROOT = Path(__file__).resolve().parents[2]
SPHERE = MeshSpec("icosphere", (("subdivisions", 2),))


@pytest.fixture
def cache(tmp_path, monkeypatch):
    folder = tmp_path / "cache"
    monkeypatch.setenv("GLGRADE_CACHE_DIR", str(folder))
    _soup.cache_clear()
    yield folder / "geometry"
    _soup.cache_clear()


def _kind(annotation) -> str:  # how the scene loader types a parameter (io/scenes.py _param)
    note = str(annotation)
    return "int" if "int" in note and "float" not in note else "float" if "float" in note else "array"


@pytest.mark.parametrize("name", sorted(PRIMITIVE_PARAMETERS))
def test_primitive_table_is_the_installed_trimesh_signature(name):
    sig = inspect.signature(primitive_function(name)).parameters.values()
    actual = {p.name: (_kind(p.annotation), p.default) for p in sig
              if p.kind in (p.POSITIONAL_OR_KEYWORD, p.KEYWORD_ONLY) and p.name != "transform"}
    assert actual == PRIMITIVE_PARAMETERS[name]


def test_a_cached_soup_is_the_soup_trimesh_builds(cache):
    built = _build_soup(SPHERE, None)
    first = _soup(SPHERE, None)  # a miss: built and stored
    assert len(list(cache.glob(f"*{array_cache.SUFFIX}"))) == 1
    _soup.cache_clear()
    again = _soup(SPHERE, None)  # a hit
    assert "mesh" not in again.__dict__  # came from the cache, not from trimesh
    for soup in (first, again):
        np.testing.assert_array_equal(soup.positions, built.positions)
        np.testing.assert_array_equal(soup.normals, built.normals)
        assert not soup.positions.flags.writeable
    assert len(again.mesh.faces) == again.triangle_count  # the source mesh is still there on demand


def test_the_cache_is_private(cache):
    _soup(SPHERE, None)
    assert cache.stat().st_mode & 0o777 == 0o700
    (entry,) = cache.glob(f"*{array_cache.SUFFIX}")
    assert entry.stat().st_mode & 0o077 == 0


def _entry(cache) -> Path:
    _soup(SPHERE, None)
    _soup.cache_clear()
    (entry,) = cache.glob(f"*{array_cache.SUFFIX}")
    return entry


def _rewrite(entry: Path, key: str, positions: np.ndarray, normals: np.ndarray):
    plant(entry, array_cache.encode(key, {"positions": positions, "normals": normals}))


def test_a_tampered_entry_is_a_miss_and_is_rebuilt(cache):
    entry = _entry(cache)
    key = entry.stem
    good = _build_soup(SPHERE, None)
    sealed = entry.read_bytes()
    mac_line = sealed[:sealed.index(b"\n") + 1]
    moved = good.positions + np.float32(0.5)
    entry.write_bytes(mac_line + array_cache.encode(key, {"positions": moved, "normals": good.normals}))
    assert array_cache.load(key, _SOUP_SCHEMA) is None  # arrays changed, MAC not: a miss
    forge(entry, array_cache.encode(key, {"positions": moved, "normals": good.normals}))
    assert array_cache.load(key, _SOUP_SCHEMA) is None  # a MAC, but not with this install's secret
    np.testing.assert_array_equal(_soup(SPHERE, None).positions, good.positions)


def test_an_entry_naming_another_key_or_shape_is_a_miss(cache):
    entry = _entry(cache)
    key = entry.stem
    good = _build_soup(SPHERE, None)
    _rewrite(entry, "another-key", good.positions, good.normals)  # self-consistent, but not this key's
    assert array_cache.load(key, _SOUP_SCHEMA) is None
    _rewrite(entry, key, good.positions.astype(np.float64), good.normals)  # wrong dtype
    assert array_cache.load(key, _SOUP_SCHEMA) is None
    entry.write_bytes(entry.read_bytes()[:100])  # truncated
    assert array_cache.load(key, _SOUP_SCHEMA) is None
    np.testing.assert_array_equal(_soup(SPHERE, None).positions, good.positions)


def test_a_forged_header_cannot_place_arrays_outside_the_file(cache):
    """The header only places the arrays; a shape larger than the bytes there are, a dtype
    other than the schema's, a name given twice, an array too few or bytes after the last
    are all misses, and nothing is allocated for what a header claims."""
    entry = _entry(cache)
    key = entry.stem
    good = _build_soup(SPHERE, None)
    arrays = {"normals": good.normals, "positions": good.positions}
    body = good.normals.tobytes() + good.positions.tobytes()
    assert sorted(arrays) == ["normals", "positions"]

    def forge(listed, tail=b""):  # planted with this install's MAC: the parser behind it is what is tried
        header = {"format": array_cache.FORMAT, "key": key, "arrays": listed}
        plant(entry, json.dumps(header).encode() + b"\n" + body + tail)
        return array_cache.load(key, _SOUP_SCHEMA)

    n = list(good.positions.shape)
    assert forge([["normals", n], ["positions", n]]) is not None  # the well-formed entry, for contrast
    assert forge([["normals", n], ["positions", n]], tail=b"\0") is None
    assert forge([["normals", n], ["positions", [10**12, 3]]]) is None  # claims a terabyte
    assert forge([["normals", n], ["normals", n]]) is None
    assert forge([["normals", n]]) is None
    assert forge([["normals", n], ["positions", [n[0], 3, 1]]]) is None
    assert forge([["normals", n], ["positions", [-n[0], 3]]]) is None
    plant(entry, b"x" * (array_cache.MAX_HEADER_BYTES + 10))  # no header line at all
    assert array_cache.load(key, _SOUP_SCHEMA) is None


def test_a_folder_others_may_write_is_not_used(cache):
    entry = _entry(cache)
    os.chmod(cache, 0o777)
    try:
        assert array_cache.load(entry.stem, _SOUP_SCHEMA) is None
        assert array_cache.store("x", {"positions": np.zeros((3, 3), np.float32)}) is False
    finally:
        os.chmod(cache, 0o700)
    assert array_cache.load(entry.stem, _SOUP_SCHEMA) is not None


def test_a_symlinked_entry_is_not_followed(cache, tmp_path):
    entry = _entry(cache)
    target = tmp_path / f"elsewhere{array_cache.SUFFIX}"
    entry.rename(target)
    entry.symlink_to(target)
    assert array_cache.load(entry.stem, _SOUP_SCHEMA) is None


def test_cache_off_writes_nothing(tmp_path, monkeypatch):
    monkeypatch.setenv("GLGRADE_CACHE_DIR", "off")
    _soup.cache_clear()
    try:
        assert cache_files.cache_dir("geometry") is None and cache_files.cache_root() is None
        assert _soup(SPHERE, None).triangle_count == 320
    finally:
        _soup.cache_clear()


def test_a_changed_mesh_file_gets_a_new_key(cache, tmp_path):
    mesh = tmp_path / "tri.obj"
    mesh.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")
    spec = MeshSpec(primitive=None, file=str(mesh), normals="faceted")
    before = soup_key(spec, None)
    first = _soup(spec, None)
    mesh.write_text("v 0 0 0\nv 2 0 0\nv 0 1 0\nf 1 2 3\n")
    _soup.cache_clear()
    assert soup_key(spec, None) != before
    assert _soup(spec, None).positions[1, 0] == 2.0 != first.positions[1, 0]
    raw = read_mesh_file(mesh, stored_normals=False)
    assert raw.vertices[1, 0] == 2.0 and read_mesh_file(mesh, stored_normals=False).faces.tolist() == [[0, 1, 2]]


def test_concurrent_writers_leave_one_whole_entry(cache):
    arrays = {"positions": np.arange(9, dtype=np.float32).reshape(3, 3), "normals": np.ones((3, 3), np.float32)}
    code = ("import sys, numpy as np; from grader.io import array_cache as g\n"
            "a = {'positions': np.arange(9, dtype=np.float32).reshape(3, 3), 'normals': np.ones((3, 3), np.float32)}\n"
            "for _ in range(50): assert g.store('k', a)\n")
    procs = [subprocess.Popen([sys.executable, "-c", code], env=os.environ.copy()) for _ in range(3)]
    assert all(p.wait(timeout=120) == 0 for p in procs)
    got = array_cache.load("k", _SOUP_SCHEMA)
    assert got is not None and all(np.array_equal(got[k], arrays[k]) for k in arrays)
    assert [p.name for p in cache.iterdir()] == [f"k{array_cache.SUFFIX}"]  # no temporary file left behind


def test_a_warm_cache_grades_without_importing_trimesh(cache, tmp_path):
    """The cold-start promise: scenes load and meshes build from the cache, trimesh never imported."""
    code = ("import sys\n"
            "from grader.io.scenes import load_scene_by_name\n"
            "from grader.io.meshes import build_mesh\n"
            "for name in ('sphere-directional', 'two-lights-torus', 'obj-blob'):\n"
            "    [build_mesh(o) for o in load_scene_by_name(name).objects]\n"
            "print('trimesh' in sys.modules, 'scipy' in sys.modules)\n")
    env = {**os.environ, "GLGRADE_CACHE_DIR": str(cache.parent)}
    cold = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=120)
    warm = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=120)
    assert cold.stdout.split() == ["True", "True"], cold.stderr
    assert warm.stdout.split() == ["False", "False"], warm.stderr
    assert (scenes_dir() / "obj-blob.toml").is_file()


def test_the_cache_is_kept_under_its_limit_least_recently_used_first(cache, monkeypatch):
    arrays = {"positions": np.zeros((3000, 3), np.float32), "normals": np.zeros((3000, 3), np.float32)}
    for i in range(6):
        assert array_cache.store(f"k{i}", arrays)
        os.utime(cache / f"k{i}{array_cache.SUFFIX}", ns=(10**18 + i, 10**18 + i))  # k0 oldest, k5 newest
    assert array_cache.load("k0", _SOUP_SCHEMA) is not None  # k0 used now: newest
    size = (cache / f"k1{array_cache.SUFFIX}").stat().st_size
    monkeypatch.setenv("GLGRADE_CACHE_MB", str(4.5 * size / 2**20))  # room for four and a half
    monkeypatch.setattr(cache_files, "_pruned", set())  # as in a new process
    assert array_cache.store("k6", arrays)
    left = sorted(p.stem for p in cache.glob(f"*{array_cache.SUFFIX}"))
    assert "k0" in left and "k6" in left and "k1" not in left and "k2" not in left
    assert sum(p.stat().st_size for p in cache.glob(f"*{array_cache.SUFFIX}")) <= 4.5 * size * 3 / 4 + 1


STAMP = ("import sys; sys.path.insert(0, sys.argv[1]); from grader.io.array_cache import package_stamp; "
         "print(package_stamp())")


def test_the_code_stamp_sees_a_changed_module_even_where_every_time_is_the_same(tmp_path):
    """Modules' sizes and times stand for their contents, as Python's bytecode check has them,
    except where a build set every time alike (Nix, reproducible builds): contents then."""
    import shutil

    copy = tmp_path / "copy"
    shutil.copytree(ROOT / "grader", copy / "grader", ignore=shutil.ignore_patterns("__pycache__"))

    def stamp() -> str:
        proc = subprocess.run([sys.executable, "-I", "-B", "-c", STAMP, str(copy)], capture_output=True, text=True,
                              timeout=120)
        assert proc.returncode == 0, proc.stderr
        return proc.stdout.strip()

    modules = sorted(copy.rglob("*.py"))
    for path in modules:
        os.utime(path, ns=(10**18, 10**18))
    first = stamp()
    target = copy / "grader" / "report" / "wording.py"
    text = target.read_text()
    i = text.index("the")
    target.write_text(text[:i] + "tha" + text[i + 3:])  # one letter: the same size
    os.utime(target, ns=(10**18, 10**18))
    assert stamp() != first
    with_times = stamp()
    os.utime(target, ns=(10**18 + 1, 10**18 + 1))  # the times differ now: they decide
    assert stamp() != with_times
