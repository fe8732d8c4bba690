"""``glgrade gradescope`` / ``prairielearn`` / ``check --junit`` in real processes, against the platforms' fields."""
from __future__ import annotations

import base64
import json
import xml.etree.ElementTree as ET

import pytest

from .classgen import LAB, ROOT, faulty_files, huge_zip, reference_files, syntax_error_files, write_folder, write_zip
from .conftest import run_glgrade

pytestmark = pytest.mark.slow
FULL = 15.0
GRADESCOPE_STATUS = {"passed", "failed"}
GRADESCOPE_VISIBILITY = {"hidden", "after_due_date", "after_published", "visible"}


def _validate_gradescope(d: dict) -> None:
    """The fields of Gradescope's results.json specification, with their types."""
    assert isinstance(d["score"], (int, float)) and isinstance(d["execution_time"], (int, float))
    assert isinstance(d.get("output", ""), str) and isinstance(d.get("extra_data", {}), dict)
    assert isinstance(d["tests"], list) and d["tests"]
    for t in d["tests"]:
        assert isinstance(t["name"], str) and t["name"]
        assert isinstance(t["score"], (int, float)) and isinstance(t["max_score"], (int, float))
        assert 0 <= t["score"] <= t["max_score"] or t["max_score"] == 0
        assert t["status"] in GRADESCOPE_STATUS and isinstance(t["output"], str)
        assert t["visibility"] in GRADESCOPE_VISIBILITY
    assert d["score"] == pytest.approx(sum(t["score"] for t in d["tests"]))


def _gradescope(tmp_path, files=None, *, lab=LAB, submission=None, extra=(), rc=0):
    if submission is None:
        submission = write_folder(tmp_path / "submission", files)
    results = tmp_path / "results" / "results.json"
    proc = run_glgrade("gradescope", lab, "--submission", submission, "--results", results, "--timeout", "60",
                       *extra, check=False)
    assert proc.returncode == rc, proc.stdout + proc.stderr
    assert "Traceback" not in proc.stderr
    return json.loads(results.read_text())


def test_gradescope_correct_submission(tmp_path):
    d = _gradescope(tmp_path, reference_files(), extra=("--seed", "5"))
    _validate_gradescope(d)
    assert d["score"] == FULL and all(t["status"] == "passed" for t in d["tests"])
    hidden = [t for t in d["tests"] if "hidden-sum" in t["name"]]
    assert len(hidden) == 1 and hidden[0]["visibility"] == "after_due_date"
    assert d["extra_data"]["seed"] == 5 and d["extra_data"]["renderer"].startswith("llvmpipe")
    assert d["extra_data"]["lab"] == LAB


def test_gradescope_faulty_submission_says_why(tmp_path):
    d = _gradescope(tmp_path, faulty_files())
    _validate_gradescope(d)
    assert 0 < d["score"] < FULL
    failed = [t for t in d["tests"] if t["status"] == "failed"]
    assert failed and any("diffuse-not-clamped" in t["output"] for t in failed)
    assert isinstance(d["extra_data"]["seed"], int)  # a random seed, recorded


def test_gradescope_grader_crash_is_a_visible_failed_test(tmp_path):
    d = _gradescope(tmp_path, reference_files(), lab="no-such-lab")  # exit 0: the written result is what counts
    assert d["score"] == 0 and d["tests"]
    (test,) = d["tests"]
    assert test["name"] == "grader failed" and test["status"] == "failed" and test["visibility"] == "visible"
    assert "no-such-lab" in test["output"]


def test_gradescope_missing_submission_folder_is_a_grader_failure(tmp_path):
    d = _gradescope(tmp_path, lab=LAB, submission=tmp_path / "nowhere")
    assert d["tests"][0]["name"] == "grader failed" and d["max_score"] == FULL


def test_prairielearn_grader_failure_exits_0_so_that_its_ungradable_result_is_read(tmp_path):
    """PrairieLearn's grader host reads results.json only after the entrypoint exits 0 (docs/platforms.md)."""
    student = write_folder(tmp_path / "student", reference_files())
    results = tmp_path / "results" / "results.json"
    proc = run_glgrade("prairielearn", "no-such-lab", "--student", student, "--results", results, check=False)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert "grader failed" in proc.stdout and "no-such-lab" in proc.stderr and "Traceback" not in proc.stderr
    d = json.loads(results.read_text())
    assert d["gradable"] is False and d["format_errors"][0].startswith("grader failed") and "no-such-lab" in d["output"]


@pytest.mark.parametrize("platform", ["gradescope", "prairielearn"])
def test_a_results_file_that_cannot_be_written_is_exit_2_without_a_traceback(tmp_path, platform):
    blocker = tmp_path / "a-file"
    blocker.write_text("")
    student = write_folder(tmp_path / "student", reference_files())
    where = "--submission" if platform == "gradescope" else "--student"
    proc = run_glgrade(platform, LAB, where, student, "--results", blocker / "results.json", check=False)
    assert proc.returncode == 2 and "Traceback" not in proc.stderr, proc.stderr
    assert "the results file cannot be written" in proc.stderr


@pytest.mark.parametrize("platform", ["gradescope", "prairielearn"])
def test_interface_on_the_platform_commands_replaces_the_labs_profile(tmp_path, platform):
    """A course's own uniform names (LearnOpenGL's) graded in full through --interface, as check and batch do;
    without it the same files do not match glgrade's interface."""
    lab = ROOT / "tests" / "interfaces" / "labs" / "point-light-terms"
    student = ROOT / "tests" / "interfaces" / "shaders" / "learnopengl" / "correct"
    where = "--submission" if platform == "gradescope" else "--student"
    scores = {}
    for extra in ((), ("--interface", "learnopengl")):
        results = tmp_path / f"{platform}{len(extra)}.json"
        proc = run_glgrade(platform, lab, where, student, "--results", results, "--timeout", "60", *extra, check=False)
        assert proc.returncode == 0, proc.stdout + proc.stderr
        d = json.loads(results.read_text())
        scores[extra] = d["score"] / (d["max_score"] if platform == "gradescope" else 1.0)
    assert scores == {(): 0.0, ("--interface", "learnopengl"): 1.0}
    bad = run_glgrade(platform, lab, where, student, "--results", tmp_path / "bad.json", "--interface", "learnopengI",
                      check=False)
    assert bad.returncode == 0 and "learnopengl" in bad.stderr  # no such profile: a grader failure, near name given


def test_gradescope_bad_archive_is_the_students_zero(tmp_path):
    sub = tmp_path / "submission"
    sub.mkdir()
    huge_zip(sub / "upload.zip", mb=8)
    d = _gradescope(tmp_path, submission=sub)
    _validate_gradescope(d)
    assert d["score"] == 0 and any("bad-archive" in t["name"] for t in d["tests"])


def _prairielearn(tmp_path, files):
    student = write_folder(tmp_path / "student", files)
    results = tmp_path / "results" / "results.json"
    proc = run_glgrade("prairielearn", LAB, "--student", student, "--results", results, "--timeout", "60", check=False)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert results.stat().st_size < 1_000_000
    return json.loads(results.read_text())


def test_prairielearn_faulty_submission(tmp_path):
    d = _prairielearn(tmp_path, faulty_files())
    assert d["gradable"] is True and 0 < d["score"] < 1
    assert isinstance(d["message"], str) and d["message"]
    hidden = [t for t in d["tests"] if t["name"] == "hidden check"]
    assert len(hidden) == 1 and "diffuse" not in hidden[0]["output"]
    assert "points" not in hidden[0] and "max_points" not in hidden[0]  # a hidden check's points are not shown
    for t in d["tests"]:
        if t is not hidden[0]:
            assert isinstance(t["name"], str) and 0 <= t["points"] <= t["max_points"]
    assert d["images"], "failed checks come with their pictures"
    for image in d["images"]:
        assert image["label"] and image["url"].startswith("data:image/png;base64,")
        assert base64.b64decode(image["url"].split(",", 1)[1])[:8] == b"\x89PNG\r\n\x1a\n"


def test_prairielearn_compile_error_is_not_gradable(tmp_path):
    d = _prairielearn(tmp_path, syntax_error_files())
    assert d["gradable"] is False and d["score"] == 0
    assert d["format_errors"] and any("phong.frag" in e for e in d["format_errors"])


def test_prairielearn_correct_submission_in_a_nested_zip(tmp_path):
    student = tmp_path / "student"
    student.mkdir()
    write_zip(student / "lab.zip", [(f"lab/{n}", t) for n, t in reference_files().items()])
    results = tmp_path / "results.json"
    run_glgrade("prairielearn", LAB, "--student", student, "--results", results)
    d = json.loads(results.read_text())
    assert d["gradable"] is True and d["score"] == 1.0 and d["images"] == []


def test_check_junit_parses(tmp_path):
    junit = tmp_path / "report.xml"
    proc = run_glgrade("check", LAB, write_folder(tmp_path / "carol", faulty_files()), "--junit", junit)
    assert proc.returncode == 1
    root = ET.parse(junit).getroot()
    assert root.tag == "testsuites"
    (suite,) = root.findall("testsuite")
    cases = suite.findall("testcase")
    assert len(cases) == int(suite.get("tests")) >= 8
    failures = [c for c in cases if c.find("failure") is not None]
    assert len(failures) == int(suite.get("failures")) > 0
    assert any(c.find("failure").get("type") == "diffuse-not-clamped" for c in failures)
    assert all(c.get("classname") == LAB for c in cases)


def test_check_junit_for_a_compile_error(tmp_path):
    junit = tmp_path / "report.xml"
    run_glgrade("check", LAB, write_folder(tmp_path / "dave", syntax_error_files()), "--junit", junit)
    suite = ET.parse(junit).getroot().find("testsuite")
    errors = [c for c in suite.findall("testcase") if c.find("error") is not None]
    assert [c.get("name") for c in errors] == ["compile"]
    assert errors[0].find("error").get("type") == "compile-error"



def _nan_files() -> dict[str, str]:
    """NaN wherever the light falls: a nan-output verdict that lists every check, the hidden one included."""
    from .classgen import MAIN_BODY, _patched

    return _patched(MAIN_BODY, "fragColour = lightColour(eyePosition, normalize(eyeNormal))"
                               " * sqrt(-1.0 - eyePosition.x * eyePosition.x);")


def test_platforms_never_show_a_hidden_check_before_release(tmp_path):
    """Once "Seen in: ... hidden-sum (scene two-lights-torus, 4 pixels, the first at x=9 y=35)" was visible."""
    secrets = ("hidden-sum", "two-lights-torus")
    d = _gradescope(tmp_path / "gs", _nan_files(), extra=("--seed", "5"))
    _validate_gradescope(d)
    visible = d["output"] + "".join(t["name"] + t["output"] for t in d["tests"] if t["visibility"] == "visible")
    assert "nan-output" in d["output"] and "Seen in: ambient (scene sphere-directional" in d["output"]
    for secret in secrets:
        assert secret not in visible, secret
    (hidden,) = [t for t in d["tests"] if "hidden-sum" in t["name"]]
    assert hidden["visibility"] == "after_due_date" and "two-lights-torus" in hidden["output"]
    assert all(t["visibility"] != "hidden" for t in d["tests"])  # "hidden" would leave the total visible

    pl = _prairielearn(tmp_path / "pl", _nan_files())
    text = json.dumps(pl, ensure_ascii=False)
    for secret in secrets:
        assert secret not in text, secret
    assert "nan-output" in pl["output"]


def test_platform_messages_show_no_server_paths(tmp_path):
    files = {"phong.vert": reference_files()["phong.vert"]}  # phong.frag missing
    d = _gradescope(tmp_path / "gs", files)
    text = json.dumps(d)
    assert "phong.frag" in text and str(tmp_path) not in text and "glgrade-" not in text
    pl = _prairielearn(tmp_path / "pl", files)
    assert "phong.frag" in json.dumps(pl) and str(tmp_path) not in json.dumps(pl) and "glgrade-" not in json.dumps(pl)


def test_twelve_thousand_compile_errors_still_give_bounded_valid_results(tmp_path):
    """Once a 1.18 MB results.json that PrairieLearn refuses: now both files fit and say what was cut."""
    from .classgen import MAIN_BODY, _patched

    files = _patched(MAIN_BODY, "".join(f"q{i};\n" for i in range(12_000)) + MAIN_BODY)
    pl = _prairielearn(tmp_path / "pl", files)  # asserts the file is under 1 MB
    assert pl["gradable"] is False and pl["score"] == 0
    assert pl["format_errors"][0].startswith("phong.frag:") and "q0" in pl["format_errors"][0]
    assert "more cut to keep the result under PrairieLearn's 1 MB limit" in pl["format_errors"][-1]
    assert "cut to keep the result under" in pl["output"]
    gs_file = tmp_path / "gs" / "results" / "results.json"
    gs = _gradescope(tmp_path / "gs", files)
    _validate_gradescope(gs)
    assert gs_file.stat().st_size < 1_000_000
    (compiles,) = [t for t in gs["tests"] if t["name"] == "Shaders compile"]
    assert "q0" in compiles["output"] and "cut to keep the result under 1 MB" in gs["output"] + compiles["output"]


def test_a_damaged_upload_is_the_students_zero_on_both_platforms(tmp_path):
    from .classgen import flipped_deflate_zip

    sub = tmp_path / "submission"
    sub.mkdir()
    flipped_deflate_zip(sub / "upload.zip", reference_files())
    d = _gradescope(tmp_path, submission=sub)
    _validate_gradescope(d)
    assert d["score"] == 0 and not any(t["name"] == "grader failed" for t in d["tests"])
    (problem,) = [t for t in d["tests"] if "bad-archive" in t["name"]]
    assert "upload.zip" in problem["output"] and "damaged" in problem["output"] and str(tmp_path) not in problem["output"]
    results = tmp_path / "pl.json"
    run_glgrade("prairielearn", LAB, "--student", sub, "--results", results)
    pl = json.loads(results.read_text())
    assert pl["score"] == 0 and "grader failed" not in pl["message"] and "damaged" in pl["output"]
    assert pl["gradable"] is False and any("upload.zip" in e for e in pl["format_errors"])  # invalid input: no attempt lost


def test_a_grader_failure_shows_the_error_but_not_the_containers_paths(tmp_path):
    import shutil

    from grader.io.locations import labs_dir

    lab = tmp_path / "labs" / LAB
    shutil.copytree(labs_dir() / LAB, lab)
    toml = lab / "lab.toml"
    toml.write_text(toml.read_text().replace('scene = "sphere-directional"', 'scene = "missing-scene"', 1))
    d = _gradescope(tmp_path, reference_files(), lab=lab)  # the teacher's error, told in the written result
    (test,) = d["tests"]
    assert test["name"] == "grader failed" and "lab.toml: checks[0].scene: no scene file missing-scene" in test["output"]
    assert str(tmp_path) not in json.dumps(d)
