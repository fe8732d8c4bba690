"""Grading's sentences as message ids plus parameters (grader/model/message.py): the English
text is what it always was, the JSON codec carries the message beside it, and a report in
Czech says it in Czech with the language's digits, code and identifiers as written."""
from __future__ import annotations

import math

import pytest

from grader.compare.metrics import Comparison
from grader.grading.wording import check_message, difference_sentence, term_name
from grader.model.findings import Finding
from grader.model.lab import Tolerance
from grader.model.message import Message, joined, literal, render, say, sayn, split
from grader.model.result import CheckResult, Diagnosis, Repair, SubmissionResult, Verdict
from grader.report import i18n


def test_the_english_is_the_template_filled_in():
    m = say("{what!u} differs by {err:.1f}/255 on {pixels}", what=say("the diffuse term"), err=12.34,
            pixels=sayn("{n:,} pixel", "{n:,} pixels", 1234))
    assert m.english == "The diffuse term differs by 12.3/255 on 1,234 pixels"
    assert sayn("{n:,} pixel", "{n:,} pixels", 1).english == "1 pixel"
    assert joined([say("a"), "b `x;`"], " and no ").english == "a and no b `x;`"
    assert literal("vec4(1.0) {not a field}").english == "vec4(1.0) {not a field}"


def test_a_result_keeps_its_english_and_its_message_through_the_codec():
    text = say("Your shader writes NaN or Inf on {pixels} pixels of scene {scene}.", pixels=12, scene="glow")
    finding = Finding("nan-output", text, {"pixels": 12})
    check = CheckResult("a", "a", False, 1.0, say("{x:.2f} and {y}", x=math.inf, y=say("the rim")),
                        findings=(finding,), diagnoses=(Diagnosis("m", literal("A {b} c")),),
                        repairs=(Repair("f.frag", 3, 1, "x", None, say("removing one factor of this line"), ("a",)),))
    result = SubmissionResult("lab", 1.0, checks=(check,), errors=(Verdict("timeout", say("took {s:g} s", s=2.5)),),
                              skipped=(say("{n} hidden check(s) are graded by the teacher only", n=2), "as it is"))
    assert finding.message == text.english and check.repairs[0].change == "removing one factor of this line"
    d = result.to_dict()
    assert d["checks"][0]["message"] == "inf and the rim"  # the English for old readers
    assert d["checks"][0]["text"]["id"] == "{x:.2f} and {y}"
    assert d["skipped"] == ["2 hidden check(s) are graded by the teacher only", "as it is"]
    assert SubmissionResult.from_json(result.to_json()) == result


def test_a_sentence_remade_in_english_loses_a_message_that_no_longer_says_it():
    check = CheckResult("a", "a", False, 1.0, say("old {x}", x=1))
    from dataclasses import replace
    assert replace(check, message="something else").text is None
    assert split("old 1", say("old {x}", x=1))[1] is not None


@pytest.fixture
def czech():
    with i18n.speaking("cs") as lang:
        yield lang


def test_grading_sentences_are_said_in_czech_with_a_decimal_comma(czech):
    tol = Tolerance()
    cmp = Comparison(False, "lighting", {"bad_pixels": 1234, "compared_pixels": 20000, "bad_fraction": 0.0617,
                                         "max_error": 0.35, "mean_error": 0.02})
    how = say("yours is {how}, {place}", how=say("brighter {channels}", channels=say("in red, green and blue alike")),
              place=say("mostly on {region} ({share:.0%} of them)", region=say("the highlight"), share=0.72))
    sentence = difference_sentence(cmp, term_name("specular"), tol, None, how)
    assert sentence.english == ("The specular term differs from the reference on 1,234 pixels of 20,000 compared "
                                "(6.2%), by up to 89/255; yours is brighter in red, green and blue alike, mostly on "
                                "the highlight (72% of them).")
    said = i18n.said(sentence)
    assert said == ("Spekulární složka se od reference liší v 1\xa0234 pixelů z 20\xa0000 porovnávaných (6,2 %), "
                    "nejvýše o 89/255; váš obrázek je světlejší stejně v červené, zelené i modré, převážně na "
                    "odlesku (72% z nich).")


def test_code_and_identifiers_stay_as_written_in_czech(czech):
    finding = Finding("unwritten-output", say(
        "{file} never writes its output `{name}` (it is declared, never assigned; a line commented out?), so every "
        "pixel's colour is undefined (black, garbage or NaN): assign `{name}` at the end of main().",
        file="phong.frag", name="fragColor_1.5"))
    said = i18n.said_of(finding)
    assert "phong.frag" in said and "`fragColor_1.5`" in said and "main()" in said and "nikdy nezapíše" in said
    check = CheckResult("a", "a", True, 1.0, check_message(
        Comparison(True, "pass", {"max_error": 0.5 / 255}), _spec(), []))
    assert i18n.said_of(check) == "Difuzní složka odpovídá referenci (největší chyba 0,5/255)."
    assert check.message == "The diffuse term matches the reference (largest error 0.5/255)."


def test_a_sentence_without_a_message_is_said_as_stored(czech):
    assert i18n.said("the driver's own words", None) == "the driver's own words"
    assert i18n.said_of(Verdict("compile-error", "0:12(3): error: syntax error")) == "0:12(3): error: syntax error"


def test_english_reports_use_the_stored_text_itself():
    m = say("{x:.1f}", x=2.5)
    assert i18n.said("2.5", m) == "2.5" and render(m) == "2.5"
    assert isinstance(m, Message)


def _spec():
    from grader.model.lab import LightingCheck

    return LightingCheck(id="d", title="d", points=1.0, program="phong", scene="s", term="diffuse")


def test_a_result_with_messages_matches_the_documented_schema():
    import jsonschema

    from report.test_report_json import doc_schema

    finding = Finding("few-pixels", say("{n} on {place}", n=3, place=say("the rim")), {"pixels": []})
    check = CheckResult("a", "a", False, 1.0, joined([say("{x:.2f}", x=math.inf), "verbatim"]), findings=(finding,),
                        diagnoses=(Diagnosis("m", literal("A c")),),
                        repairs=(Repair("f.frag", 3, 1, "x", None, say("removing one factor of this line"), ("a",)),))
    result = SubmissionResult("lab", 1.0, checks=(check,), errors=(Verdict("timeout", say("took {s:g} s", s=2.5)),),
                              skipped=(say("{n} hidden check(s) are graded by the teacher only", n=2), "as it is"))
    jsonschema.validate(result.to_dict(), doc_schema())


def test_a_fitted_fall_off_is_the_same_maths_in_english_and_has_czech_digits():
    import itertools

    from grader.diagnose.fitting import attenuation_formula, attenuation_text

    values = (0.0, 1.0, 0.15, -1.03e-07, 2.5, -1.0, 12345.6)
    assert all(attenuation_formula(*v).english == attenuation_text(*v) for v in itertools.product(values, repeat=3))
    with i18n.speaking("cs"):
        assert i18n.said(attenuation_formula(1.0, 0.15, -1.03e-07)) == "1 / (1 + 0,15 d - 1,03e-07 d²)"


def test_a_file_that_is_not_utf8_is_refused_and_noted_in_the_students_language():
    from grader.io.shaders import decode_shader_noted
    from grader.model.errors import SubmissionFileError

    with pytest.raises(SubmissionFileError) as refused:
        decode_shader_noted("float svetlo = 1.0; float \u017elut\u00e1 = 0.5;\n".encode("cp1250"), "phong.frag")
    assert str(refused.value).startswith("phong.frag is not UTF-8: byte 0x9E on line 1 (outside a comment")
    assert refused.value.text.english == str(refused.value)
    _, note = decode_shader_noted("// sv\u011btlo a st\u00edn\nvoid main() {}\n".encode("cp1250"), "phong.frag")
    with i18n.speaking("cs"):
        assert i18n.said(refused.value.text).startswith("phong.frag není v UTF-8: bajt 0x9E na řádku 1 (mimo komentář")
        assert i18n.said(note).startswith("phong.frag: komentář na řádku 1 není v UTF-8")


def test_a_crashed_grading_process_is_said_in_the_students_language():
    import signal

    from grader.isolation.sandbox import _crash_message

    said = _crash_message(-signal.SIGSEGV)
    assert said.english == "the grading process died (SIGSEGV: the shader crashed the driver or ran out of memory?)"
    with i18n.speaking("cs"):
        assert i18n.said(said) == "hodnoticí proces spadl (SIGSEGV: shader shodil ovladač, nebo došla paměť?)"
