"""The colour lab names a mistake only when its values explain the student's (grader/diagnose/match.py's rule).

Wrong colour functions a student could write that are no mistake of the
catalogue: a wrong hue sector, channel orders the catalogue lacks, power
curves with wrong constants, weights near (but not) a catalogue's, two
mistakes at once.  Each is caught by its check, is named as nothing, and its
message says which grid points are wrong, in which outputs, by how much.
Under the old rule (a mistake 4x closer than the reference, by mean distance)
five of them were named as a catalogue mistake they are not.
"""
from __future__ import annotations

from pathlib import Path

import pytest

from grader.colour.grade import grade_colour_checks
from grader.report.wording import diagnosis_line
from grader.model.request import GradingRequest

VARIANTS = Path(__file__).parent / "correct_variants"

# (variant, find, replace, function, what the message must say besides the worst point)
UNEXPLAINED = [
    # the green-max sextant with its difference the wrong way round
    ("chroma_style", "H = (b - r) / C + 2.0;", "H = (r - b) / C + 2.0;", "rgb_to_hls",
     "off: H by up to 120 degrees; L and S are right; all the wrong values are at the colours whose hue lies "
     "between yellow and cyan (60-180 degrees)"),
    # the blue-max sextant starting at 3 instead of 4
    ("chroma_style", "H = (r - g) / C + 4.0;", "H = (r - g) / C + 3.0;", "rgb_to_hls",
     "all the wrong values are at the colours whose hue lies between cyan and magenta (180-300 degrees)"),
    # radians' factor for degrees
    ("chroma_style", "H *= 60.0;", "H *= 57.2958;", "rgb_to_hls", "off: H by up to"),
    # the saturation by the tutorials' formula with a large epsilon
    ("chroma_style", "S = L > 0.5 ? C / (2.0 - 2.0 * L) : C / (2.0 * L);", "S = C / (1.0 - abs(2.0 * L - 1.0) + 1e-3);",
     "rgb_to_hls", "off: S by up to"),
    # the hue in turns and not wrapped: two catalogue mistakes at once, neither explains it
    ("colorsys_style", "h = fract(h / 6.0);\n    return vec3(h * 360.0, l, s);", "return vec3(h / 6.0, l, s);",
     "rgb_to_hls", "off: H by up to"),
    # the hue in turns, written independently: on hues of up to 1080 degrees read as turns the
    # student's own float32 rounding leaves 0.8% of the points past the tolerance of the mutant's
    ("colorsys_style", "float h = hls.x / 360.0;", "float h = hls.x;", "hls_to_rgb",
     "the values at the inputs with S = 0 (greys) are right"),
    # swapped channel orders
    ("chroma_style", "return 1.0 - rgb;", "return 1.0 - rgb.bgr;", "rgb_to_cmy",
     "off: C by up to 1, Y by up to 1; M is right; the values at the greys (R = G = B) are right"),
    ("colorsys_style", "return vec3(_v(m1, m2, h + 1.0 / 3.0), _v(m1, m2, h), _v(m1, m2, h - 1.0 / 3.0));",
     "return vec3(_v(m1, m2, h - 1.0 / 3.0), _v(m1, m2, h), _v(m1, m2, h + 1.0 / 3.0));", "hls_to_rgb",
     "off: R by up to 1, B by up to 1; G is right"),
    ("chroma_style", "dot(vec3(0.2126, 0.7152, 0.0722), rgb)", "dot(vec3(0.7152, 0.2126, 0.0722), rgb)",
     "linear_rgb_to_xyz", "off: Y by up to"),
    ("chroma_style", "return vec3(XYZ.xy / s, XYZ.y);", "return vec3(XYZ.xy / s, XYZ.z);", "xyz_to_xyY",
     "x and y are right"),
    # a sextant boundary moved
    ("colorsys_style", "if (hue < 0.5) return m2;", "if (hue < 0.4) return m2;", "hls_to_rgb", "off: R by up to 0.5"),
    # power curves with a wrong constant
    ("chroma_style", "o[i] = pow((c[i] + 0.055) / 1.055, 2.4);", "o[i] = pow((c[i] + 0.055) / 1.055, 2.2);",
     "srgb_to_linear", "all the wrong values are at the inputs with a channel above 0.04045 (the power segment)"),
    ("chroma_style", "o[i] = 1.055 * pow(c[i], 1.0 / 2.4) - 0.055;", "o[i] = 1.055 * pow(c[i], 1.0 / 2.2) - 0.055;",
     "linear_to_srgb", "all the wrong values are at the inputs with a channel above 0.0031308 (the power segment)"),
    ("colorsys_style", "if (v <= 0.04045) return v / 12.92;\n    return exp2(2.4 * log2((v + 0.055) / 1.055));",
     "return pow(v / 1.055, 2.4);", "srgb_to_linear", "off: R by up to"),
    ("chroma_style", "if (c[i] > 0.04045) o[i] = pow((c[i] + 0.055) / 1.055, 2.4);\n        else o[i] = c[i] / 12.92;",
     "o[i] = pow(c[i], 2.3);", "srgb_to_linear", "off: R by up to"),
    # a 2.2 power above the knee, the linear segment kept: not the catalogue's pure 2.2 gamma
    ("chroma_style", "o[i] = pow((c[i] + 0.055) / 1.055, 2.4);", "o[i] = pow(c[i], 2.2);", "srgb_to_linear",
     "all the wrong values are at the inputs with a channel above 0.04045 (the power segment)"),
    ("colorsys_style", "return 1.055 * exp2(log2(v) / 2.4) - 0.055;", "return pow(v, 1.0 / 2.2);", "linear_to_srgb",
     "all the wrong values are at the inputs with a channel above 0.0031308 (the power segment)"),
    # weights near, but not, the catalogue's Rec. 709 ones; the lecture's rounded; swapped
    ("colorsys_style", "return 0.299 * rgb.r + 0.587 * rgb.g + 0.114 * rgb.b;",
     "return 0.2 * rgb.r + 0.7 * rgb.g + 0.1 * rgb.b;", "luminance", "the values at the greys (R = G = B) are right"),
    ("colorsys_style", "return 0.299 * rgb.r + 0.587 * rgb.g + 0.114 * rgb.b;",
     "return 0.21 * rgb.r + 0.72 * rgb.g + 0.07 * rgb.b;", "luminance", "grid points"),
    ("colorsys_style", "return 0.299 * rgb.r + 0.587 * rgb.g + 0.114 * rgb.b;",
     "return 0.3 * rgb.r + 0.59 * rgb.g + 0.11 * rgb.b;", "luminance", "grid points"),
    ("colorsys_style", "return 0.299 * rgb.r + 0.587 * rgb.g + 0.114 * rgb.b;",
     "return 0.114 * rgb.r + 0.587 * rgb.g + 0.299 * rgb.b;", "luminance", "grid points"),
    # K from the largest ink instead of the smallest
    ("chroma_style", "float k = 1.0 - max(rgb.r, max(rgb.g, rgb.b));", "float k = 1.0 - min(rgb.r, min(rgb.g, rgb.b));",
     "rgb_to_cmyk", "the values at the greys (R = G = B) are right"),
]


@pytest.mark.parametrize("variant, find, replace, function, says", UNEXPLAINED,
                         ids=[f"{m[3]}:{i}" for i, m in enumerate(UNEXPLAINED)])
def test_a_mistake_no_mutant_explains_is_named_as_nothing(ctx, colour_lab, submit, checks_for,
                                                          variant, find, replace, function, says):
    text = (VARIANTS / f"{variant}.glsl").read_text()
    assert text.count(find) == 1
    [r], verdicts = grade_colour_checks(ctx, GradingRequest.of(colour_lab, repair_budget=0.0),
                                        submit(text.replace(find, replace)), checks_for([function]))
    assert verdicts == [] and not r.passed
    assert r.diagnoses == (), (r.message, r.diagnoses)
    assert r.message.startswith(f"{function}(") and " instead of " in r.message
    assert "grid points" in r.message and "are off by more than" in r.message and says in r.message, r.message


def test_a_constant_output_is_said_and_names_nothing(ctx, colour_lab, submit):
    """The starter's placeholders return one value for every input: a finding, never a mistake."""
    starter = (Path(colour_lab.root) / "starter" / "colour.glsl").read_text()
    results, verdicts = grade_colour_checks(ctx, GradingRequest.of(colour_lab, repair_budget=0.0), submit(starter),
                                            colour_lab.checks)
    assert verdicts == []
    by_function = {c.function: r for c, r in zip(colour_lab.checks, results)}
    for function, r in by_function.items():
        assert not r.passed and r.diagnoses == (), function
    luma = by_function["luminance"]
    assert [f.kind for f in luma.findings] == ["constant"]
    assert luma.findings[0].message == ("luminance returns 0 for every one of the 40199 grid points, "
                                        "while the expected values vary.")
    # The sRGB placeholders return their input: not constant, and no catalogue mistake is the identity.
    assert by_function["srgb_to_linear"].findings == ()
    assert "the values at 0 and 1 are right" in by_function["srgb_to_linear"].message
    assert "; srgb_to_linear returns its input unchanged; " in by_function["srgb_to_linear"].message


def test_what_the_student_reads_for_a_named_and_an_unnamed_mistake(ctx, colour_lab, submit, checks_for):
    text = (VARIANTS / "chroma_style.glsl").read_text()
    named = text.replace("dot(vec3(0.114, 0.587, 0.299), rgb.bgr)", "dot(vec3(0.2126, 0.7152, 0.0722), rgb)")
    [r], _ = grade_colour_checks(ctx, GradingRequest.of(colour_lab, repair_budget=0.0), submit(named),
                                 checks_for(["luminance"]))
    [d] = r.diagnoses
    assert d.confidence == "exact" and "(looks exactly like: luminance-rec709)" in diagnosis_line(d)
    wrong_sector = text.replace("H = (b - r) / C + 2.0;", "H = (r - b) / C + 2.0;")
    [r], _ = grade_colour_checks(ctx, GradingRequest.of(colour_lab, repair_budget=0.0), submit(wrong_sector),
                                 checks_for(["rgb_to_hls"]))
    assert r.diagnoses == () and r.message == (
        "rgb_to_hls(1, 1, 0) gives (180, 0.5, 1) instead of (60, 0.5, 1); 12781 of the 40199 grid points (31.8%) "
        "are off by more than 0.0001; off: H by up to 120 degrees; L and S are right; all the wrong values are at "
        "the colours whose hue lies between yellow and cyan (60-180 degrees): 12781 of its 13848 grid points.")



def test_the_reports_say_the_name_only_where_it_explains(ctx, colour_lab, submit, checks_for):
    """Console and HTML, as the student reads them: the named mistake with its confidence, the
    unnamed one with where it is wrong, the placeholder as what it is, and no other mistake id."""
    import html
    import re

    from rich.console import Console

    from grader.colour.diagnosis import load_catalogue
    from grader.model.result import SubmissionResult
    from grader.report.console import print_result
    from grader.report.html import render_html

    text = (VARIANTS / "chroma_style.glsl").read_text()
    text = text.replace("dot(vec3(0.114, 0.587, 0.299), rgb.bgr)", "dot(vec3(0.2126, 0.7152, 0.0722), rgb)")
    text = text.replace("H = (b - r) / C + 2.0;", "H = (r - b) / C + 2.0;")
    text = text.replace("return 1.0 - rgb;", "return vec3(0.0);")
    checks = checks_for(["luminance", "rgb_to_hls", "rgb_to_cmy"])
    results, _ = grade_colour_checks(ctx, GradingRequest.of(colour_lab, repair_budget=0.0), submit(text), checks)
    result = SubmissionResult(lab=colour_lab.id, max_score=sum(c.points for c in checks), checks=results)
    console = Console(record=True, width=200, color_system=None)
    print_result(result, console)
    page = html.unescape(re.sub(r"<[^>]+>", " ", re.sub(r"<style.*?</style>", "", render_html(result), flags=re.S)))
    table = re.sub(r"[\u2500-\u257f]", " ", console.export_text())  # the table's box drawing
    for shown in (table, page):
        shown = " ".join(shown.split())
        assert "(looks exactly like: luminance-rec709)" in shown
        assert "all the wrong values are at the colours whose hue lies between yellow and cyan" in shown
        assert "rgb_to_cmy returns (0, 0, 0) for every one of the 40199 grid points" in shown
        named = [m for m in load_catalogue() if m in shown]
        assert named == ["luminance-rec709"], named
