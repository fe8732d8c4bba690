"""Building glgrade's wheel from a checkout, for deployments that ship it (Gradescope's zip).

The wheel is built the way a release would be: an sdist from the source tree,
then the wheel from the sdist, so that what a deployment installs is known to
carry the grading data (setup.py copies labs/, scenes/, reference_shaders/
into the package).  Nothing is downloaded: the build runs without build
isolation, with this interpreter's setuptools (>= 77, the `test` extra).
"""
from __future__ import annotations

import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

from ..io.locations import checkout_root
from ..model.errors import GraderError

# What the sdist is made from (MANIFEST.in says what it keeps of it).
SOURCE_ITEMS = ("pyproject.toml", "setup.py", "MANIFEST.in", "README.md", "grader", "labs", "scenes",
                "reference_shaders", "docs", "examples")
_IGNORE = shutil.ignore_patterns("__pycache__", "*.pyc", "*.egg-info", ".*")


def _run(args: list[str], cwd: Path) -> str:
    proc = subprocess.run(args, cwd=cwd, capture_output=True, text=True)
    if proc.returncode != 0:
        tail = "\n".join((proc.stdout + proc.stderr).strip().splitlines()[-15:])
        raise GraderError(f"building the wheel failed ({' '.join(args[:4])} ...):\n{tail}")
    return proc.stdout


def build_sdist_and_wheel(out_dir: Path, source: Path | None = None) -> tuple[Path, Path]:
    """(sdist, wheel) of the checkout ``source`` (default: the one glgrade runs from), in ``out_dir``."""
    source = source or checkout_root()
    if source is None:
        raise GraderError("glgrade is not running from a source checkout, so it cannot build its wheel; "
                          "pass --wheel with the glgrade wheel you installed")
    try:
        import setuptools

        if int(setuptools.__version__.split(".")[0]) < 77:
            raise ImportError(setuptools.__version__)
    except ImportError as exc:
        raise GraderError(f"building the wheel needs setuptools >= 77 in {sys.executable} "
                          f"(found {exc or 'none'}; pip install 'setuptools>=77'), or pass --wheel") from None
    out_dir = Path(out_dir).resolve()
    out_dir.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(prefix="glgrade-build-") as tmp:
        tree = Path(tmp) / "src"
        tree.mkdir()
        for name in SOURCE_ITEMS:
            item = Path(source) / name
            if item.is_dir():
                shutil.copytree(item, tree / name, ignore=_IGNORE)
            elif item.is_file():
                shutil.copy2(item, tree / name)
        code = "import sys, setuptools.build_meta as b; print(b.build_sdist(sys.argv[1]))"
        sdist = out_dir / _run([sys.executable, "-c", code, str(out_dir)], tree).strip().splitlines()[-1]
        _run([sys.executable, "-m", "pip", "wheel", "--no-deps", "--no-build-isolation", "--no-index", "-q",
              "--disable-pip-version-check", "-w", str(out_dir), str(sdist)], Path(tmp))
    wheels = sorted(out_dir.glob("glgrade-*.whl"), key=lambda p: p.stat().st_mtime)
    if not wheels:
        raise GraderError(f"building the wheel left no glgrade-*.whl in {out_dir}")
    return sdist, wheels[-1]
