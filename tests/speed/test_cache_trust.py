"""Whose cache root is trusted (io/cache_files.py root_problem): no folder on the way that others
may write, no symlink another user made, never among a submission's files, never relative."""
from __future__ import annotations

import json
import os
import sys
from pathlib import Path

import numpy as np
import pytest

from grader.io import array_cache, cache_files
from grader.isolation.spawn import pinned_cache, worker_environment

from .entries import content, forge, plant
from grader.model.request import GradingRequest

SCHEMA = {"values": ("<f4", (None,))}
VALUES = {"values": np.arange(4, dtype="<f4")}


@pytest.fixture
def fresh(monkeypatch):
    """cache_files' per-process verdicts and exclusions, empty for the test and restored after it."""
    monkeypatch.setattr(cache_files, "_verdicts", {})
    monkeypatch.setattr(cache_files, "_excluded", [])
    monkeypatch.setattr(cache_files, "_secret", {})


def _use(monkeypatch, root):
    monkeypatch.setenv("GLGRADE_CACHE_DIR", str(root))
    cache_files._verdicts.clear()


def test_an_entry_under_a_group_writable_folder_is_not_read(tmp_path, monkeypatch, fresh):
    shared = tmp_path / "course"
    shared.mkdir(mode=0o700)
    _use(monkeypatch, shared / "cache")
    assert array_cache.store("k", VALUES, kind="scenes")  # a valid entry, as a forger would write it
    assert array_cache.load("k", SCHEMA, kind="scenes") is not None
    shared.chmod(0o770)  # a course folder the group may write: anyone in it could replace cache/
    cache_files._verdicts.clear()
    assert array_cache.load("k", SCHEMA, kind="scenes") is None
    assert "writable by its group" in cache_files.root_problem()
    assert not array_cache.store("k2", VALUES, kind="scenes")
    assert pinned_cache(dict(os.environ)) == "off"  # and no worker is given it


def test_a_sticky_world_writable_folder_on_the_way_is_trusted(tmp_path, monkeypatch, fresh):
    public = tmp_path / "public"
    public.mkdir()
    public.chmod(0o1777)  # like /tmp: others may add names, not replace ours
    _use(monkeypatch, public / "mine" / "cache")
    assert cache_files.root_problem() is None
    assert array_cache.store("k", VALUES, kind="scenes")
    assert (public / "mine").stat().st_mode & 0o777 == 0o700  # made private, parents included
    public.chmod(0o777)  # no sticky bit: anyone could rename mine/ away and put theirs there
    cache_files._verdicts.clear()
    assert "writable by others" in cache_files.root_problem()


@pytest.mark.skipif(not hasattr(os, "geteuid") or os.geteuid() != 0, reason="making another user's files needs root")
def test_a_symlink_or_folder_another_user_owns_is_refused(tmp_path, monkeypatch, fresh):
    target = tmp_path / "filled-by-a-batch"
    target.mkdir(mode=0o700)
    link = tmp_path / "cache"
    link.symlink_to(target)
    _use(monkeypatch, link)
    assert cache_files.root_problem() is None  # this user's own symlink, to this user's own folder
    os.lchown(link, 65534, 65534)
    cache_files._verdicts.clear()
    assert "symlink that another user" in cache_files.root_problem()
    os.lchown(link, 0, 0)
    os.chown(target, 65534, 65534)
    cache_files._verdicts.clear()
    assert "belongs to another user" in cache_files.root_problem()


def test_a_cache_among_a_submissions_files_is_never_used(tmp_path, monkeypatch, fresh):
    out = tmp_path / "results"
    student = out / "work" / "mallory"
    student.mkdir(parents=True, mode=0o700)
    link = tmp_path / "cache"
    link.symlink_to(student)  # this user's own symlink, but into what a batch unpacks
    _use(monkeypatch, link)
    assert array_cache.store("k", VALUES, kind="scenes")  # the unpacked files are this user's: "private"
    cache_files.exclude(out)
    assert array_cache.load("k", SCHEMA, kind="scenes") is None
    assert cache_files.root_problem() == f"it is inside {out.resolve()}, whose files a submission controls"
    assert worker_environment(dict(os.environ), tmp_path / "w")["GLGRADE_CACHE_DIR"] == "off"
    # and a cache root that holds a submission's folder
    assert cache_files.root_problem(tmp_path.parent) == f"it holds {out.resolve()}, whose files a submission controls"


@pytest.mark.parametrize("environ", [{"XDG_CACHE_HOME": ".cache", "HOME": "/h"}, {"XDG_CACHE_HOME": "", "HOME": "/h"},
                                     {"XDG_CACHE_HOME": "rel/x", "HOME": "/h"}])
def test_a_relative_xdg_cache_home_is_ignored(environ):
    assert cache_files.cache_root(environ) == cache_files.Path("/h/.cache/glgrade")


def test_a_relative_home_is_ignored():
    import pwd

    home = pwd.getpwuid(os.geteuid()).pw_dir
    for value in (".", "student", ""):
        assert cache_files.cache_root({"HOME": value}) == cache_files.Path(home) / ".cache" / "glgrade"


def test_the_early_worker_is_not_taken_once_its_cache_is_found_among_the_submissions_files(tmp_path, monkeypatch,
                                                                                          fresh):
    from grader.isolation import spawn

    student = tmp_path / "student"
    student.mkdir()
    _use(monkeypatch, student / ".cache")
    started = spawn.start_worker(memory_mb=0, env=None)
    try:
        assert started.cache == str((student / ".cache").resolve())
        monkeypatch.setattr(spawn, "_early", [started])
        cache_files.exclude(student)  # `glgrade check lab student/` learns the folder after the worker started
        assert spawn.take_early(0, None) is None  # discarded: a worker started now gets the cache "off"
        assert started.proc.poll() is not None
    finally:
        spawn.discard(started)


def test_the_command_line_says_once_why_the_cache_is_not_used(tmp_path):
    import subprocess

    shared = tmp_path / "course"
    shared.mkdir(mode=0o770)
    shared.chmod(0o770)
    env = {**os.environ, "GLGRADE_CACHE_DIR": str(shared / "cache")}
    out = subprocess.run([sys.executable, "-m", "grader.cli", "labs"], capture_output=True, text=True, env=env,
                         timeout=120)
    assert out.returncode == 0 and "lighting-terms" in out.stdout
    assert out.stderr.count("not using the disk cache") == 1
    assert f"{shared} is writable by its group" in out.stderr
    assert not (shared / "cache").exists()  # nothing written there either


# -- the install's secret and the entries' MAC ------------------------------------------------

BLACK = """#version 330 core
in vec3 vPos;
in vec3 vNormal;
out vec4 colour;
void main() { colour = vec4(0.0, 0.0, 0.0, 1.0); }
"""


def test_the_secret_is_made_private_and_refused_when_others_could_read_or_replace_it(tmp_path, monkeypatch, fresh):
    state = tmp_path / "home" / "state"
    monkeypatch.setenv("GLGRADE_STATE_DIR", str(state))
    _use(monkeypatch, tmp_path / "home" / "cache")
    assert array_cache.store("k", VALUES, kind="scenes")
    secret = state / cache_files.SECRET_NAME
    assert secret.stat().st_mode & 0o777 == 0o600 and state.stat().st_mode & 0o777 == 0o700
    assert len(secret.read_bytes()) == cache_files.SECRET_BYTES
    assert array_cache.load("k", SCHEMA, kind="scenes") is not None

    def refused(why):
        cache_files._verdicts.clear()
        cache_files._secret.clear()
        assert array_cache.load("k", SCHEMA, kind="scenes") is None
        assert why in cache_files.root_problem()

    secret.chmod(0o640)  # the group could read it, so sign forged entries
    refused("is not a private file of this user's (mode 0640")
    secret.chmod(0o600)
    state.chmod(0o770)  # the group could put its own secret there
    refused(f"the folder of its secret, {state}: {state} is writable by its group")
    state.chmod(0o700)
    secret.rename(state / "elsewhere")
    secret.symlink_to(state / "elsewhere")
    refused("is not a regular file")
    # A secret inside the cache could be planted with the entries it signs.
    monkeypatch.setenv("GLGRADE_STATE_DIR", str(tmp_path / "home" / "cache" / "key"))
    refused("is inside the cache")
    # Among a submission's files: as the cache itself.
    monkeypatch.setenv("GLGRADE_STATE_DIR", str(tmp_path / "home" / "student" / "state"))
    cache_files.exclude(tmp_path / "home" / "student")
    refused("whose files a submission controls")


def _reference_renders(cache):
    """The scene entries that hold a reference or mutant render (a colour and a depth array)."""
    from grader.grading import warm_cache

    found = []
    for entry in sorted(cache.glob(f"*{array_cache.SUFFIX}")):
        header = json.loads(content(entry).split(b"\n", 1)[0])
        if [name for name, _ in header["arrays"]] == ["colour", "depth"]:
            found.append((entry, header))
    assert found and warm_cache.KIND == cache.name
    return found


def _black_everywhere(entry, header):
    """The entry's content with every render black, opaque: what a forger who wants a black shader to pass writes."""
    shapes = dict((name, tuple(shape)) for name, shape in header["arrays"])
    colour = np.zeros(shapes["colour"], dtype="float32")
    colour[..., 3] = 1.0
    depth = np.frombuffer(content(entry), dtype="float32", offset=len(content(entry)) - 4 * int(np.prod(shapes["depth"])))
    return array_cache.encode(header["key"], {"colour": colour, "depth": depth.reshape(shapes["depth"])})


def _old_format(payload: bytes) -> bytes:
    """``payload`` written as format 3 did, which every entry was before the MAC: no MAC line and
    a CRC-32 over the key and arrays in the header, valid, as the forger can compute it."""
    import zlib

    head, body = payload.split(b"\n", 1)
    header = json.loads(head)
    crc, offset = zlib.crc32(header["key"].encode()), 0
    for name, shape in header["arrays"]:
        dtype = np.dtype("float32")
        size = int(np.prod(shape)) * dtype.itemsize
        crc = zlib.crc32(f"|{name}|{dtype.str}|{tuple(shape)}|".encode(), crc)
        crc = zlib.crc32(body[offset:offset + size], crc)
        offset += size
    old = {"format": "glgrade-arrays-3", "key": header["key"], "digest": f"{crc:08x}", "arrays": header["arrays"]}
    return json.dumps(old).encode() + b"\n" + body


def test_forged_reference_renders_without_this_installs_mac_give_a_black_shader_no_marks(ctx, tmp_path, monkeypatch,
                                                                                          fresh):
    """The attack of issue 24 item 1 behind every folder check: entries with black references,
    well formed, of the right key, with a valid CRC (as format 3 wanted) or a MAC under the
    forger's own secret, are misses; only the same entries signed with this install's secret
    (which the forger cannot read) would have given the black shader marks."""
    from grader.grading.session import GradingSession
    from grader.io.labs import find_lab

    monkeypatch.setenv("GLGRADE_STATE_DIR", str(tmp_path / "state"))
    _use(monkeypatch, tmp_path / "cache")
    lab = find_lab("lighting-terms")
    correct = Path(__file__).resolve().parents[2] / "examples" / "submissions" / "phong-correct"
    black = tmp_path / "black"
    black.mkdir()
    (black / "phong.vert").write_text((correct / "phong.vert").read_text())
    (black / "phong.frag").write_text(BLACK)

    honest = GradingSession(ctx, disk_cache=False, repair_budget=0).grade(GradingRequest.of(lab), black).score
    assert honest == 0
    GradingSession(ctx, repair_budget=0).grade(GradingRequest.of(lab), correct)  # fills the cache
    renders = _reference_renders(tmp_path / "cache" / "scenes")
    forged = [(entry, _black_everywhere(entry, header)) for entry, header in renders]

    for write in (lambda entry, payload: entry.write_bytes(_old_format(payload)), forge):
        for entry, payload in forged:
            write(entry, payload)
        assert GradingSession(ctx, repair_budget=0).grade(GradingRequest.of(lab), black).score == honest
    for entry, payload in forged:  # the contrast: the same forgery, signed as only the grader could
        plant(entry, payload)
    assert GradingSession(ctx, repair_budget=0).grade(GradingRequest.of(lab), black).score > 0
