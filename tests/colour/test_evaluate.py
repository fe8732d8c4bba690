"""The GL side of the colour lab: test shaders, line numbers, missing functions, odd files."""
from __future__ import annotations

import numpy as np
import pytest

from grader.colour import grid as G
from grader.colour.evaluate import GRADER_LINE, SIGNATURES, FunctionEvaluator, fragment_shader
from grader.colour.diagnosis import reference_text
from grader.colour.grade import grade_colour_checks
from grader.io.locations import labs_dir
from grader.io.shaders import MAX_SHADER_BYTES
from grader.model.request import GradingRequest

REFERENCE = reference_text()


@pytest.fixture
def evaluator(ctx):
    ev = FunctionEvaluator(ctx)
    yield ev
    ev.release()


def test_the_test_shader_numbers_the_students_lines_from_one():
    fs = fragment_shader("float luminance(vec3 rgb) { return 0.0; }", "luminance")
    lines = fs.splitlines()
    assert lines[0] == "#version 330 core" and lines[1] == "#line 1 1"
    assert lines[2].startswith("float luminance")
    assert lines[3] == f"#line {GRADER_LINE} 0"


def test_values_come_back_per_point_in_order(evaluator):
    pts = np.random.default_rng(1).random((1000, 3)).astype(np.float32)  # not a multiple of the width
    text = "vec3 rgb_to_cmy(vec3 rgb) { return rgb * 2.0 + vec3(0.0, 1.0, 2.0); }\n"
    out = evaluator.evaluate(text, "rgb_to_cmy", pts)
    assert out.shape == (1000, 3) and out.dtype == np.float32
    assert np.array_equal(out, pts * 2 + np.array([0, 1, 2], dtype=np.float32))


def test_nan_and_inf_survive_the_float_target(evaluator):
    text = "float luminance(vec3 rgb) { return (rgb.x - rgb.y) / (rgb.x - rgb.y) + 1.0 / rgb.z; }\n"
    out = evaluator.evaluate(text, "luminance", np.array([[0.5, 0.5, 1.0], [1.0, 0.0, 0.0]], np.float32))
    assert np.isnan(out[0, 0]) and np.isinf(out[1, 0])


@pytest.mark.parametrize("text, line", [
    ("// one\nfloat luminance(vec3 rgb) {\n  float a = 1.0\n  return a;\n}\n", 4),  # syntax: reported at `return`
    ("\n\n\nfloat luminance(vec3 rgb) {\n  return rgb.x + undefined_thing;\n}\n", 5),  # semantic
    ("vec3 rgb_to_cmy(vec3 rgb) { return 1.0 - rgb; }\n\n\nvec3 bad() { return 1; }\n", 4),
    ("#version 330 core\nfloat luminance(vec3 rgb) {\n  return rgb;\n}\n", 3),  # a #version line is tolerated
])
def test_compile_errors_give_the_students_own_line(ctx, colour_lab, submit, text, line):
    results, verdicts = grade_colour_checks(ctx, GradingRequest.of(colour_lab, repair_budget=0.0), submit(text),
                                            colour_lab.checks)
    assert verdicts and all(v.id == "compile-error" and v.file == "colour.glsl" and v.stage == "fragment" for v in verdicts)
    assert line in {v.line for v in verdicts}
    assert all(v.line is None or v.line <= text.count("\n") for v in verdicts)
    assert len(results) == len(colour_lab.checks)
    assert all(not r.passed and r.score == 0 and "did not compile" in r.message for r in results)


def test_an_unclosed_brace_points_at_the_end_of_the_file(ctx, colour_lab, submit):
    text = "float luminance(vec3 rgb) {\n  return rgb.x;\n"
    _, verdicts = grade_colour_checks(ctx, GradingRequest.of(colour_lab, repair_budget=0.0), submit(text),
                                      colour_lab.checks[:1])
    assert [v.line for v in verdicts] == [2] and "brace" in verdicts[0].message


def test_defining_main_is_explained(ctx, colour_lab, submit):
    text = REFERENCE + "\nvoid main() {}\n"
    results, verdicts = grade_colour_checks(ctx, GradingRequest.of(colour_lab, repair_budget=0.0), submit(text),
                                            colour_lab.checks[:2])
    assert len(verdicts) == 1 and "main" in verdicts[0].message
    assert not any(r.passed for r in results)


def test_a_missing_function_fails_only_its_own_check(ctx, colour_lab, submit):
    start = REFERENCE.index("vec3 linear_to_srgb(vec3 c)")
    end = REFERENCE.index("// Linear sRGB (D65) to CIE XYZ")
    results, verdicts = grade_colour_checks(ctx, GradingRequest.of(colour_lab, repair_budget=0.0),
                                            submit(REFERENCE[:start] + REFERENCE[end:]), colour_lab.checks)
    assert verdicts == []
    by_fn = {c.function: r for c, r in zip(colour_lab.checks, results)}
    bad = by_fn.pop("linear_to_srgb")
    assert not bad.passed and bad.score == 0 and "vec3 linear_to_srgb(vec3 c)" in bad.message
    assert all(r.passed for r in by_fn.values())


def test_a_function_with_another_signature_fails_only_its_check(ctx, colour_lab, submit, checks_for):
    text = REFERENCE.replace("float luminance(vec3 rgb) {\n    return dot(", "vec3 luminance(vec3 rgb) {\n    return vec3(dot(").replace(
        "vec3(0.299, 0.587, 0.114));", "vec3(0.299, 0.587, 0.114)));")
    checks = checks_for(["luminance", "rgb_to_cmy"])
    results, verdicts = grade_colour_checks(ctx, GradingRequest.of(colour_lab, repair_budget=0.0), submit(text), checks)
    assert verdicts == [] and not results[0].passed and "float luminance(vec3 rgb)" in results[0].message
    assert results[1].passed


def test_a_declared_but_undefined_function_fails_only_its_check(ctx, colour_lab, submit, checks_for):
    text = "float luminance(vec3 rgb);\n" + REFERENCE.replace("float luminance(vec3 rgb) {\n    return dot(rgb, vec3(0.299, 0.587, 0.114));\n}\n", "")
    checks = checks_for(["luminance", "rgb_to_cmy"])
    results, verdicts = grade_colour_checks(ctx, GradingRequest.of(colour_lab, repair_budget=0.0), submit(text), checks)
    assert verdicts == [] and not results[0].passed and "luminance" in results[0].message
    assert results[1].passed


def test_a_missing_file_is_a_verdict(ctx, colour_lab, tmp_path):
    results, verdicts = grade_colour_checks(ctx, GradingRequest.of(colour_lab, repair_budget=0.0), tmp_path,
                                            colour_lab.checks)
    assert [v.id for v in verdicts] == ["missing-file"]
    assert all(not r.passed and r.score == 0 for r in results)


def test_a_huge_file_is_refused(ctx, colour_lab, submit):
    folder = submit(REFERENCE + "//" + "x" * MAX_SHADER_BYTES + "\n")
    results, verdicts = grade_colour_checks(ctx, GradingRequest.of(colour_lab, repair_budget=0.0), folder,
                                            colour_lab.checks)
    assert [v.id for v in verdicts] == ["file-too-large"] and not any(r.passed for r in results)


def test_the_starter_compiles_and_scores_nothing(ctx, colour_lab):
    folder = labs_dir() / "colour-models" / "starter"
    results, verdicts = grade_colour_checks(ctx, GradingRequest.of(colour_lab, diagnose=False, repair_budget=0.0),
                                            folder, colour_lab.checks)
    assert verdicts == [] and len(results) == len(SIGNATURES)
    assert all(not r.passed and r.score == 0 for r in results)


def test_every_lab_function_is_evaluated_on_its_grid(evaluator):
    for fn, sig in SIGNATURES.items():
        out = evaluator.evaluate(REFERENCE, fn, G.grid_for(fn))
        assert out.shape == (len(G.grid_for(fn)), sig.components) and np.all(np.isfinite(out))


def test_bom_crlf_and_czech_comments_are_fine(ctx, colour_lab, tmp_path, checks_for):
    text = "// Převod barev: žluťoučký kůň úpěl ďábelské ódy\n" + REFERENCE
    (tmp_path / "colour.glsl").write_bytes(b"\xef\xbb\xbf" + text.replace("\n", "\r\n").encode("utf-8"))
    results, verdicts = grade_colour_checks(ctx, GradingRequest.of(colour_lab, repair_budget=0.0), tmp_path,
                                            checks_for(["luminance", "rgb_to_hls"]))
    assert verdicts == [] and all(r.passed for r in results)
    (tmp_path / "colour.glsl").write_bytes(b"\xef\xbb\xbf// a\r\n\r\nfloat luminance(vec3 rgb) {\r\n  return rgb.x + nope;\r\n}\r\n")
    _, verdicts = grade_colour_checks(ctx, GradingRequest.of(colour_lab, repair_budget=0.0), tmp_path,
                                      checks_for(["luminance"]))
    assert verdicts and {v.line for v in verdicts} == {4}


def test_a_windows_1250_comment_costs_nothing_and_is_noted(grading, colour_lab, tmp_path):
    (tmp_path / "colour.glsl").write_bytes(("// Barevné modely, uloženo ve Windows-1250\n" + REFERENCE).encode("cp1250"))
    result = grading.grade(GradingRequest.of(colour_lab, diagnose=False), tmp_path)
    assert not result.errors and all(c.passed for c in result.checks)
    assert any(n.startswith("colour.glsl: a comment on line 1 is not UTF-8") and "costs nothing" in n
               for n in result.skipped), result.skipped
