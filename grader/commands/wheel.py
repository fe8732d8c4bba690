"""Building glgrade's wheel from a checkout, for deployments that ship it (Gradescope's zip).

The wheel is built the way a release would be: an sdist from the source tree,
then the wheel from the sdist, so that what a deployment installs is known to
carry the grading data (setup.py copies labs/, scenes/, reference_shaders/
into the package).  Nothing is downloaded: the build runs without build
isolation, with this interpreter's setuptools (>= 77, in the `test` extra); without
one, pip builds the wheel in an isolated environment and fetches setuptools itself.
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


def _offline_build_possible() -> bool:
    """This interpreter's setuptools can build glgrade (>= 77: the SPDX licence string)."""
    try:
        import setuptools
    except ImportError:
        return False
    return int(setuptools.__version__.split(".")[0]) >= 77


def build_sdist_and_wheel(out_dir: Path, source: Path | None = None) -> tuple[Path | None, Path]:
    """(sdist, wheel) of the checkout ``source`` (default: the one glgrade runs from), in ``out_dir``.

    Offline with setuptools >= 77 here (the sdist, then the wheel from it); otherwise
    pip builds the wheel in an isolated environment, fetching setuptools, and there is
    no sdist (None)."""
    source = source or checkout_root()
    if source is None:
        raise GraderError("glgrade is not running from a source checkout, so it cannot build its wheel; "
                          "pass --wheel with the glgrade wheel you installed")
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
        if _offline_build_possible():
            code = "import sys, setuptools.build_meta as b; print(b.build_sdist(sys.argv[1]))"
            sdist = out_dir / _run([sys.executable, "-c", code, str(out_dir)], tree).strip().splitlines()[-1]
            _run([sys.executable, "-m", "pip", "wheel", "--no-deps", "--no-build-isolation", "--no-index", "-q",
                  "--disable-pip-version-check", "-w", str(out_dir), str(sdist)], Path(tmp))
        else:  # pip fetches setuptools into an isolated build environment (needs the package index)
            _run([sys.executable, "-m", "pip", "wheel", "--no-deps", "-q", "--disable-pip-version-check",
                  "-w", str(out_dir), str(tree)], Path(tmp))
            sdist = None
    wheels = sorted(out_dir.glob("glgrade-*.whl"), key=lambda p: p.stat().st_mtime)
    if not wheels:
        raise GraderError(f"building the wheel left no glgrade-*.whl in {out_dir}")
    return sdist, wheels[-1]


def wheel_problem(wheel: Path, lab_id: str | None = None) -> str | None:
    """Why ``wheel`` is not a glgrade wheel that can grade ``lab_id`` (a built-in lab, which the
    wheel must carry), or None.  Read as a zip, nothing in it run: a name alone (an empty zip
    renamed) used to be shipped to Gradescope, where every submission then failed to install."""
    import zipfile

    try:
        with zipfile.ZipFile(wheel) as zf:
            names = set(zf.namelist())
            metadata = [n for n in names if n.count("/") == 1 and n.endswith(".dist-info/METADATA")]
            text = zf.read(metadata[0]).decode("utf-8", "replace") if len(metadata) == 1 else ""
    except (OSError, zipfile.BadZipFile, KeyError) as exc:
        return f"not a readable zip file ({exc})"
    if not text:
        return "it has no *.dist-info/METADATA: not a wheel"
    if not any(line.strip().lower() == "name: glgrade" for line in text.splitlines()):
        return "its METADATA does not name the glgrade distribution"
    for needed in ("grader/__init__.py", "grader/cli.py"):
        if needed not in names:
            return f"it lacks {needed}"
    if lab_id is not None and f"grader/_data/labs/{lab_id}/lab.toml" not in names:
        return f"it does not carry the lab {lab_id} (grader/_data/labs/{lab_id}/lab.toml)"
    return None
