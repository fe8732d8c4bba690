"""A real glgrade wheel, installed in a real venv away from the checkout, for the deployment tests.

Built once per session (sdist, then the wheel from the sdist, about 3 s) and
installed once (about 1 s).  Nothing is downloaded: the wheel is built without
build isolation and installed with ``--no-deps --no-index``; its dependencies
(moderngl, numpy, ...) come from the developer's venv through a ``.pth`` file
naming that venv's site-packages.  A plain path in a .pth file does not run the
.pth files inside it, so the checkout's editable-install hook stays out, and
the test asserts that ``grader`` is imported from the new venv.
"""
from __future__ import annotations

import os
import shutil
import subprocess
import sys
import sysconfig
from dataclasses import dataclass
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
EXAMPLE = ROOT / "examples" / "submissions" / "phong-correct"
COMPILE_ERROR = ROOT / "tests" / "submissions" / "faulty" / "compile-error"
EMISSION = "material.emission.rgb + "  # removed from the example: the emission-missing mistake


def write_faulty(folder: Path) -> Path:
    shutil.copytree(EXAMPLE, folder)
    frag = folder / "phong.frag"
    assert frag.read_text().count(EMISSION) == 1
    frag.write_text(frag.read_text().replace(EMISSION, ""))
    return folder


def dev_site_packages() -> str:
    return sysconfig.get_paths()["purelib"]


def clean_env(**extra: str) -> dict[str, str]:
    """The environment of a user who has only the installed glgrade: no course, no checkout on the path."""
    env = {k: v for k, v in os.environ.items() if k not in ("GLGRADE_ROOT", "PYTHONPATH", "PYTHONHOME")}
    env["PIP_DISABLE_PIP_VERSION_CHECK"] = "1"
    env.update(extra)
    return env


def make_venv(path: Path, *, with_pip: bool = False) -> Path:
    """A venv whose dependencies come from the developer's venv (see the module's note)."""
    args = [sys.executable, "-m", "venv"] + ([] if with_pip else ["--without-pip"]) + [str(path)]
    subprocess.run(args, check=True, capture_output=True)
    python = path / "bin" / "python"
    purelib = subprocess.run([python, "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
                             check=True, capture_output=True, text=True).stdout.strip()
    Path(purelib, "glgrade-test-dependencies.pth").write_text(dev_site_packages() + "\n")
    return path


def pip_install_wheel(venv: Path, wheel: Path) -> None:
    subprocess.run([sys.executable, "-m", "pip", "--python", str(venv / "bin" / "python"), "install", "-q",
                    "--no-deps", "--no-index", "--disable-pip-version-check", str(wheel)],
                   check=True, capture_output=True, env=clean_env())


@dataclass(frozen=True)
class Built:
    sdist: Path
    wheel: Path


@dataclass(frozen=True)
class Installed:
    venv: Path
    workdir: Path  # an empty folder away from the checkout, to run commands in

    @property
    def glgrade(self) -> Path:
        return self.venv / "bin" / "glgrade"

    def run(self, *args, env=None, cwd=None, check=False) -> subprocess.CompletedProcess:
        proc = subprocess.run([str(self.glgrade), *map(str, args)], cwd=cwd or self.workdir, env=env or clean_env(),
                              capture_output=True, text=True, timeout=300)
        if check and proc.returncode != 0:
            raise AssertionError(f"glgrade {args} exited {proc.returncode}:\n{proc.stdout}\n{proc.stderr}")
        return proc


@pytest.fixture(scope="session")
def built(tmp_path_factory) -> Built:
    from grader.commands.wheel import build_sdist_and_wheel

    sdist, wheel = build_sdist_and_wheel(tmp_path_factory.mktemp("dist"), ROOT)
    assert sdist is not None, "the offline build needs setuptools >= 77 in the test venv (the test extra)"
    return Built(sdist, wheel)


@pytest.fixture(scope="session")
def installed(tmp_path_factory, built) -> Installed:
    base = tmp_path_factory.mktemp("installed")
    venv = make_venv(base / "venv")
    pip_install_wheel(venv, built.wheel)
    workdir = base / "elsewhere"
    workdir.mkdir()
    return Installed(venv, workdir)
