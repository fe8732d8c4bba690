"""The build step that puts the grading data into the wheel.

labs/, scenes/ and reference_shaders/ stay at the top of the repository (the
project's layout is fixed), but an installed glgrade has no repository beside
it.  So building the wheel copies those folders into ``grader/_data/`` of the
build tree, where grader/io/locations.py looks first.  The sdist carries the
folders at the top (MANIFEST.in), so a wheel built from it gets them too.
Editable installs skip the copy: they read the checkout's folders directly.
"""
import shutil
from pathlib import Path

from setuptools import setup
from setuptools.command.build_py import build_py

DATA_FOLDERS = ("labs", "scenes", "reference_shaders")
HERE = Path(__file__).resolve().parent


class BuildPyWithData(build_py):
    def run(self):
        super().run()
        if getattr(self, "editable_mode", False):
            return
        for name in DATA_FOLDERS:
            source = HERE / name
            if not source.is_dir():
                raise SystemExit(f"setup.py: {source} is missing; the wheel would grade nothing")
            shutil.copytree(source, Path(self.build_lib) / "grader" / "_data" / name, dirs_exist_ok=True,
                            ignore=shutil.ignore_patterns("__pycache__", "*.pyc", ".*"))


setup(cmdclass={"build_py": BuildPyWithData})
