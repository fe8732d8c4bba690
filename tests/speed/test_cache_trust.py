"""Whose cache root is trusted (io/cache_files.py root_problem): no folder on the way that others
may write, no symlink another user made, never among a submission's files, never relative."""
from __future__ import annotations

import os
import sys

import numpy as np
import pytest

from grader.io import array_cache, cache_files
from grader.isolation.spawn import pinned_cache, worker_environment

SCHEMA = {"values": ("<f4", (None,))}
VALUES = {"values": np.arange(4, dtype="<f4")}


@pytest.fixture
def fresh(monkeypatch):
    """cache_files' per-process verdicts and exclusions, empty for the test and restored after it."""
    monkeypatch.setattr(cache_files, "_verdicts", {})
    monkeypatch.setattr(cache_files, "_excluded", [])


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
        monkeypatch.setattr(spawn, "_early", started)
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
