"""Parsed TOML from the disk cache: tomllib's parse exactly, only for the very text, never trusted blindly."""
from __future__ import annotations

import json
import math
import os
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

from grader.io import toml_cache

from .entries import content, forge, plant

ROOT = Path(__file__).resolve().parents[2]

# Values a lab, scene or catalogue file holds, and the corners of what JSON must keep.
TEXT = '''
id = "lab-\\u00e9t\\u00e9"  # a comment
title = """two
lines"""
big = 123456789012345678901234567890
negative = -0.0
tiny = 5e-324
third = 0.1
nan = nan
inf = -inf
flags = [true, false]
nested = [[1, 2.5], ["a", "b"]]
inline = { x = 1, y = [0.25, 0.5, 1.0] }

[[check]]
id = "ambient"
tolerance = { mean = 0.01, max = 0.05 }

[[check]]
id = "diffuse"
'''


@pytest.fixture
def cache(tmp_path, monkeypatch):
    monkeypatch.setenv("GLGRADE_CACHE_DIR", str(tmp_path / "cache"))
    return tmp_path / "cache" / "toml"


def _same(a, b) -> bool:  # equality with NaN equal to NaN and -0.0 told from 0.0
    if isinstance(a, float) and isinstance(b, float):
        return (math.isnan(a) and math.isnan(b)) or (a == b and math.copysign(1, a) == math.copysign(1, b))
    if type(a) is not type(b):
        return False
    if isinstance(a, dict):
        return list(a) == list(b) and all(_same(a[k], b[k]) for k in a)
    if isinstance(a, list):
        return len(a) == len(b) and all(_same(x, y) for x, y in zip(a, b))
    return a == b


def test_a_cached_parse_is_tomllibs_exactly(cache):
    first = toml_cache.loads(TEXT)  # a miss: parsed and kept
    assert len(list(cache.glob("*.json"))) == 1
    again = toml_cache.loads(TEXT)  # a hit
    truth = tomllib.loads(TEXT)
    assert _same(first, truth) and _same(again, truth)
    again["check"].append("changed")  # a caller's copy: the next reader gets its own
    assert _same(toml_cache.loads(TEXT), truth)


def test_an_entry_is_used_only_for_its_own_text(cache):
    toml_cache.loads(TEXT)
    entry = next(cache.glob("*.json"))
    data = json.loads(content(entry))
    # Another file's parse under this text's name (with this install's MAC, as only the grader
    # could write it): the text it holds is not this one.
    forged = {**data, "text": "id = 'other'\n", "value": {"id": "other"}}
    plant(entry, json.dumps(forged).encode())
    assert toml_cache.loads(TEXT)["id"] == "lab-été"
    # The same text with a planted value, signed by anyone but this install: a miss.
    forge(entry, json.dumps({**data, "value": {"id": "planted"}}).encode())
    assert toml_cache.loads(TEXT)["id"] == "lab-été"
    # Damaged, or of another format: a miss, parsed again and written again.
    for damaged in (b"{\"format\": ", json.dumps({**data, "format": "glgrade-toml-0"}).encode(), b"\xff\xfe"):
        plant(entry, damaged)
        assert toml_cache.loads(TEXT)["id"] == "lab-été"
        assert json.loads(content(entry))["format"] == toml_cache.FORMAT


def test_a_folder_others_may_write_is_not_read(cache):
    toml_cache.loads(TEXT)
    entry = next(cache.glob("*.json"))
    data = json.loads(content(entry))
    plant(entry, json.dumps({**data, "value": {"id": "planted"}}).encode())  # signed, even: the folder decides
    os.chmod(cache, 0o777)
    try:
        assert toml_cache.loads(TEXT)["id"] == "lab-été"
    finally:
        os.chmod(cache, 0o700)
    os.chmod(entry, 0o666)
    assert toml_cache.loads(TEXT)["id"] == "lab-été"


def test_invalid_toml_is_refused_every_time_and_never_kept(cache):
    for _ in range(2):
        with pytest.raises(toml_cache.TOMLSyntaxError, match="line 2"):
            toml_cache.loads('id = "x"\nbroken = \n')
    assert not cache.exists() or not list(cache.glob("*.json"))


def test_dates_are_parsed_but_not_kept(cache):
    assert str(toml_cache.loads("due = 2026-12-15\n")["due"]) == "2026-12-15"
    assert not cache.exists() or not list(cache.glob("*.json"))


def test_cache_off_writes_nothing(tmp_path, monkeypatch):
    monkeypatch.setenv("GLGRADE_CACHE_DIR", "off")
    assert _same(toml_cache.loads(TEXT), tomllib.loads(TEXT))
    assert not any(tmp_path.iterdir())


LOAD_LAB = """
import sys
from grader.io.labs import find_lab
from grader.io.scenes import load_scene_by_name
lab = find_lab("lighting-terms")
for check in lab.checks:
    load_scene_by_name(check.scene)
print("tomllib" in sys.modules)
"""


def test_a_warm_cache_reads_a_lab_and_its_scenes_without_tomllib(tmp_path):
    env = {**os.environ, "GLGRADE_CACHE_DIR": str(tmp_path / "cache")}
    runs = [subprocess.run([sys.executable, "-c", LOAD_LAB], capture_output=True, text=True, env=env, cwd=ROOT,
                           timeout=120) for _ in range(2)]
    assert [r.stdout.split() for r in runs] == [["True"], ["False"]], [r.stderr for r in runs]
