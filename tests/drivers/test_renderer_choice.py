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


# -- a lab's own renderer key ---------------------------------------------------------------

def _lab_copy(root: Path, renderer: str | None) -> Path:
    """A course folder holding lighting-terms with ``renderer = ...`` written into its lab.toml."""
    import shutil

    lab = root / "labs" / "lighting-terms"
    shutil.copytree(ROOT / "labs" / "lighting-terms", lab)
    if renderer is not None:
        toml = lab / "lab.toml"
        toml.write_text(f'renderer = "{renderer}"\n' + toml.read_text())
    return lab


def test_a_lab_names_its_renderer_and_a_wrong_name_is_the_teachers_error(tmp_path):
    from grader.io.labs import load_lab
    from grader.model.errors import LabError
    from grader.model.lab import RENDERER_NAMES

    assert tuple(RENDERERS) == RENDERER_NAMES  # every name a lab may give picks a device
    assert load_lab(_lab_copy(tmp_path / "a", None)).renderer is None
    assert load_lab(_lab_copy(tmp_path / "b", "native")).renderer == "native"
    with pytest.raises(LabError, match=r"renderer.*'software', 'native', got 'gpu'"):
        load_lab(_lab_copy(tmp_path / "c", "gpu"))


def test_the_option_and_the_environment_come_before_the_labs_renderer(monkeypatch):
    from grader.gl.context import lab_renderer_choice

    assert lab_renderer_choice(None) == "software"  # nothing said: Mesa's software renderer
    assert lab_renderer_choice("native") == "native"  # the lab's key, with no option or variable
    assert lab_renderer_choice("native", "software") == "software"  # --renderer / GLGRADE_RENDERER win
    assert lab_renderer_choice("software", "Native") == "native"
    with pytest.raises(GLUnavailableError, match="unknown renderer 'gpu'"):
        lab_renderer_choice(None, "gpu")


def test_a_worker_moves_to_the_labs_renderer_and_grades_there(tmp_path):
    """check on a lab that says renderer = "native": the worker, started on the software device,
    releases its context and grades on EGL's first device (here Mesa's software one again, the
    only device this machine lists, so the verdicts and the report are the software ones)."""
    _lab_copy(tmp_path / "course", "native")
    env = {k: v for k, v in os.environ.items() if k != RENDERER_ENV}
    out = subprocess.run([sys.executable, "-m", "grader.cli", "--course", str(tmp_path / "course"), "check",
                          "lighting-terms", str(CORRECT), "--json", str(tmp_path / "r.json")],
                         capture_output=True, text=True, cwd=ROOT, timeout=300, env=env)
    assert out.returncode == 0, out.stdout + out.stderr
    result = json.loads((tmp_path / "r.json").read_text())
    assert result["checks"] and all(c["passed"] for c in result["checks"]) and not result["errors"]
    assert "pipe" in result["renderer"] and "not Mesa's software renderer" not in result["renderer"]


def test_where_no_worker_can_start_the_student_is_told_where_glgrade_runs(monkeypatch):
    """Native Windows has neither the worker's sandbox (setsid, rlimits) nor EGL: the worker is
    refused with what to do (WSL2), a GraderError the commands print without a traceback.  Not
    run on Windows: this machine stands in for it by the two facts the code reads."""
    from grader.isolation import spawn

    monkeypatch.setattr(spawn, "POSIX", False)
    monkeypatch.setattr(sys, "platform", "win32")
    with pytest.raises(GLUnavailableError, match="WSL2"):
        spawn.start_worker()
