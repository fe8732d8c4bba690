"""glgrade doctor: what it finds on this machine, and a driver that draws wrongly is caught."""
from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np

from grader.commands.doctor import compare_with_shipped, reference_scene_render, shipped_reference_path

ROOT = Path(__file__).resolve().parents[2]


def _shipped():
    with np.load(shipped_reference_path()) as data:
        return {k: data[k] for k in data.files}


def test_this_driver_draws_the_shipped_reference_scene(ctx):
    # Fails after a change to the reference shaders or the scene: scripts/doctor_reference.py redraws it.
    check = compare_with_shipped(*reference_scene_render(ctx), _shipped())
    assert check.ok, check.found


def test_a_driver_that_draws_otherwise_is_caught(ctx):
    colour, coverage, probe_coverage, band = reference_scene_render(ctx)
    shipped = _shipped()
    # softpipe's old symptom: the picture right, the geometry probe (grading's masks) empty.
    empty_probe = compare_with_shipped(colour, coverage, np.zeros_like(probe_coverage), band, shipped)
    assert not empty_probe.ok and "probe's on 1564" in empty_probe.found and "--renderer software" in empty_probe.advice
    brighter = colour.copy()
    brighter[coverage] += 5 / 255  # past a check's 4/255 pixel threshold everywhere
    check = compare_with_shipped(brighter, coverage, probe_coverage, band, shipped)
    assert not check.ok and "5.0" in check.found
    nan = colour.copy()
    nan[coverage & ~band] = np.nan
    assert not compare_with_shipped(nan, coverage, probe_coverage, band, shipped).ok


def _doctor(**env):
    return subprocess.run([sys.executable, "-m", "grader.cli", "doctor"], capture_output=True, text=True,
                          cwd=ROOT, timeout=300, env={**os.environ, **env})


def test_doctor_reports_every_part_and_what_to_do():
    out = _doctor()
    assert out.returncode == 0, out.stdout + out.stderr
    lines = out.stdout.splitlines()
    for name in ("EGL devices", "grading's device", "OpenGL 3.3 core context", "reference render",
                 "compatibility context", "disk cache"):
        assert any(line.startswith("[ok  ] " + name) for line in lines), out.stdout
    assert "Mesa's software renderer" in out.stdout and "OpenGL 4.5" in out.stdout
    assert os.environ["GLGRADE_CACHE_DIR"] in out.stdout  # the suite's own cache folder, with its size
    assert lines[-1] == "glgrade can grade here."
    # A machine whose EGL device cannot be had: the failure, what to do, exit 2.
    broken = _doctor(GLCONTEXT_DEVICE_INDEX="9")
    assert broken.returncode == 2 and "[FAIL] OpenGL 3.3 core context" in broken.stdout
    assert "-> " in broken.stdout and "cannot grade as the course does here" in broken.stdout
