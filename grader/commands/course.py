"""A teacher's own course: ``glgrade init COURSE_DIR`` and ``glgrade validate``.

A course folder holds any of labs/, scenes/ and reference_shaders/ (the layout of the
built-in data) and is used with ``glgrade --course DIR`` or ``GLGRADE_ROOT``; its
labs, scenes and reference files come before the built-in ones, which stay
available (grader/io/locations.py).

``validate`` proves a lab before students meet it, by grading the lab's own
references and mistakes with the real grader:

1. the lab file loads, its scenes load, its programs' reference shaders exist, and
   every mistake it lists is in the catalogue and applies to one of its programs;
2. the references, submitted as a student would, pass every check, and every check
   compares enough pixels (``Tolerance.min_compared_pixels``);
3. every listed mistake fails some check and is diagnosed as itself there;
4. for a whole course, every scene file of it, used by a lab or not, loads and leaves
   enough pixels to compare;
5. what the students are given is there: the lab's ``README.md`` and a ``starter/``
   folder holding the lab's files.

Each problem is one line, ``file: key: why``, on stdout; the progress (a lab is ok, the
summary) and glgrade's own errors go to stderr, so ``validate > problems.txt`` keeps the
problems alone.
"""
from __future__ import annotations

import tempfile
import warnings
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Callable, Iterable, Optional

import click
import numpy as np

from ..io.lab_kinds import KINDS, example_kinds, interface_kinds
from ..model.errors import GraderError, SceneError
from ..model.lab import LabSpec
from ..model.verdicts import VerdictKind
from ..model.request import GradingRequest


@dataclass(frozen=True)
class Problem:
    file: str
    key: str
    why: str

    def __str__(self) -> str:
        # The loaders' "-" (no key: the whole file, as when it is not TOML) is said in words.
        return f"{self.file}: {'(whole file)' if self.key == '-' else self.key}: {self.why}"


@dataclass(frozen=True)
class LabReport:
    lab: str
    checks: int
    mistakes: int
    problems: tuple[Problem, ...]
    # What the lab's interface profile cannot carry (its students see those checks skipped):
    # said before students meet it, not counted as problems.
    notes: tuple[str, ...] = ()

    @property
    def ok(self) -> bool:
        return not self.problems


@dataclass(frozen=True)
class UnloadedLab:
    """A lab folder whose lab.toml did not load: its id (the folder's name) and why."""
    lab: str
    problems: tuple[Problem, ...]


# -- glgrade init ---------------------------------------------------------------

COURSE_README = """\
# {title}

A glgrade course folder: labs, scenes and reference shaders of this course's own.
glgrade uses it with

    glgrade --course {folder} labs            # this course's labs, then the built-in ones
    glgrade --course {folder} validate        # prove every lab of the course before students see it
    glgrade --course {folder} check {lab} my-shaders/
    GLGRADE_ROOT={folder} glgrade batch {lab} exports/ --out results/

What is here:

- `labs/{lab}/`: a lab: `lab.toml` (its checks, points, scenes and the mistakes it
  diagnoses), the students' `README.md` and their `starter/` files.  Copy the folder to
  add a lab; the folder name is the lab's id.
- `scenes/`: this course's scenes (a lighting lab's checks name them).  A scene named like
  a built-in one replaces it for this course; `scenes/lib/materials.toml` would add
  material presets.
- `reference_shaders/`: reference shader files of this course.  A file named like a
  built-in one (`phong.vert`, `lighting.glsl`) replaces it; a new pair (`toon.vert`,
  `toon.frag`) is a new reference program for a lab's `reference = "toon"`.
  `reference_shaders/mutants/catalogue.toml` adds known mistakes to the built-in catalogue.

The built-in labs, scenes, references and mistakes stay available (`glgrade labs`,
`glgrade scenes`).  The formats are described in glgrade's docs/labs.md and
docs/scenes.md; the shader contract in docs/interface.md.

Deploy it with `glgrade --course {folder} gradescope-package {lab} -o autograder.zip`
(the zip carries the course), or copy the folder into a PrairieLearn course's
`serverFilesCourse/glgrade-course/` (see glgrade's docs/platforms.md).
"""

LAB_TOML = """\
id = "{lab}"
title = "Diffuse and specular light on a matte sphere"
kind = "lighting"
files = ["phong.vert", "phong.frag"]
provides_nmatrix = true
description = \"\"\"Per-fragment lighting of this course's own scene: the diffuse and the
Blinn-Phong specular term, then all terms together.\"\"\"
# Known mistakes this lab diagnoses (ids of the built-in catalogue or this course's own);
# glgrade validate proves that each one fails a check and is named there.
mutants = ["diffuse-not-clamped", "specular-phong-reflect", "light-direction-flipped"]

[[programs]]
name = "phong"
vertex = "phong.vert"
fragment = "phong.frag"
reference = "phong"      # reference_shaders/phong.vert + .frag (the course's, else built-in)

[[checks]]
id = "diffuse"
title = "Diffuse term"
points = 2
program = "phong"
scene = "{scene}"
term = "diffuse"

[[checks]]
id = "specular"
title = "Blinn-Phong specular term"
points = 2
program = "phong"
scene = "{scene}"
term = "specular"

[[checks]]
id = "sum"
title = "All terms, summed and clamped"
points = 1
program = "phong"
scene = "{scene}"
term = "full"
"""

LAB_README = """\
# Lab: diffuse and specular light on a matte sphere

Write `phong.vert` and `phong.frag` (GLSL 330 core) that light every fragment with
OpenGL's lighting equation: the diffuse term, the Blinn-Phong specular term, and their
sum with the ambient and emission terms, clamped to [0, 1].  The uniforms and
attributes you may use are glgrade's shader interface (docs/interface.md).

Start from `starter/`; check your work with

    glgrade --course COURSE check {lab} my-shaders/
"""

SCENE_TOML = """\
name = "{scene}"
description = \"\"\"A clay-coloured icosphere under one warm directional light from the upper right
and a dim blue point light on the left, infinite viewer: a broad diffuse gradient with its
terminator, a soft highlight and a coloured fill.\"\"\"
tags = ["phong", "directional", "point"]

[camera]
eye = [0.0, 0.4, 3.4]
target = [0.0, 0.0, 0.0]
up = [0.0, 1.0, 0.0]
fovy = 45.0

[image]
width = 256
height = 256

[light_model]
global_ambient = [0.15, 0.15, 0.15, 1.0]
local_viewer = false

[[lights]]
type = "directional"
direction = [1.0, 1.2, 0.8]      # towards the light, world space
ambient = [0.05, 0.05, 0.05]
diffuse = [1.0, 0.9, 0.75]
specular = [0.9, 0.9, 0.9]

[[lights]]
type = "point"
position = [-3.0, 0.5, 1.5]
diffuse = [0.15, 0.2, 0.5]
specular = [0.1, 0.1, 0.3]
constant_attenuation = 1.0
linear_attenuation = 0.05
quadratic_attenuation = 0.01

[[objects]]
name = "sphere"

[objects.material]
ambient = [0.6, 0.35, 0.25, 1.0]
diffuse = [0.75, 0.45, 0.3, 1.0]
specular = [0.35, 0.35, 0.35, 1.0]
emission = [0.0, 0.0, 0.0, 1.0]
shininess = 24.0

[objects.mesh]
primitive = "icosphere"
subdivisions = 4
radius = 1.0
normals = "smooth"
"""

REFERENCES_README = """\
Reference shaders of this course.  A file here replaces the built-in file of the same
name (phong.vert, phong.frag, gouraud.*, flat.*, lighting.glsl); a new .vert/.frag pair
is a new reference program.  Prove a change with `glgrade --course COURSE validate`:
the references must pass every check of every lab that uses them.
"""

CATALOGUE_TOML = """\
# This course's known mistakes, added to glgrade's built-in catalogue (an entry with a
# built-in id replaces it).  The format is the built-in catalogue's (docs/labs.md):
#
# [[mutant]]
# id = "diffuse-squared"
# message = "The diffuse factor is squared; it is max(dot(n, l), 0) itself."
# programs = ["phong"]
# [[mutant.patch]]
# file = "lighting.glsl"
# find = "..."        # text of the reference that the mistake changes (exactly once)
# replace = "..."
"""


def lighting_example(lab: str) -> dict[str, str]:
    """The lighting kind's example lab for ``glgrade init`` (io/lab_kinds.py ``example``): its
    lab.toml, README and starter, and the course's own scene its checks use."""
    from ..io.labs import find_lab

    scene = "course-sphere"
    starter = find_lab("lighting-terms").root / "starter"  # the built-in starter is this lab's too
    files = {f"labs/{lab}/lab.toml": LAB_TOML.format(lab=lab, scene=scene),
             f"labs/{lab}/README.md": LAB_README.format(lab=lab),
             f"scenes/{scene}.toml": SCENE_TOML.format(scene=scene)}
    for name in ("phong.vert", "phong.frag"):
        files[f"labs/{lab}/starter/{name}"] = (starter / name).read_text(encoding="utf-8")
    return files


def colour_example(lab: str) -> dict[str, str]:
    """The colour kind's example lab for ``glgrade init``: the built-in colour-models lab under
    the course's id (its checks, thresholds and mistakes, its README and starter)."""
    import re

    from ..io.labs import find_lab

    root = find_lab("colour-models").root
    text = (root / "lab.toml").read_text(encoding="utf-8")
    text, n = re.subn(r'(?m)^id = "colour-models"$', f'id = "{lab}"', text)
    if n != 1:  # the built-in lab's file is glgrade's own: its id line is known
        raise GraderError(f"{root / 'lab.toml'}: no single id line to give the course's lab its id")
    files = {f"labs/{lab}/lab.toml": text,
             f"labs/{lab}/README.md": (root / "README.md").read_text(encoding="utf-8")}
    for path in sorted((root / "starter").iterdir()):
        if path.is_file():
            files[f"labs/{lab}/starter/{path.name}"] = path.read_text(encoding="utf-8")
    return files


def init_course(folder: Path, *, lab: str = "first-lab", kind: str = "lighting",
                title: Optional[str] = None) -> list[Path]:
    """Write a course skeleton into ``folder`` (new or empty) with one example lab of ``kind``
    (the kind's own, io/lab_kinds.py ``example``); returns the files written."""
    folder = Path(folder)
    if kind not in KINDS or KINDS[kind].example is None:
        raise GraderError(f"--kind {kind!r}: glgrade init writes an example lab of kind {example_kinds()}")
    if folder.exists() and (not folder.is_dir() or any(folder.iterdir())):
        raise GraderError(f"{folder}: exists and is not an empty folder; glgrade init writes a new course")
    files = {
        "README.md": COURSE_README.format(title=title or f"Course {folder.resolve().name}", folder=folder, lab=lab),
        "reference_shaders/README.md": REFERENCES_README,
        "reference_shaders/mutants/catalogue.toml": CATALOGUE_TOML,
        **KINDS[kind].load("example")(lab),
    }
    written = []
    for rel, text in files.items():
        path = folder / rel
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text, encoding="utf-8")
        written.append(path)
    return written


@dataclass(frozen=True)
class ProfileCourse:
    """What ``init_course_for_profile`` wrote, and what the profile still cannot grade."""

    files: tuple[Path, ...]
    adapted: tuple[tuple[str, str, tuple[str, ...]], ...]  # (scene, its adapted name, what changed)
    not_fed: tuple[tuple[str, str, int, str], ...]  # (lab, check, points, why) still skipped
    dropped_mistakes: tuple[tuple[str, str], ...]  # (lab, mistake id) the profile's students cannot make
    points: dict  # lab -> (points graded through the profile, points in all)
    unseen_mistakes: tuple[tuple[str, str], ...] = ()  # (lab, mistake id) no check of the adapted scenes shows


def _mistakes_passing(course: str, lab_ids: list[str]) -> dict[str, list[str]]:
    """In a spawned child that sees ``course``: per lab, the listed mistakes that pass every check."""
    import os

    from ..io.locations import COURSE_ENV

    os.environ[COURSE_ENV] = course
    from ..gl.context import create_context
    from ..grading.session import GradingSession
    from ..io.labs import find_lab

    session = GradingSession(create_context())
    out: dict[str, list[str]] = {}
    for lab_id in lab_ids:
        lab = replace(find_lab(lab_id), interface=None, interface_ref=None)
        with tempfile.TemporaryDirectory() as work:
            from ..diagnose.submission import write_reference_submission

            for i, mutant in enumerate(lab.mutants):
                result = session.grade(GradingRequest.of(lab, include_hidden=True, seed=0, diagnose=False),
                                       write_reference_submission(lab, Path(work) / f"m{i}", mutant))
                if all(c.passed for c in result.checks):
                    out.setdefault(lab_id, []).append(mutant)
    return out


def _unseen_mistakes(folder: Path, lab_ids: list[str]) -> dict[str, list[str]]:
    import multiprocessing

    with multiprocessing.get_context("spawn").Pool(1) as pool:
        return pool.apply(_mistakes_passing, (str(Path(folder).resolve()), lab_ids))


def _light_table(light) -> dict:
    """A scene file's [[lights]] entry for an eye-space Light (space = "eye": written as it is)."""
    kind = light.kind
    t: dict = {"type": kind, "space": "eye"}
    rgb = lambda c: [float(x) for x in c[:3]]  # noqa: E731
    t.update(ambient=rgb(light.ambient), diffuse=rgb(light.diffuse), specular=rgb(light.specular))
    if kind == "directional":
        t["direction"] = rgb(light.position)
    else:
        w = float(light.position[3])
        t["position"] = [float(x) / w for x in light.position[:3]]
        t.update(constant_attenuation=float(light.constant_attenuation),
                 linear_attenuation=float(light.linear_attenuation),
                 quadratic_attenuation=float(light.quadratic_attenuation))
    if kind == "spot":
        t.update(spot_direction=[float(x) for x in light.spot_direction], spot_exponent=float(light.spot_exponent),
                 spot_cutoff=float(light.spot_cutoff))
        if light.spot_inner_cutoff is not None:
            t["spot_inner_cutoff"] = float(light.spot_inner_cutoff)
    return t


def _adapted_scene_toml(raw: dict, scene, adapted, name: str, changes) -> dict:
    """The scene file ``raw`` with the adapted lighting and materials (everything else as it was)."""
    out = dict(raw)
    out["name"] = name
    out["description"] = (f"Scene {scene.name!r} made to fit an interface profile by glgrade init: "
                          + "; ".join(changes) + f".\n\nScene {scene.name!r}, before these changes: "
                          + raw.get("description", "").strip())
    out["lights"] = [_light_table(light) for light in adapted.lighting.lights]
    model = dict(raw.get("light_model", {}))
    model["global_ambient"] = [float(x) for x in adapted.lighting.global_ambient[:3]]
    model["local_viewer"] = bool(adapted.lighting.local_viewer)
    out["light_model"] = model
    objects = []
    for table, before, after in zip(raw.get("objects", []), scene.objects, adapted.objects):
        table = dict(table)
        if after.material != before.material:
            m = after.material
            table["material"] = {"ambient": list(map(float, m.ambient)), "diffuse": list(map(float, m.diffuse)),
                                 "specular": list(map(float, m.specular)), "emission": list(map(float, m.emission)),
                                 "shininess": float(m.shininess)}
        objects.append(table)
    out["objects"] = objects
    return out


def init_course_for_profile(folder: Path, profile_ref: str, labs: Iterable[str] = ("lighting-terms",),
                            title: Optional[str] = None) -> ProfileCourse:
    """A course whose labs are the built-in ``labs`` made to fit interface ``profile_ref``.

    Each check whose scene the profile cannot carry gets the nearest scene it can
    (model/interface.py's adapt_scene: a point light for a directional one, no
    attenuation, one light, ...), written into the course's scenes/ with what changed
    in its description; the checks, their points and terms stay.  A check no scene of
    the profile can serve (an emission check for a course without emission) stays and is
    skipped with its note, and is listed here.  Mistakes whose sentence speaks of a
    quantity the profile lacks are left out of the lab's list (its students cannot make
    them).  ``glgrade --course FOLDER validate`` then proves the labs: the references
    pass on the adapted scenes, every mistake left fails a check and is named.
    """
    import shutil
    import tomllib

    from ..gl.binding import default_profile
    from ..io.labs import find_lab
    from ..io.profiles import load_profile
    from ..io.scenes import SceneWarning, load_scene_by_name, scene_path
    from ..io.toml_write import dumps
    from ..model import matrices
    from ..model.interface import adapt_scene, fit_scene, translate_names
    from ..model.terms import isolate_term
    from ..diagnose.catalogue import load_catalogue

    folder = Path(folder)
    if folder.exists() and (not folder.is_dir() or any(folder.iterdir())):
        raise GraderError(f"{folder}: exists and is not an empty folder; glgrade init writes a new course")
    profile = load_profile(profile_ref)
    if profile.is_default:
        raise GraderError("--profile glgrade: the built-in labs are already written for glgrade's own interface")
    files: list[Path] = []

    def write(rel: str, text: str) -> None:
        path = folder / rel
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text, encoding="utf-8")
        files.append(path)

    import re

    # The profile's name made a file name (labs find a profile by its file's stem).
    slug = re.sub(r"[^A-Za-z0-9_-]+", "-", profile.name).strip("-") or "course"
    source = Path(profile.source) if profile.source and Path(profile.source).is_file() else None
    if source is not None:  # the course carries its profile, named as its labs name it
        write(f"labs/interfaces/{slug}.toml", source.read_text(encoding="utf-8"))
    catalogue = load_catalogue()
    glgrade = default_profile()
    adapted_names: dict[str, str] = {}  # built-in scene -> the course's (itself when it fits)
    adapted_scenes: dict[str, object] = {}
    adapted, not_fed, dropped, points, unseen_list = [], [], [], {}, []
    for lab_id in labs:
        lab = find_lab(lab_id)
        if not KINDS[lab.kind].interface:
            raise GraderError(f"lab {lab_id} is a {lab.kind} lab; only {interface_kinds()} labs have an interface "
                              "profile")
        raw = tomllib.loads((lab.root / "lab.toml").read_text(encoding="utf-8"))
        graded = total = 0
        for check, table in zip(lab.checks, raw.get("checks", [])):
            total += check.points
            with warnings.catch_warnings():
                # A built-in scene's warnings are validate's to say, about the scene the course gets.
                warnings.simplefilter("ignore", SceneWarning)
                scene = load_scene_by_name(check.scene)
            own = profile.for_program(check.program)
            if check.scene in adapted_scenes:
                scene = adapted_scenes[check.scene]
            else:
                target = (matrices.view_matrix(scene.camera) @ np.append(np.asarray(scene.camera.target, float), 1.0))[:3]
                made, changes = adapt_scene(own, scene, target)
                adapted_names[check.scene] = check.scene
                if changes:
                    name = f"{scene.name}-{slug}"
                    raw_scene = tomllib.loads(scene_path(check.scene).read_text(encoding="utf-8"))
                    for obj in raw_scene.get("objects", []):
                        mesh_file = obj.get("mesh", {}).get("file")
                        if mesh_file:  # the course's scene finds its mesh where the built-in one did
                            src = (scene_path(check.scene).parent / mesh_file).resolve()
                            dst = folder / "scenes" / mesh_file
                            dst.parent.mkdir(parents=True, exist_ok=True)
                            shutil.copyfile(src, dst)
                            files.append(dst)
                    write(f"scenes/{name}.toml", dumps(_adapted_scene_toml(raw_scene, scene, made, name, changes),
                                                       f"Scene {scene.name!r} made to fit interface profile "
                                                       f"{profile.name!r} by glgrade init --profile."))
                    adapted_names[check.scene] = name
                    adapted.append((scene.name, name, changes))
                scene = adapted_scenes[check.scene] = made
            table["scene"] = adapted_names[check.scene]
            fit = fit_scene(own, isolate_term(scene, check.term), check.term)
            if fit.skip:
                not_fed.append((lab.id, check.id, check.points, fit.skip))
            else:
                graded += check.points
        points[lab.id] = (graded, total)

        def keep(ids):
            out = []
            for m in ids:
                if m == "*" or m not in catalogue or translate_names(catalogue[m].message, glgrade, profile) is not None:
                    out.append(m)
                elif (lab.id, m) not in dropped:
                    dropped.append((lab.id, m))
            return out

        raw["mutants"] = keep(raw.get("mutants", []))
        for table in raw.get("checks", []):
            if "mutants" in table:
                table["mutants"] = keep(table["mutants"])
        raw["interface"] = {"profile": slug if source is not None else profile.name}
        raw["title"] = f"{raw.get('title', lab.id)} (interface {profile.name})"
        write(f"labs/{lab.id}/lab.toml", dumps(raw, f"The built-in lab {lab.id!r} made to fit interface profile "
                                                    f"{profile.name!r} by glgrade init --profile: scenes the profile "
                                                    "cannot carry are replaced by adapted ones (scenes/), and mistakes "
                                                    "its students cannot make are left out."))
        readme = (lab.root / "README.md").read_text(encoding="utf-8") if (lab.root / "README.md").is_file() else ""
        write(f"labs/{lab.id}/README.md",
              f"> This course grades `{lab.id}` through the interface profile `{profile.name}`: write your shaders "
              f"with the names that profile gives (`glgrade --course . interface {lab.id} YOUR_FOLDER` shows them).\n\n"
              + readme)
        # The built-in starter is written to glgrade's own names, not the course's: the course's
        # teacher puts theirs here; until then each file says what to write to.
        for name in lab.files:
            write(f"labs/{lab.id}/starter/{name}",
                  f"// {name} for {lab.id}, written to the interface profile {profile.name}: the names it "
                  f"gives are\n// listed by `glgrade --course . interface {lab.id} YOUR_FOLDER`.  (Your "
                  "teacher may replace\n// this file with the course's own starter.)\n")
    # A mistake that no check of the adapted scenes can show (attenuation left out where no
    # light is attenuated) would make validate fail: found by grading the mistakes, as
    # validate does, in a child process that sees the new course.
    unseen = _unseen_mistakes(folder, [lab_id for lab_id in labs])
    for lab_id, ids in unseen.items():
        path = folder / "labs" / lab_id / "lab.toml"
        raw = tomllib.loads(path.read_text(encoding="utf-8"))
        raw["mutants"] = [m for m in raw.get("mutants", []) if m not in ids]
        for table in raw.get("checks", []):
            if "mutants" in table:
                table["mutants"] = [m for m in table["mutants"] if m not in ids]
        header = "\n".join(line[2:] for line in path.read_text(encoding="utf-8").splitlines() if line.startswith("# "))
        path.write_text(dumps(raw, header), encoding="utf-8")
        unseen_list.extend((lab_id, m) for m in ids)
    write("README.md", f"# {title or 'Course ' + folder.resolve().name}\n\nThe built-in labs "
                       f"{', '.join(labs)} made to fit the interface profile `{profile.name}` by "
                       f"`glgrade init --profile`.  Prove them with `glgrade --course {folder} validate`.\n")
    return ProfileCourse(tuple(files), tuple(adapted), tuple(not_fed), tuple(dropped), points, tuple(unseen_list))


# -- glgrade validate -----------------------------------------------------------


def _static_problems(lab: LabSpec) -> list[Problem]:
    """What can be found without rendering (the lab's kind says what: its ``static_problems``)."""
    find = KINDS[lab.kind].load("static_problems")
    if find is None:
        return []
    found, warned = find(lab)
    for w in warned:
        click.echo(f"warning: {w}")  # part of the report (stdout), not counted
    src = str(lab.root / "lab.toml")
    return [Problem(src, key, why) for key, why in found]


def _profile_problems(lab: LabSpec, session, src: str) -> list[Problem]:
    """A lab whose interface profile can be given none of its checks' scenes: every check would
    be skipped and every student graded 0 of 0 (a profile mapping only positions and matrices)."""
    from ..model.interface import fit_scene
    from ..model.terms import isolate_term

    profile = lab.interface
    if profile is None or profile.is_default or not KINDS[lab.kind].interface or not lab.checks:
        return []
    skips = []
    for check in lab.checks:
        try:
            scene = session.load_scene(check.scene, check.vary, 0)
        except Exception:  # a scene that does not load is _static_problems' to report
            return []
        skip = fit_scene(profile, isolate_term(scene, check.term), check.term).skip
        if skip is None:
            return []
        skips.append(f"{check.id}: {skip}")
    return [Problem(src, "interface", f"the interface profile {profile.name!r} can be given none of the lab's "
                                      f"{len(lab.checks)} checks, so every student would be graded 0 of 0 ("
                                      + "; ".join(skips[:3]) + ("; ..." if len(skips) > 3 else "") + ")")]


def _solution_problems(lab: LabSpec, session, src: str) -> tuple[list[Problem], tuple[str, ...]]:
    """The lab's model solution (``[interface] solution``), written to its profile's names, graded
    through the profile: it must be graded at all and pass every check, or the profile (or the
    solution) is wrong before any student is.  Without one, a note says the profile's mapping is
    not proved by a graded reference."""
    profile = lab.interface
    if profile is None or profile.is_default:
        return [], ()
    if lab.interface_solution is None:
        return [], (f"the interface profile {profile.name!r} is not proved by a graded reference (glgrade's "
                    "references are written to its own names): add [interface] solution = FOLDER, a model "
                    "solution in the course's names, and validate grades it through the profile",)
    folder = lab.root / lab.interface_solution
    key = "interface.solution"
    result = session.grade(GradingRequest.of(lab, include_hidden=True, seed=0, repair_budget=0), folder)
    problems = [Problem(src, key, f"{lab.interface_solution}/, graded through the interface profile "
                                  f"{profile.name!r}, does not grade: {v.id.value}: {v.message}")
                for v in result.errors]
    graded = list(result.checks)  # a check the profile cannot carry is left out, with a note
    if not problems and not graded:
        problems.append(Problem(src, key, f"{lab.interface_solution}/, graded through the interface profile "
                                          f"{profile.name!r}, is graded 0 of 0: every check is skipped"))
    index = {c.id: i for i, c in enumerate(lab.checks)}
    for c in graded:
        if not c.passed:
            problems.append(Problem(src, f"checks[{index[c.id]}]",
                                    f"the model solution {lab.interface_solution}/, graded through the interface "
                                    f"profile {profile.name!r}, fails check {c.id!r}: {c.message}"))
    return problems, ()


def _student_files_problems(lab: LabSpec) -> list[Problem]:
    """What the students are given: the assignment (README.md) and the starter/ folder with
    every file the lab grades.  The grader needs neither, so their absence does not stop
    the rest of the proof; but a lab without them cannot be handed out."""
    problems = []
    folder = str(lab.root)
    if not (lab.root / "README.md").is_file():
        problems.append(Problem(folder, "README.md", "missing: the students' assignment for this lab "
                                                     "(what to write, what is graded)"))
    starter = lab.root / "starter"
    if not starter.is_dir():
        problems.append(Problem(folder, "starter/", f"missing: the folder of starter files the students "
                                                    f"begin from ({', '.join(lab.files)})"))
    else:
        problems += [Problem(folder, f"starter/{f}", "missing: the starter of one of the files this lab grades")
                     for f in lab.files if not (starter / f).is_file()]
    return problems


def validate_lab(lab: LabSpec, session, work: Path) -> LabReport:
    """Every check of ``lab`` proved with its references and mistakes (see the module's note)."""
    src = str(lab.root / "lab.toml")
    notes = _interface_notes(lab) if KINDS[lab.kind].interface and lab.interface is not None else ()
    problems_of_profile = _profile_problems(lab, session, src)
    if not problems_of_profile:
        solved, said = _solution_problems(lab, session, src)
        problems_of_profile, notes = solved, notes + said
    # The references and mistakes are written in glgrade's own interface: they prove the
    # lab's checks and scenes; the lab's interface profile was checked when the lab loaded,
    # against the checks' scenes just above, and by the lab's model solution graded through it.
    lab = replace(lab, interface=None, interface_ref=None)
    index = {c.id: i for i, c in enumerate(lab.checks)}
    handed_out = _student_files_problems(lab)
    problems = problems_of_profile + _static_problems(lab)
    if problems:  # rendering would only fail on the same problems
        return LabReport(lab.id, len(lab.checks), len(lab.mutants), tuple(handed_out + problems), notes)
    problems = handed_out
    write = KINDS[lab.kind].load("reference_submission")  # the kind's reference (and its mistakes), as submitted
    reference = session.grade(GradingRequest.of(lab, include_hidden=True, seed=0), write(lab, work / "reference"))
    for v in reference.errors:
        if v.id != VerdictKind.LAB_ERROR:
            problems.append(Problem(src, "programs", f"the reference does not grade: {v.id}: {v.message}"))
    for c in reference.checks:
        key = f"checks[{index[c.id]}]"
        if "reference_pixels" in c.metrics and not c.passed:
            problems.append(Problem(src, f"{key}.scene",
                                    f"scene {c.scene} leaves {c.metrics['reference_pixels']} pixels to compare "
                                    f"(at least {c.metrics['min_compared_pixels']:.0f}): is the object in front "
                                    "of the camera, are its triangles and normals non-degenerate, is the "
                                    "attenuation non-zero?"))
        elif not c.passed:
            problems.append(Problem(src, key, f"the reference fails its own check {c.id!r}: {c.message}"))
    if len(problems) > len(handed_out):  # the reference fails: every mistake would too
        return LabReport(lab.id, len(lab.checks), len(lab.mutants), tuple(problems), notes)
    for i, mutant in enumerate(lab.mutants):
        # The catalogue's own evidence is validated: its pictures name each mistake (the repair
        # search, which verifies names for students, is not what a lab's mistakes are proved by).
        result = session.grade(GradingRequest.of(lab, include_hidden=True, seed=0, repair_budget=0),
                               write(lab, work / f"mutant-{i}", mutant))
        failed = [c for c in result.checks if not c.passed]
        if not failed:
            problems.append(Problem(src, f"mutants[{i}]", f"the mistake {mutant!r} passes every check: "
                                                          "add a check (scene, term) where it shows"))
        elif not any(d.id == mutant for c in failed for d in c.diagnoses):
            named = sorted({d.id for c in failed for d in c.diagnoses})
            problems.append(Problem(src, f"mutants[{i}]", f"the mistake {mutant!r} fails "
                                    f"{', '.join(c.id for c in failed)} but is diagnosed as "
                                    f"{', '.join(named) or 'nothing known'}"))
    return LabReport(lab.id, len(lab.checks), len(lab.mutants), tuple(problems), notes)


def _interface_notes(lab: LabSpec) -> tuple[str, ...]:
    """The checks ``lab``'s interface profile cannot carry (skipped for every student, with the
    reason), and the points left: what a teacher should know before the students do."""
    from ..io.scenes import load_scene_by_name
    from ..model.interface import fit_scene
    from ..model.terms import isolate_term

    profile = lab.interface
    if profile.is_default:
        return ()
    notes, graded, total = [], 0.0, 0.0
    for i, check in enumerate(lab.checks):
        total += check.points
        try:
            scene = load_scene_by_name(check.scene)
        except SceneError:
            continue  # a problem of its own, said by _static_problems
        fit = fit_scene(profile.for_program(check.program), isolate_term(scene, check.term), check.term)
        if fit.skip:
            notes.append(f"checks[{i}] ({check.id}, {check.points:g} point{'s' if check.points != 1 else ''}): "
                         f"skipped for every student: {fit.skip}")
        else:
            graded += check.points
    if notes:
        notes.append(f"interface {profile.name!r} grades {graded:g} of the lab's {total:g} points; "
                     f"glgrade init COURSE --profile {profile.name} --from-lab LAB writes scenes it can carry")
    return tuple(notes)


def validate_scenes(scenes_dir: Path, session) -> list[Problem]:
    """Every scene file of a course, used by a lab or not: it loads, and the Phong reference's
    full render of it leaves enough pixels to compare (the rule a check on it would meet)."""
    from ..compare.metrics import compare_images
    from ..model.lab import Tolerance

    problems = []
    tol = Tolerance()
    for path in sorted(p for p in scenes_dir.rglob("*.toml") if p.relative_to(scenes_dir).parts[0] != "lib"):
        try:
            state = session.scene_state(str(path))
        except SceneError as exc:
            problems.append(Problem(exc.source or str(path), exc.key, exc.why))
            continue
        reference = session.reference_render(state, "phong", "full")
        cmp = compare_images(reference.colour, reference.coverage, reference.colour, state.mask("phong", "full"), tol)
        if cmp.verdict == "too-few-pixels":
            # The scene as a whole (its camera, objects and lights together) is at fault, not one key.
            problems.append(Problem(str(path), f"scene {state.scene.name}",
                                    f"leaves {cmp.metrics['reference_pixels']} pixels to compare "
                                    f"(at least {tol.min_compared_pixels:.0f}) in the Phong reference's full render: "
                                    "is the object in front of the camera, are its triangles and normals "
                                    "non-degenerate, is the attenuation non-zero?"))
    return problems


def validate_labs(labs: Iterable[LabSpec], on_report: Optional[Callable[[LabReport], None]] = None,
                  scenes_dir: Optional[Path] = None) -> tuple[list[LabReport], list[Problem]]:
    """Each lab's report, and with ``scenes_dir`` (a course's scenes/) the problems of its scene files."""
    from ..grading.session import GradingSession

    session = GradingSession()
    reports = []
    try:
        with tempfile.TemporaryDirectory(prefix="glgrade-validate-") as tmp:
            for n, lab in enumerate(labs):
                report = validate_lab(lab, session, Path(tmp) / str(n))
                reports.append(report)
                if on_report:
                    on_report(report)
        scene_problems = validate_scenes(scenes_dir, session) if scenes_dir is not None else []
    finally:
        session.close()
    return reports, scene_problems


def _labs_to_validate(lab_ids: tuple[str, ...], course: Optional[Path]) -> tuple[list[LabSpec], list[UnloadedLab]]:
    """The labs named, or the course's (``--course``), or every lab; and those whose lab.toml
    does not load, each with its problems (a lab that does not load is counted, not dropped)."""
    from ..io.labs import find_lab, load_lab
    from ..io.locations import course_root, labs_dirs
    from ..model.errors import LabError

    if lab_ids:
        files = []
        for lab_id in lab_ids:
            try:
                files.append(find_lab(lab_id).root / "lab.toml")
            except LabError as exc:
                if exc.source is None:
                    raise
                files.append(Path(exc.source))
    else:
        root = course or course_root()
        folders = [root / "labs"] if root is not None else list(labs_dirs())
        files = [p for folder in folders for p in sorted(folder.glob("*/lab.toml"))]
        if not files:
            raise GraderError(f"no labs to validate in {', '.join(map(str, folders)) or 'any labs/ folder'}")
    labs, unloaded = [], []
    for f in files:
        try:
            labs.append(load_lab(f))
        except LabError as exc:  # LabProblems: every name of the lab that does not resolve, each one a problem
            errors = getattr(exc, "problems", (exc,))
            # A lab's folder name is its id; the error may be about another file (a catalogue).
            unloaded.append(UnloadedLab(Path(f).parent.name,
                                        tuple(Problem(e.source or str(f), e.key, e.why) for e in errors)))
    return labs, unloaded


def _plural(n: int, noun: str) -> str:
    return f"{n} {noun}" + ("" if n == 1 else "s")


def validation_summary(reports: list[LabReport], unloaded: list[UnloadedLab], scene_problems: list[Problem],
                       scenes_dir: Optional[Path]) -> str:
    """The last line: every lab counted, those that did not load and those with problems named."""
    n_labs = len(reports) + len(unloaded)
    bad = sum(len(r.problems) for r in reports) + sum(len(u.problems) for u in unloaded) + len(scene_problems)
    head = f"validated {_plural(n_labs, 'lab')}" + ("" if scenes_dir is None else f" and the scenes in {scenes_dir}")
    parts = [f"{sum(r.ok for r in reports)} ok"]
    if unloaded:
        parts.append(f"{len(unloaded)} did not load ({', '.join(u.lab for u in unloaded)})")
    with_problems = [r.lab for r in reports if not r.ok]
    if with_problems:
        parts.append(f"{len(with_problems)} with problems ({', '.join(with_problems)})")
    if scene_problems:
        parts.append(f"{_plural(len(scene_problems), 'scene problem')}")
    return f"{head}: {', '.join(parts)}; " + ("no problems" if not bad else _plural(bad, "problem"))


@click.command("validate")
@click.argument("labs", nargs=-1)
@click.option("--course", "course", type=click.Path(exists=True, file_okay=False, path_type=Path), default=None,
              help="validate this course folder's labs (default: the labs named, else --course/GLGRADE_ROOT's, "
                   "else every lab)")
def validate_command(labs, course) -> None:
    """Prove labs before students see them: every lab loads, every scene renders and compares enough
    pixels, the references pass, every listed mistake fails and is diagnosed as itself.

    The report goes to stdout: problems as `file: key: why`, a line per lab, a summary; exit 0 when
    there are none, 1 otherwise.
    """
    import os
    import sys

    from ..io.locations import COURSE_ENV, check_course_folder, course_root

    if course is not None:
        course = course.resolve()
        check_course_folder(course)
        os.environ[COURSE_ENV] = str(course)
    specs, unloaded = _labs_to_validate(tuple(labs), course)
    root = course or course_root()
    # A course's scene files are all proved, used by a lab or not; the built-in ones by the tests.
    scenes_dir = root / "scenes" if not labs and root is not None and (root / "scenes").is_dir() else None
    for u in unloaded:
        for p in u.problems:
            click.echo(str(p))
        click.echo(f"{u.lab}: did not load ({_plural(len(u.problems), 'problem')})")

    def show(report: LabReport) -> None:
        for p in report.problems:
            click.echo(str(p))
        for note in report.notes:
            click.echo(f"{report.lab}: note: {note}", err=True)
        if report.ok:
            click.echo(f"{report.lab}: ok ({report.checks} checks pass with the references, "
                       f"{report.mistakes} mistakes fail and are named)")
        else:
            click.echo(f"{report.lab}: {_plural(len(report.problems), 'problem')}")

    reports, scene_problems = validate_labs(specs, on_report=show, scenes_dir=scenes_dir)
    for p in scene_problems:
        click.echo(str(p))
    click.echo(validation_summary(reports, unloaded, scene_problems, scenes_dir))
    ok = all(r.ok for r in reports) and not unloaded and not scene_problems
    sys.exit(0 if ok else 1)


@click.command("init")
@click.argument("folder", type=click.Path(path_type=Path))
@click.option("--lab", "lab_id", default="first-lab", show_default=True, help="the id of the example lab")
@click.option("--kind", "kind", default=None, metavar="KIND",
              help="the kind of the example lab (default: lighting; a registered kind of lab that has an example: "
                   "lighting, colour, ...)")
@click.option("--title", default=None, help="the course's title, for its README")
@click.option("--profile", "profile_ref", metavar="NAME|FILE", default=None,
              help="write the built-in lighting labs made to fit this interface profile (its scenes adapted)")
@click.option("--from-lab", "from_labs", multiple=True, metavar="LAB",
              help="with --profile: the built-in labs to adapt (default: lighting-terms); may be repeated")
def init_command(folder, lab_id, kind, title, profile_ref, from_labs) -> None:
    """Write a new course folder (its own lab, scene, references, a README) at FOLDER.

    With --profile, the course's labs are built-in lighting labs whose checks use scenes
    the profile can carry (a single-light course gets point-light scenes without
    attenuation); what it still cannot grade is listed.
    """
    import re

    if profile_ref is not None and kind is not None:
        raise GraderError("--kind goes without --profile (--profile's labs are built-in lighting labs, --from-lab)")
    if profile_ref is None:
        if from_labs:
            raise GraderError("--from-lab goes with --profile")
        if not re.fullmatch(r"[a-z0-9][a-z0-9-]*", lab_id):
            raise GraderError(f"--lab {lab_id!r}: a lab id is lower-case letters, digits and hyphens")
        written = init_course(folder, lab=lab_id, kind=kind or "lighting", title=title)
        click.echo(f"wrote {len(written)} files in {folder}; next: glgrade --course {folder} validate")
        return
    made = init_course_for_profile(folder, profile_ref, from_labs or ("lighting-terms",), title)
    for scene, name, changes in made.adapted:
        click.echo(f"scene {scene} -> {name}: " + "; ".join(changes))
    for lab, check, pts, why in made.not_fed:
        click.echo(f"{lab}: {check} ({pts:g} point{'s' if pts != 1 else ''}) is still not graded: {why}")
    for lab, mistake in made.dropped_mistakes:
        click.echo(f"{lab}: mistake {mistake} left out (it speaks of what the profile does not have)")
    for lab, mistake in made.unseen_mistakes:
        click.echo(f"{lab}: mistake {mistake} left out (no check of the adapted scenes shows it)")
    for lab, (graded, total) in made.points.items():
        click.echo(f"{lab}: {graded:g} of {total:g} points graded through the profile "
                   f"({100 * graded / total:.0f} %)" if total else f"{lab}: no checks")
    click.echo(f"wrote {len(made.files)} files in {folder}; next: glgrade --course {folder} validate")
