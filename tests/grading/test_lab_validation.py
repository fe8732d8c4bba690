"""A lab file's mistakes are the teacher's: refused when the lab loads, as ``file: key: why``.

Each case edits a copy of the real lighting-terms lab.toml in the way a teacher
would get it wrong; nothing of it may reach a student as a grader failure.
"""
from __future__ import annotations

import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from grader.io.labs import LabProblems, list_labs, load_lab, scene_file
from grader.io.locations import labs_dir
from grader.io.scenes import scene_path
from grader.model.errors import LabError, SceneError

LAB = "lighting-terms"
COLOUR = "colour-models"


def _lab_copy(tmp_path: Path, lab: str, edit) -> Path:
    folder = tmp_path / lab
    shutil.copytree(labs_dir() / lab, folder)
    path = folder / "lab.toml"
    text = path.read_text(encoding="utf-8")
    edited = edit(text)
    assert edited != text, "the edit must change the lab"
    path.write_text(edited, encoding="utf-8")
    return folder


def _first(find: str, replace: str):
    return lambda text: text.replace(find, replace, 1)


CASES = [
    ("points-nan", LAB, _first("points = 2", "points = nan"), "checks[0].points", "finite"),
    ("points-inf", LAB, _first("points = 2", "points = inf"), "checks[0].points", "finite"),
    ("points-negative", LAB, _first("points = 2", "points = -1"), "checks[0].points", ">= 0"),
    ("tolerance-nan", LAB, _first('term = "ambient"', 'term = "ambient"\ntolerance = { pixel = nan }'),
     "checks[0].tolerance.pixel", "finite"),
    ("tolerance-inf", LAB, _first('term = "ambient"', 'term = "ambient"\ntolerance = { max = inf }'),
     "checks[0].tolerance.max", "finite"),
    ("tolerance-negative", LAB, _first('term = "ambient"', 'term = "ambient"\ntolerance = { mean = -0.1 }'),
     "checks[0].tolerance.mean", ">= 0"),
    ("lab-tolerance-nan", COLOUR, _first("pixel = 1e-4", "pixel = nan"), "tolerance.pixel", "finite"),
    ("scene-missing", LAB, _first('scene = "sphere-directional"', 'scene = "sphere-directionl"'),
     "checks[0].scene", "sphere-directional"),
    ("reference-missing", LAB, _first('reference = "phong"', 'reference = "phongg"'),
     "programs[0].reference", "phongg.vert"),
    ("lab-mutant-unknown", LAB, _first('"diffuse-not-clamped"', '"diffuse-not-clampd"'),
     "mutants[2]", "diffuse-not-clamped"),
    ("check-mutant-unknown", LAB, _first('term = "ambient"', 'term = "ambient"\nmutants = ["*", "no-such-mistake"]'),
     "checks[0].mutants[1]", "is not in the catalogue"),
    ("colour-mutant-unknown", COLOUR, _first('"hue-radians"', '"hue-radian"'), "mutants[1]", "hue-radians"),
    ("lighting-mutant-in-colour-lab", COLOUR, _first('"hue-radians"', '"diffuse-not-clamped"'), "mutants[1]",
     "catalogue of colour mistakes"),
    ("no-checks", LAB, lambda t: t[:t.index("[[checks]]")].replace("[[programs]]", "checks = []\n\n[[programs]]"),
     "checks", "at least one check"),
]


@pytest.mark.parametrize("name, lab, edit, key, why", CASES, ids=[c[0] for c in CASES])
def test_bad_lab_files_are_refused_when_the_lab_loads(tmp_path, name, lab, edit, key, why):
    folder = _lab_copy(tmp_path, lab, edit)
    with pytest.raises(LabError) as err:
        load_lab(folder)
    message = str(err.value)
    assert message.startswith(f"{folder / 'lab.toml'}: {key}: "), message
    assert why in message, message


def test_the_shipped_labs_load_and_scene_file_agrees_with_the_scene_loader():
    labs = list_labs()
    assert len(labs) >= 5
    for lab in labs:
        for check in lab.checks:
            if getattr(check, "scene", None):
                assert scene_file(check.scene) == scene_path(check.scene)
    assert scene_file("no-such-scene") is None
    with pytest.raises(SceneError):
        scene_path("no-such-scene")


def test_a_bad_lab_is_the_teachers_error_at_the_command_line(tmp_path):
    """Before any student is graded: exit 2 and the one line, not a grader-failed KeyError per student."""
    folder = _lab_copy(tmp_path, LAB, _first('scene = "sphere-directional"', 'scene = "missing-scene"'))
    subs = tmp_path / "subs" / "alice"
    shutil.copytree(Path(__file__).resolve().parents[2] / "examples" / "submissions" / "phong-correct", subs)
    script = Path(sys.executable).with_name("glgrade")
    cmd = [str(script)] if script.is_file() else [sys.executable, "-m", "grader.cli"]
    for args in (["batch", folder, subs.parent, "--out", tmp_path / "out", "--no-progress"],
                 ["check", folder, subs]):
        proc = subprocess.run([*cmd, *map(str, args)], capture_output=True, text=True, timeout=120)
        assert proc.returncode == 2, proc.stdout + proc.stderr
        assert re.search(r"lab\.toml: checks\[0\]\.scene: no scene file missing-scene\.toml", proc.stderr), proc.stderr
        assert "Traceback" not in proc.stderr
    assert not (tmp_path / "out" / "results.sqlite").exists()


def test_every_name_that_does_not_resolve_is_said_at_once(tmp_path):
    """A misspelt reference, scene and two mistake ids: four lines, in the file's order, not one at a time."""
    def edit(text):
        text = text.replace('reference = "phong"', 'reference = "toon"', 1)
        text = text.replace('scene = "backlit-rim"', 'scene = "backlit-rm"', 1)
        text = text.replace('"diffuse-not-clamped"', '"diffuse-not-clamp"', 1)
        return text.replace('term = "ambient"', 'term = "ambient"\nmutants = ["no-such-mistake"]', 1)

    folder = _lab_copy(tmp_path, LAB, edit)
    with pytest.raises(LabProblems) as err:
        load_lab(folder)
    keys = [p.key for p in err.value.problems]
    assert keys == ["mutants[2]", "programs[0].reference", "checks[0].mutants[0]", "checks[3].scene"]
    lines = str(err.value).splitlines()
    assert len(lines) == 4 and all(line.startswith(str(folder / "lab.toml") + ": ") for line in lines)
    assert isinstance(err.value, LabError) and err.value.key == "mutants[2]"
