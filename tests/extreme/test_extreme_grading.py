"""The grader on the extreme scenes: finite, fair to a correct submission, and
a NaN-producing one is told so (verdict nan-output) instead of crashing it."""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from grader.diagnose.submission import write_reference_submission
from grader.io.scenes import list_scenes
from grader.model.lab import LabSpec, LightingCheck, ProgramSpec
from grader.model.request import GradingRequest

ROOT = Path(__file__).resolve().parents[2]
PHONG_CORRECT = ROOT / "examples" / "submissions" / "phong-correct"
EXTREME = [p.stem for p in list_scenes("extreme")]
# Scenes whose reference leaves nothing to compare (every lit pixel undefined): a check on
# them is the lab's fault, a lab-error verdict and never a pass (docs/thresholds.md).
NOTHING_TO_COMPARE = {"attenuation-zero"}
pytestmark = pytest.mark.filterwarnings("ignore::grader.io.scenes.SceneWarning")


def extreme_lab(programs=("phong",), provides_nmatrix: bool = True) -> LabSpec:
    """A lab with one full-equation check per extreme scene and reference program."""
    specs = tuple(ProgramSpec(p, f"{p}.vert", f"{p}.frag", p) for p in programs)
    checks = tuple(LightingCheck(id=f"{p}-{name}", title=f"{p} on {name}", points=1.0, program=p,
                                 scene=f"extreme/{name}") for p in programs for name in EXTREME)
    return LabSpec(id="extreme", title="extreme scenes", kind="lighting", root=ROOT,
                   files=tuple(f for s in specs for f in (s.vertex, s.fragment)), programs=specs,
                   provides_nmatrix=provides_nmatrix, checks=checks,
                   mutants=("clamp-missing", "diffuse-not-clamped", "light-vector-not-normalized"))


def _finite_metrics(check) -> bool:
    return all(math.isfinite(v) for k, v in check.metrics.items() if isinstance(v, float))


def _split_lab_errors(result):
    """(the other verdicts, the checks on scenes with nothing to compare, the rest), asserting
    that exactly those checks failed as the lab's fault."""
    lab_errors = [v for v in result.errors if v.id == "lab-error"]
    assert len(lab_errors) == 1
    empty = [c for c in result.checks if c.scene.removeprefix("extreme/") in NOTHING_TO_COMPARE]
    assert empty and all(not c.passed and c.metrics["reference_pixels"] == 0 for c in empty)
    assert all(c.id in lab_errors[0].message for c in empty)
    return ([v for v in result.errors if v.id != "lab-error"], empty,
            [c for c in result.checks if c not in empty])


@pytest.mark.slow
def test_a_correct_student_passes_every_extreme_scene(grading):
    result = grading.grade(GradingRequest.of(extreme_lab()), PHONG_CORRECT)
    errors, _, checks = _split_lab_errors(result)
    assert errors == []
    failed = [(c.id, c.message) for c in checks if not c.passed]
    assert not failed, failed
    assert all(_finite_metrics(c) for c in result.checks)


@pytest.mark.slow
def test_the_inlined_references_pass_in_every_shading_mode(grading, tmp_path):
    lab = extreme_lab(("phong", "gouraud", "flat"))
    result = grading.grade(GradingRequest.of(lab), write_reference_submission(lab, tmp_path))
    errors, _, checks = _split_lab_errors(result)
    assert errors == [] and all(c.passed for c in checks)
    assert max(c.metrics.get("max_error", 0.0) for c in checks) == 0.0


NAN_FRAGMENT = """#version 330 core
uniform vec4 globalAmbient;
in vec3 vPos;
in vec3 vNormal;
out vec4 colour;
void main()
{
    vec3 zero = vPos - vPos;   // 0 / 0 on every pixel, not folded at compile time
    colour = vec4(zero / length(zero) + globalAmbient.rgb, 1.0);
}
"""


def test_a_nan_producing_student_gets_nan_output_not_a_crash(grading, tmp_path):
    folder = tmp_path / "nan"
    folder.mkdir()
    (folder / "phong.vert").write_text((PHONG_CORRECT / "phong.vert").read_text())
    (folder / "phong.frag").write_text(NAN_FRAGMENT)
    lab = extreme_lab()
    result = grading.grade(GradingRequest.of(lab), folder)
    assert not result.passed
    assert any(v.id == "nan-output" for v in result.errors)
    _, empty, checks = _split_lab_errors(result)
    for c in empty:
        # every pixel is don't-care (1/0 attenuation): the check is the lab's error, not a NaN verdict
        assert "nonfinite_pixels" not in c.metrics and "fault of the lab" in c.message
    for c in checks:
        assert not c.passed and c.metrics["nonfinite_pixels"] > 0, c.id
        assert c.message


def test_the_grader_masks_are_consistent_on_extreme_scenes(grading):
    """The grading session's own masks: don't-care inside coverage, reasons counted, references finite."""
    for name in EXTREME:
        state = grading.scene_state(f"extreme/{name}")
        for program in ("phong", "gouraud", "flat"):
            masks = state.mask(program, "full")
            ref = grading.reference_render(state, program, "full")
            assert np.isfinite(ref.colour[masks.coverage]).all(), (name, program)
            assert not (masks.dont_care & ~masks.coverage).any()
            assert set(masks.dont_care_reasons) >= {"terminator", "cone-edge", "undefined"}
