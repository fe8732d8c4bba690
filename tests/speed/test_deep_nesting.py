"""Values nested thousands deep (issue 24, item 5): in a cache entry a miss, in a lab, scene or
profile the teacher's error naming the file, never a RecursionError."""
from __future__ import annotations

import hashlib
import json
import sys
from pathlib import Path

import pytest

from grader.io import toml_cache
from grader.model.errors import LabError, SceneError

from .entries import content, plant

DEEP = "[" * 5000 + "]" * 5000


@pytest.fixture
def cache(tmp_path, monkeypatch):
    monkeypatch.setenv("GLGRADE_CACHE_DIR", str(tmp_path / "cache"))
    return tmp_path / "cache" / "toml"


def test_a_cache_entry_nested_past_the_parsers_depth_is_a_miss(cache):
    text = 'name = "x"\n'
    assert toml_cache.loads(text) == {"name": "x"}
    (entry,) = cache.glob("*.json")
    key = entry.stem
    # A whole entry, of the right format, key and text, whose value JSON cannot read back:
    plant(entry, ('{"format": "%s", "key": "%s", "text": %s, "value": {"a": %s}}'
                  % (toml_cache.FORMAT, key, json.dumps(text), DEEP)).encode())
    assert toml_cache.loads(text) == {"name": "x"}  # parsed again: `labs`, `check`, `batch` used to die here
    assert json.loads(content(entry))["value"] == {"name": "x"}  # and written again


def test_toml_nested_too_deeply_is_a_syntax_error_of_the_file(cache):
    with pytest.raises(toml_cache.TOMLSyntaxError, match="nested too deeply"):
        toml_cache.loads("a = " + DEEP)
    depth = sys.getrecursionlimit() // 4  # deep, but within what tomllib and JSON read: kept and read back
    value = toml_cache.loads("a = " + "[" * depth + "]" * depth)
    assert toml_cache.loads("a = " + "[" * depth + "]" * depth) == value


def test_a_lab_scene_or_profile_nested_too_deeply_is_its_files_error(tmp_path):
    from grader.io.labs import load_lab
    from grader.io.profiles import load_profile
    from grader.io.scenes import load_scene

    lab = tmp_path / "deep-lab"
    lab.mkdir()
    (lab / "lab.toml").write_text(f'id = "deep-lab"\nfiles = {DEEP}\n')
    with pytest.raises(LabError) as info:
        load_lab(lab)
    assert str(lab / "lab.toml") in str(info.value) and "nested too deeply" in str(info.value)
    scene = tmp_path / "deep.toml"
    scene.write_text(f"name = \"deep\"\n[camera]\neye = {DEEP}\n")
    with pytest.raises(SceneError) as info:  # the worker's "lab" error: lab-error, not grader-failed
        load_scene(scene)
    assert str(scene) in str(info.value) and "nested too deeply" in str(info.value)
    profile = tmp_path / "deep-profile.toml"
    profile.write_text(f'name = "deep"\n[constants]\nk = {DEEP}\n')
    with pytest.raises(LabError) as info:
        load_profile(str(profile))
    assert str(profile) in str(info.value) and "nested too deeply" in str(info.value)
