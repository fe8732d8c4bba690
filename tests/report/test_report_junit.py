"""JUnit XML: parses, counts right, failures say what is wrong."""
from __future__ import annotations

import xml.etree.ElementTree as ET

from grader.report.junit import write_junit
from report_samples import MISSING_SPECULAR, with_first_error


def parse(result, tmp_path, **kw) -> ET.Element:
    return ET.parse(write_junit(result, tmp_path / "report.xml", **kw)).getroot()


def test_all_pass(all_pass, tmp_path):
    root = parse(all_pass, tmp_path)
    assert root.tag == "testsuites"
    assert (root.get("tests"), root.get("failures"), root.get("errors")) == ("3", "0", "0")
    suite = root.find("testsuite")
    assert suite.get("name") == "phong" and suite.get("time") == "1.840"
    cases = suite.findall("testcase")
    assert [c.get("name") for c in cases] == ["phong-ambient", "phong-diffuse", "phong-full"]
    assert all(c.get("classname") == "phong" and c.get("time") == "0.231" for c in cases)
    assert not suite.findall(".//failure")


def test_failures_carry_diagnosis_and_figures(some_fail, tmp_path):
    root = parse(some_fail, tmp_path, suite_name="lab3")
    suite = root.find("testsuite")
    assert suite.get("name") == "lab3"
    assert (suite.get("tests"), suite.get("failures"), suite.get("errors")) == ("3", "2", "0")
    failure = suite.find("testcase[@name='phong-specular']/failure")
    assert failure.get("message").startswith(f"{MISSING_SPECULAR} (matches: no-specular)")
    assert "max 181.0/255" in failure.get("message")
    assert failure.get("type") == "no-specular"
    assert "Blinn's half vector" in failure.text
    assert suite.find("testcase[@name='phong-diffuse']/failure") is None
    assert "Spot light cones" in suite.find("system-out").text
    props = {p.get("name"): p.get("value") for p in suite.find("properties")}
    assert props["score"] == "2" and props["max_score"] == "6" and props["seed"] == "1234"


def test_compile_errors_are_one_error_testcase(compile_error, compile_error_bare, tmp_path):
    assert (parse(compile_error_bare, tmp_path).get("tests"), parse(compile_error_bare, tmp_path).get("errors")) == ("1", "1")
    root = parse(compile_error, tmp_path)
    assert (root.get("tests"), root.get("failures"), root.get("errors")) == ("4", "3", "1")
    error = root.find("testsuite/testcase[@name='compile']/error")
    assert error.get("type") == "compile-error"
    assert error.get("message").startswith("phong.frag:12 (fragment):")
    assert "phong.vert:30 (vertex): undeclared identifier 'uLightPos'" in error.text


def test_other_verdicts_are_error_testcases(timed_out, tmp_path):
    root = parse(timed_out, tmp_path)
    assert (root.get("tests"), root.get("failures"), root.get("errors")) == ("4", "2", "1")
    error = root.find("testsuite/testcase[@name='timeout']/error")
    assert error.get("type") == "timeout" and error.get("message") == "the shaders took longer than 60 s"


def test_a_failed_checks_own_verdict_is_not_repeated(nan_metrics, tmp_path):
    root = parse(nan_metrics, tmp_path)
    assert (root.get("tests"), root.get("failures"), root.get("errors")) == ("1", "1", "0")
    assert root.find("testsuite/testcase[@name='phong-nan']").get("time") == "0.000"  # NaN time


def test_hidden_checks_left_out_unless_asked(with_hidden, tmp_path):
    root = parse(with_hidden, tmp_path)
    assert [c.get("name") for c in root.iter("testcase")] == ["visible-ok"]
    assert "SECRET-HIDDEN-DETAIL" not in ET.tostring(root, encoding="unicode")
    root = parse(with_hidden, tmp_path, show_hidden=True)
    assert root.get("tests") == "3" and root.get("failures") == "1"


def test_control_characters_in_driver_logs_stay_parseable(compile_error, tmp_path):
    error = parse(with_first_error(compile_error, message="bad\x00byte\x1b[0m"), tmp_path).find(".//error")
    assert "bad\ufffdbyte" in error.text


def test_checks_the_grading_machine_left_unmeasured_are_skipped_not_failed(compile_error, tmp_path):
    from grader.model.verdicts import VerdictKind

    limit = with_first_error(compile_error, id=VerdictKind.GRADER_FAILED, message="GLSL 4.60 is not supported")
    root = parse(limit, tmp_path)
    assert (root.get("failures"), root.get("skipped")) == ("0", "3")  # its three checks measured nothing
    skipped = root.findall("testsuite/testcase/skipped")
    assert len(skipped) == 3 and all(s.get("message").startswith("not graded") for s in skipped)
    assert root.find("testsuite/testcase[@name='grader-failed']/error") is not None  # what stopped it, as an error
    assert parse(compile_error, tmp_path).get("skipped") == "0"  # the student's own compile error: failures
