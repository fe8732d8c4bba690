"""Grading pins its renderer: Mesa's software device among EGL's, unless asked otherwise."""
from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from grader.gl.context import (RENDERER_ENV, RENDERERS, EGLDevice, RendererInfo, choose_device, egl_devices,
                               renderer_choice, renderer_info)
from grader.model.errors import GLUnavailableError

ROOT = Path(__file__).resolve().parents[2]
CORRECT = ROOT / "examples" / "submissions" / "phong-correct"
GPU = EGLDevice(0, ("EGL_EXT_device_drm", "EGL_EXT_device_drm_render_node"), "/dev/dri/card0")
SOFTWARE = EGLDevice(1, ("EGL_MESA_device_software",))


def test_this_machine_lists_mesas_software_device_and_grading_draws_on_it(ctx):
    devices = egl_devices()
    assert any(d.software for d in devices), devices
    chosen = choose_device("software")
    assert chosen.software and chosen in devices
    assert ctx.egl_device == chosen and renderer_info(ctx).software
    assert "pipe" in renderer_info(ctx).renderer  # llvmpipe or softpipe: Mesa's software rasterisers


def test_software_is_chosen_whatever_comes_first_and_native_takes_the_first():
    assert RENDERERS["software"]((GPU, SOFTWARE)) is SOFTWARE
    assert RENDERERS["native"]((GPU, SOFTWARE)) is GPU


def test_a_machine_without_the_software_device_is_told_how_to_install_it():
    with pytest.raises(GLUnavailableError) as err:
        RENDERERS["software"]((GPU,))
    text = str(err.value)
    assert "apt-get install" in text and "libgl1-mesa-dri" in text and "dnf install" in text
    assert "--renderer native" in text and "/dev/dri/card0" in text  # what was found instead
    with pytest.raises(GLUnavailableError, match="EGL lists no device"):
        RENDERERS["native"](())


def test_the_choice_comes_from_the_option_then_the_environment(monkeypatch):
    monkeypatch.delenv(RENDERER_ENV, raising=False)
    assert renderer_choice() == "software"
    monkeypatch.setenv(RENDERER_ENV, "Native")
    assert renderer_choice() == "native" and renderer_choice("software") == "software"
    with pytest.raises(GLUnavailableError, match="unknown renderer 'gpu'.*software, native"):
        renderer_choice("gpu")


def test_a_report_names_a_native_driver_as_such():
    native = str(RendererInfo("NVIDIA H100/PCIe/SSE2", "4.6.0 NVIDIA 550", "NVIDIA Corporation", software=False))
    assert native.startswith("NVIDIA H100/PCIe/SSE2 / OpenGL 4.6.0") and "not Mesa's software renderer" in native
    assert str(RendererInfo("llvmpipe (LLVM 15)", "4.5", "Mesa")) == "llvmpipe (LLVM 15) / OpenGL 4.5"


def test_a_device_index_forced_for_glcontext_cannot_undo_the_pin(monkeypatch):
    from grader.gl.context import create_context

    monkeypatch.setenv("GLCONTEXT_DEVICE_INDEX", str(choose_device("software").index + 7))
    with pytest.raises(GLUnavailableError, match="GLCONTEXT_DEVICE_INDEX"):
        create_context()


def _check(*options, env=None):
    return subprocess.run([sys.executable, "-m", "grader.cli", *options], capture_output=True, text=True,
                          cwd=ROOT, timeout=300, env={**os.environ, **(env or {})})


def test_check_renderer_option_reaches_the_worker_and_the_report(tmp_path):
    out = _check("check", "lighting-terms", str(CORRECT), "--renderer", "native", "--json", str(tmp_path / "r.json"))
    assert out.returncode == 0, out.stdout + out.stderr
    # This machine's first EGL device is Mesa's software one: native grades on it, and says nothing more.
    renderer = json.loads((tmp_path / "r.json").read_text())["renderer"]
    assert "pipe" in renderer and "not Mesa's software renderer" not in renderer
    bad = _check("check", "lighting-terms", str(CORRECT), "--renderer", "gpu")
    assert bad.returncode == 2 and "unknown renderer 'gpu'" in bad.stderr and "Traceback" not in bad.stderr
    env_bad = _check("labs", env={RENDERER_ENV: "gpu"})
    assert env_bad.returncode == 2 and "GLGRADE_RENDERER" in env_bad.stderr


def test_each_operating_system_is_told_what_to_do():
    from grader.gl.context import INSTALL_HINT, install_hint

    assert install_hint("linux") == INSTALL_HINT and "apt-get install libegl1" in INSTALL_HINT
    mac = install_hint("darwin")
    assert "no EGL" in mac and "docker run" in mac and "libgl1-mesa-dri" in mac and "pip install glgrade" in mac
    windows = install_hint("win32")
    assert "WSL2" in windows and "apt-get install" in windows and "d3d12" in windows
