"""The repair search (grader/grading/repair.py): a cause is named only when an edit of the
student's own code makes the failing checks pass, and then the report points at the line.

Each slip is made here from the example submission by one textual change, so the true
fault's line is known; the search is given a budget far above what it needs, so that what
it finds does not depend on the machine's speed (it stops at the first verified repair, in
an order that depends only on the code)."""
from __future__ import annotations

import dataclasses
import shutil
from pathlib import Path

import pytest

from grader.io.labs import find_lab
from grader.model.result import SubmissionResult
from grader.report import wording
from grader.model.request import GradingRequest

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "submissions" / "phong-correct"
BUDGET = 120.0  # seconds: never reached on a quiet machine (the searches below take under 2 s)

pytestmark = pytest.mark.slow


def _slip(tmp_path: Path, find: str, replace: str, name: str = "slip") -> tuple[Path, int]:
    """The example with one change in phong.frag, and the 1-based line of the change."""
    folder = tmp_path / name
    shutil.copytree(EXAMPLE, folder)
    text = (folder / "phong.frag").read_text(encoding="utf-8")
    assert text.count(find) == 1, find
    at = text.index(find)
    (folder / "phong.frag").write_text(text.replace(find, replace), encoding="utf-8")
    return folder, text.count("\n", 0, at) + 1


def _failing(result):
    return [c for c in result.checks if not c.passed]


@pytest.fixture(scope="module")
def lighting_terms():
    return find_lab("lighting-terms")


def test_specular_times_ndotl_is_located_at_its_line(grading, lighting_terms, tmp_path):
    folder, line = _slip(tmp_path, "lt.specular.rgb * material.specular.rgb;",
                         "lt.specular.rgb * material.specular.rgb * max(lambert, 0.0);")
    result = grading.grade(GradingRequest.of(lighting_terms, repair_budget=BUDGET), folder)
    failing = _failing(result)
    assert failing and {c.id for c in failing} >= {"specular"}
    for c in failing:
        assert c.repairs, (c.id, c.message)
        r = c.repairs[0]
        assert (r.file, r.line, r.operator) == ("phong.frag", line, "drop-factor")
        assert set(r.fixes) == {x.id for x in failing}
        assert r.after is None  # the lab's default: where, and what kind of change, not the fixed code
        assert c.message.startswith(f"phong.frag:{line} ")
        assert "max(lambert, 0.0)" in r.source_line
        assert wording.diagnosis(c) == c.message
        assert c.metrics["repair_parsed"] is True
    # The JSON carries the repairs and reads back exactly.
    again = SubmissionResult.from_dict(result.to_dict())
    assert again.checks == result.checks


def test_edit_mode_shows_the_change_and_off_searches_nothing(grading, lighting_terms, tmp_path):
    folder, line = _slip(tmp_path, "lt.specular.rgb * material.specular.rgb;",
                         "lt.specular.rgb * material.specular.rgb * max(lambert, 0.0);")
    shown = grading.grade(GradingRequest.of(dataclasses.replace(lighting_terms, repairs="edit"), repair_budget=BUDGET),
                          folder)
    r = _failing(shown)[0].repairs[0]
    assert r.after is not None and "max(lambert, 0.0)" not in r.after and "max(lambert, 0.0)" in r.before
    assert "removing the factor `max(lambert, 0.0)` makes" in _failing(shown)[0].message
    teacher = grading.grade(GradingRequest.of(lighting_terms, repair_budget=BUDGET, show_edits=True), folder)
    assert _failing(teacher)[0].repairs[0].after == r.after
    off = grading.grade(GradingRequest.of(dataclasses.replace(lighting_terms, repairs="off"), repair_budget=BUDGET),
                        folder)
    assert all(not c.repairs and "repair_tried" not in c.metrics for c in off.checks)


# The light vector taken as position.xyz - P for every light, a directional one (w = 0) included.
DIRECTIONAL_AS_POINT = ("""        if (lt.position.w == 0.0) {
            L = normalize(lt.position.xyz);
        } else {
            vec3 d = lt.position.xyz / lt.position.w - vPos;
            float dist = length(d);
            L = d / dist;
            attenuation""", """        vec3 d = lt.position.xyz - vPos;
        float dist = length(d);
        L = d / dist;
        if (lt.position.w != 0.0) {
            attenuation""")


def test_directional_light_treated_as_point_is_named(grading, lighting_terms, tmp_path):
    folder, line = _slip(tmp_path, *DIRECTIONAL_AS_POINT)
    result = grading.grade(GradingRequest.of(lighting_terms, repair_budget=BUDGET), folder)
    failing = _failing(result)
    assert failing
    for c in failing:
        assert c.repairs and c.repairs[0].line == line and c.repairs[0].operator == "directional-light", c.message
        assert c.diagnoses and c.diagnoses[0].id == "directional-light-as-point"
        assert "directional light" in c.message


def test_the_scenes_put_a_directional_light_taken_for_a_point_among_the_first_edits(grading, lighting_terms, tmp_path):
    # Every failing check is lit by a directional light and the point-lit one passes: the edit
    # that makes the light vector w-aware is among the edits tried whatever the clock says
    # (repair.MIN_TRIALS), so a loaded machine still finds it.
    folder, line = _slip(tmp_path, *DIRECTIONAL_AS_POINT)
    result = grading.grade(GradingRequest.of(lighting_terms, repair_budget=1e-9), folder)
    failing = _failing(result)
    assert failing and {c.id for c in failing} >= {"diffuse", "sum-directional"}
    assert "sum-point" not in {c.id for c in failing}
    for c in failing:
        assert c.repairs and c.repairs[0].line == line and c.repairs[0].operator == "directional-light", c.message
        assert c.metrics["repair_tried"] <= 13


def test_a_search_out_of_time_says_so_rather_than_leaving_the_cause_unexplained(grading, lighting_terms, tmp_path):
    folder, _ = _slip(tmp_path, "float nh = max(dot(N, H), 0.0);", "float nh = max(dot(N, H), 0.0) * 0.8 + 0.1;")
    result = grading.grade(GradingRequest.of(lighting_terms, repair_budget=1e-9), folder)
    unsolved = [c.id for c in _failing(result) if not c.repairs]
    assert unsolved
    said = [n for n in result.skipped if "ran out" in n]
    assert len(said) == 1 and "--repair-budget" in said[0] and all(c in said[0] for c in unsolved), result.skipped
    # With the time to try every edit, the same search ends on its trial count, and says nothing of time.
    result = grading.grade(GradingRequest.of(lighting_terms, repair_budget=BUDGET), folder)
    assert not [n for n in result.skipped if "ran out" in n]


def test_gamma_on_the_output_is_not_called_a_shininess_mistake(grading, lighting_terms, tmp_path):
    folder, line = _slip(tmp_path, "    colour = vec4(min(max(sum, vec3(0.0)), vec3(1.0)), material.diffuse.a);\n",
                         "    colour = vec4(min(max(sum, vec3(0.0)), vec3(1.0)), material.diffuse.a);\n"
                         "    colour.rgb = pow(colour.rgb, vec3(1.0 / 2.2));\n")
    result = grading.grade(GradingRequest.of(lighting_terms, repair_budget=BUDGET), folder)
    failing = _failing(result)
    assert failing
    for c in failing:
        assert c.repairs and c.repairs[0].line == line + 1, c.message
        assert not any(d.id.startswith("shininess") for d in c.diagnoses)
        assert "shininess" not in c.message


def test_spot_direction_sign_is_not_called_a_cutoff_mistake(grading, tmp_path):
    lab = find_lab("light-sources")
    folder, line = _slip(tmp_path, "dot(-L, normalize(lt.spotDirection))", "dot(L, normalize(lt.spotDirection))")
    result = grading.grade(GradingRequest.of(lab, repair_budget=BUDGET), folder)
    failing = _failing(result)
    assert failing
    for c in failing:
        assert c.repairs and c.repairs[0].line == line and c.repairs[0].operator == "negate-vector", c.message
        assert not any("cutoff" in d.id for d in c.diagnoses)


def test_no_repair_means_no_named_cause(grading, lighting_terms, tmp_path):
    """A slip no operator undoes: whatever the catalogue's pictures resemble is not said as a cause."""
    folder, _ = _slip(tmp_path, "float nh = max(dot(N, H), 0.0);", "float nh = max(dot(N, H), 0.0) * 0.8 + 0.1;")
    # Whatever the search gets through in its time, what it does not verify is not said.
    result = grading.grade(GradingRequest.of(lighting_terms, repair_budget=1.0), folder)
    for c in _failing(result):
        if not c.repairs:
            assert not c.diagnoses, (c.id, [d.id for d in c.diagnoses])
            assert "looks exactly like" not in c.message.lower() and "resembles" not in c.message.lower()


def test_a_passing_submission_costs_no_search(grading, lighting_terms):
    result = grading.grade(GradingRequest.of(lighting_terms, repair_budget=BUDGET), EXAMPLE)
    assert result.passed
    assert all(not c.repairs and "repair_tried" not in c.metrics for c in result.checks)


def test_feedback_mode_is_validated(tmp_path):
    from grader.io.labs import load_lab
    from grader.model.errors import LabError

    src = find_lab("lighting-terms").root
    folder = tmp_path / "lighting-terms"
    shutil.copytree(src, folder)
    toml = folder / "lab.toml"
    toml.write_text(toml.read_text(encoding="utf-8") + '\n[feedback]\nrepairs = "everything"\n', encoding="utf-8")
    with pytest.raises(LabError, match="feedback.repairs"):
        load_lab(folder)
