"""``glgrade gradescope-package``: the zip a teacher uploads to Gradescope, ready to run.

The zip holds, at its root (Gradescope's layout):

- ``setup.sh``: run once when Gradescope builds the image: Mesa's EGL/llvmpipe if
  missing, a virtual environment with the glgrade wheel, then ``glgrade info`` and
  ``glgrade labs`` so that a broken image fails the build, not the first student;
- ``run_autograder``: run for every submission: ``glgrade gradescope LAB``, and a
  "grader failed" results.json written by the shell if glgrade wrote none;
- ``glgrade-<version>-py3-none-any.whl``: glgrade with its built-in data;
- ``course/``: when the lab comes from a course folder (``--course``), that course;
- ``interface/<file>``: with ``--interface FILE`` (or a profile name that is not
  built in), that profile, which ``run_autograder`` passes on as ``--interface``.

Both scripts honour ``AUTOGRADER_ROOT`` (default ``/autograder``), which is how the
tests run them in a stand-in folder.  ``examples/gradescope/`` holds the two scripts as
this command writes them for the lighting-terms lab.
"""
from __future__ import annotations

import json
import shlex
import tempfile
import zipfile
from pathlib import Path
from typing import Optional

import click

from . import options
from .options import grading_options

from ..io.locations import builtin_root, course_root
from ..model.errors import GraderError
from ..model.lab import LabSpec
from ..model.request import GradingRequest

VENV = "glgrade-venv"  # under the autograder root

SETUP_SH = """\
#!/usr/bin/env bash
# Gradescope runs this once, as root, when it builds the autograder image: use an
# Ubuntu 24.04 base image (glgrade needs Python >= 3.11).  The zip's files are in
# $ROOT/source.  Written by `glgrade gradescope-package`; AUTOGRADER_ROOT stands in
# for /autograder when the package is tried outside Gradescope.
set -euo pipefail
ROOT="${{AUTOGRADER_ROOT:-/autograder}}"
SOURCE="$ROOT/source"

# Python's venv and Mesa's software OpenGL (llvmpipe) through EGL; no GPU and no display needed.
if ! python3 -c "import ensurepip, venv" 2>/dev/null \\
        || ! ldconfig -p 2>/dev/null | grep -q libEGL_mesa.so.0 || ! ls /usr/lib/*/dri/swrast_dri.so >/dev/null 2>&1; then
    apt-get update
    DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends \\
        python3 python3-venv libegl1 libegl-mesa0 libgl1-mesa-dri libgbm1
fi

# The install step: glgrade, its labs, scenes and reference shaders are in the wheel.
python3 -m venv "$ROOT/{venv}"
"$ROOT/{venv}/bin/python" -m pip install --disable-pip-version-check "$SOURCE"/glgrade-*.whl

# Fail the build, not the first student, if headless OpenGL or the lab does not work here.
"$ROOT/{venv}/bin/glgrade" info
"$ROOT/{venv}/bin/glgrade"{course_option} labs >/dev/null
"""

RUN_AUTOGRADER = """\
#!/usr/bin/env bash
# Gradescope runs this for every submission: the student's files are in $ROOT/submission,
# the result goes to $ROOT/results/results.json.  Written by `glgrade gradescope-package`.
set -u
ROOT="${{AUTOGRADER_ROOT:-/autograder}}"
LAB={lab}
RESULTS="$ROOT/results/results.json"

mkdir -p "$ROOT/results"
rm -f "$RESULTS"

# Grades the submission (hidden checks shown after the due date) and writes $RESULTS.
"$ROOT/{venv}/bin/glgrade"{course_option} gradescope "$LAB" \\
    --submission "$ROOT/submission" --results "$RESULTS" --timeout {timeout:g}{interface_option}
status=$?

# A grader that died must never leave an empty result: say so, visibly, with score 0.
# Plain shell, because the Python side is what failed.
if [ ! -s "$RESULTS" ]; then
    printf '%s\\n' '{failed_json}' | sed "s/STATUS/$status/g" > "$RESULTS"
fi
exit 0
"""


def _failed_json(max_score: float) -> str:
    text = ("The grader failed, not your submission: glgrade exited with status STATUS without writing a result. "
            "Please tell your instructor.")
    d = {"score": 0.0, "max_score": max_score, "output": text,
         "tests": [{"name": "grader failed", "score": 0.0, "max_score": max_score, "status": "failed",
                    "output": text, "visibility": "visible"}]}
    return json.dumps(d)


def autograder_scripts(request: GradingRequest, *, with_course: bool) -> dict[str, str]:
    """The text of setup.sh and run_autograder grading as ``request`` asks (its lab, its timeout and
    its interface profile: a built-in profile by name, any other shipped in the zip,
    ``packaged_interface``); the zip holds one glgrade wheel."""
    lab, timeout = request.lab, request.limits.timeout
    interface, _ = packaged_interface(lab)
    course = ' --course "$ROOT/source/course"' if with_course else ""
    if interface is None:
        interface_option = ""
    elif interface.startswith(INTERFACE_FOLDER + "/"):
        interface_option = f' \\\n    --interface "$ROOT/source/{INTERFACE_FOLDER}/"{shlex.quote(interface.split("/", 1)[1])}'
    else:
        interface_option = f" \\\n    --interface {shlex.quote(interface)}"
    return {
        "setup.sh": SETUP_SH.format(venv=VENV, course_option=course),
        "run_autograder": RUN_AUTOGRADER.format(venv=VENV, lab=shlex.quote(lab.id), course_option=course,
                                                timeout=timeout, failed_json=_failed_json(lab.max_score),
                                                interface_option=interface_option),
    }


INTERFACE_FOLDER = "interface"  # in the zip, beside course/


def packaged_interface(lab: LabSpec) -> tuple[Optional[str], Optional[Path]]:
    """(what run_autograder passes as --interface, the profile file to ship) for a lab given --interface.

    A built-in profile is passed by name (the wheel has it); any other, a
    teacher's file or a course's named profile, is shipped in the zip.
    """
    if not lab.interface_ref or lab.interface is None:
        return None, None
    source = Path(lab.interface.source or "")
    if not Path(lab.interface_ref).is_file() and source.is_file() \
            and source.resolve().is_relative_to(builtin_root().resolve()):
        return lab.interface_ref, None
    shipped = Path(lab.interface_ref) if Path(lab.interface_ref).is_file() else source
    return f"{INTERFACE_FOLDER}/{shipped.name}", shipped


def _add_tree(zf: zipfile.ZipFile, folder: Path, prefix: str) -> None:
    for path in sorted(folder.rglob("*")):
        rel = path.relative_to(folder)
        if path.is_file() and not path.is_symlink() and "__pycache__" not in rel.parts \
                and not any(p.startswith(".") for p in rel.parts):
            zf.write(path, f"{prefix}/{rel.as_posix()}")


def _executable(name: str) -> zipfile.ZipInfo:
    info = zipfile.ZipInfo(name, date_time=(2020, 1, 1, 0, 0, 0))
    info.external_attr = 0o100755 << 16
    info.compress_type = zipfile.ZIP_DEFLATED
    return info


def write_gradescope_package(request: GradingRequest, output: Path, *, wheel: Path,
                             course: Optional[Path]) -> list[str]:
    """Write the autograder zip grading as ``request`` asks; returns its entry names."""
    interface, profile_file = packaged_interface(request.lab)
    scripts = autograder_scripts(request, with_course=course is not None)
    output.parent.mkdir(parents=True, exist_ok=True)
    with zipfile.ZipFile(output, "w", zipfile.ZIP_DEFLATED) as zf:
        for name, text in scripts.items():
            zf.writestr(_executable(name), text)
        zf.write(wheel, wheel.name)
        if course is not None:
            _add_tree(zf, course, "course")
        if profile_file is not None:
            zf.write(profile_file, interface)
        return zf.namelist()


@click.command("gradescope-package")
@click.argument("lab")
@click.option("-o", "--output", type=click.Path(dir_okay=False, path_type=Path), required=True,
              help="the zip to upload to Gradescope")
@click.option("--wheel", type=click.Path(exists=True, dir_okay=False, path_type=Path), default=None,
              help="the glgrade wheel to ship (default: build one from this checkout)")
@grading_options(
    options.timeout(120.0, "grading time limit per submission, seconds", type=click.FloatRange(min=1)),
    options.interface("the interface profile the class writes to (default: the lab's); a file is shipped in the zip"))
def gradescope_package_command(lab, output, wheel, options) -> None:
    """Build Gradescope's autograder zip for LAB (setup.sh, run_autograder, the wheel, the course)."""
    from ..io.labs import resolve_request

    request = resolve_request(lab, options)  # a profile that does not load stops here, not on Gradescope
    spec = request.lab
    course = course_root()
    if course is not None and (course == builtin_root() or not spec.root.resolve().is_relative_to(course)):
        course = None  # a built-in lab: the wheel has all it needs
    with tempfile.TemporaryDirectory(prefix="glgrade-wheel-") as tmp:
        if wheel is None:
            from .wheel import build_sdist_and_wheel

            _, wheel = build_sdist_and_wheel(Path(tmp))
        elif not wheel.name.startswith("glgrade-") or wheel.suffix != ".whl":
            raise GraderError(f"{wheel}: not a glgrade wheel (glgrade-<version>-py3-none-any.whl)")
        else:
            from .wheel import wheel_problem

            problem = wheel_problem(wheel, None if course is not None else spec.id)
            if problem:
                raise GraderError(f"{wheel}: not a glgrade wheel: {problem}; build one with pip wheel --no-deps .")
        names = write_gradescope_package(request, output, wheel=Path(wheel), course=course)
    shipped = "the course folder and " if course else ""
    click.echo(f"wrote {output}: setup.sh, run_autograder, {shipped}{Path(wheel).name} ({len(names)} files) "
               f"for lab {spec.id} ({spec.max_score:g} points)")

