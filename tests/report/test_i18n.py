"""The reports' words and grading's sentences in the students' language: every marked word and
every message grading writes translated in every catalogue, the language chosen by --lang, the
lab, the locale, English the fallback, and numbers in the language's digits."""
from __future__ import annotations

import ast
import re
import subprocess
import sys
from pathlib import Path

import pytest
from babel.messages.extract import extract_from_dir
from babel.messages.frontend import parse_mapping_cfg
from babel.messages.pofile import read_po

from grader.report import i18n, wording
from grader.report.csv_report import grade_row
from grader.model.request import GradingRequest

ROOT = Path(__file__).resolve().parents[2]
# What babel.cfg and scripts/extract_messages.sh extract: the reports' words (``_``, ``N_``,
# ``ngettext``), grading's messages (model/message.py's ``say``, ``sayn``, a separator with a word
# marked ``N_``, a repair operator's kind of change) and the mistake catalogues' sentences.
KEYWORDS = {"_": None, "N_": None, "ngettext": (1, 2), "say": None, "sayn": (1, 2), "operator": (2,)}


def _marked() -> set:
    with (ROOT / "babel.cfg").open() as f:
        method_map, options_map = parse_mapping_cfg(f)
    found = set()
    for _, _, message, _, _ in extract_from_dir(ROOT, method_map, options_map, keywords=KEYWORDS):
        found.add(message if isinstance(message, str) else tuple(message))
    found.discard("")
    return found


def test_grading_and_the_catalogues_are_extracted():
    """The completeness test below sees grading's sentences and the catalogue's, not only the reports'."""
    marked = _marked()
    assert "{what!u} matches the reference (largest error {err:.1f}/255)." in marked  # grading/wording.py
    assert "Nothing was drawn: every pixel is background." in marked  # grading/lighting.py
    assert "Light {i} falls off like {formula} in your picture." in marked  # diagnose/families.py
    assert "removing one factor of this line" in marked  # a repair operator's kind of change
    # a message inside a list of parts (joined) is found as well as one on its own
    assert "So the colours this check compares are undefined (drivers draw different things there), and {what} " \
           "is not judged until that is fixed." in marked
    assert "The mistake: {mistake} ({id})" in marked and " and no " in marked
    assert any(isinstance(m, str) and m.startswith("The half vector l + v is not normalised") for m in marked)  # the catalogue
    assert any(isinstance(m, str) and m.startswith("CMY is 1 - RGB") for m in marked)  # the colour lab's catalogue


def _catalogue(code: str):
    with i18n.catalogue_path(code).open("rb") as f:
        return read_po(f, locale=code)


@pytest.mark.parametrize("code", [c for c in i18n.available() if c != i18n.DEFAULT])
def test_every_marked_word_has_a_translation(code):
    catalogue = _catalogue(code)
    untranslated = []
    for message in _marked():
        entry = catalogue.get(message if isinstance(message, str) else message[0])
        strings = () if entry is None else (entry.string if isinstance(entry.string, tuple) else (entry.string,))
        if entry is None or entry.fuzzy or not strings or not all(strings):
            untranslated.append(message)
        elif isinstance(message, tuple) and len(strings) != catalogue.num_plurals:
            untranslated.append(message)
    assert not untranslated, f"{i18n.catalogue_path(code)}: no {code} translation of {sorted(map(str, untranslated))}"
    # every brace field of the English is in the translation (a missing one would raise at print time)
    for entry in catalogue:
        if entry.id and entry.string:
            ids = entry.id if isinstance(entry.id, tuple) else (entry.id,)
            for text in entry.string if isinstance(entry.string, tuple) else (entry.string,):
                assert set(_fields(ids[-1])) == set(_fields(text)), (entry.id, text)


def _fields(text: str) -> list[str]:
    import string

    return [f for _, f, _, _ in string.Formatter().parse(text) if f]


def test_the_template_is_what_babel_extracts():
    with (ROOT / "grader" / "locale" / "glgrade.pot").open("rb") as f:
        template = {m.id for m in read_po(f) if m.id}
    assert template == {m if isinstance(m, str) else m for m in _marked()}, \
        "grader/locale/glgrade.pot is out of date: run the pybabel extract of babel.cfg"


def test_the_language_is_the_options_then_the_labs_then_the_locales():
    assert i18n.resolve("cs", "en", {"LANG": "en_US.UTF-8"}) == "cs"
    assert i18n.resolve(None, "cs", {"LANG": "en_US.UTF-8"}) == "cs"
    assert i18n.resolve(None, None, {"LANG": "cs_CZ.UTF-8"}) == "cs"
    assert i18n.resolve(None, None, {"LANGUAGE": "de:cs", "LANG": "en_US"}) == "cs"  # gettext's list
    assert i18n.resolve(None, None, {"LC_ALL": "C", "LANG": "cs_CZ"}) == "en"  # the first set decides
    assert i18n.resolve(None, None, {}) == "en"
    assert i18n.resolve(None, "de", {"LANG": "cs_CZ"}) == "en"  # no catalogue: English, the fallback


def test_numbers_follow_the_language_and_stored_numbers_never_do():
    from grader.model.result import CheckResult, SubmissionResult

    assert wording.number(2.5) == "2.5" and wording.level(0.05) == "12.8/255"
    with i18n.speaking("cs"):
        assert wording.number(2.5) == "2,5" and wording.level(0.05) == "12,8/255"
        assert wording.points(2.5, 3) == "2,5/3" and wording.status(False) == "CHYBA"
        result = SubmissionResult(lab="x", max_score=3.0, checks=[
            CheckResult(id="a", title="a", passed=True, max_score=2.5, message="")])
        assert grade_row("ann", result, ["a"]) == ["ann", "2.5", "3", "2.5"]  # a gradebook's decimal point
    assert wording.status(False) == "FAIL"


def test_check_prints_a_czech_report_with_lang_cs_and_english_without(tmp_path):
    example = ROOT / "examples" / "submissions" / "phong-correct"
    env = {"LANG": "en_US.UTF-8", "PATH": "/usr/bin:/bin"}
    run = lambda *extra: subprocess.run([sys.executable, "-m", "grader.cli", "check", "lighting-terms", str(example),
                                         *extra], capture_output=True, text=True, cwd=ROOT, timeout=300, env=env)
    czech = run("--lang", "cs")
    assert czech.returncode == 0, czech.stderr
    assert "13/13 bodů  OK" in czech.stdout and "Kontrola" in czech.stdout and "Průměr" in czech.stdout
    assert "0,0/255" in czech.stdout and "0.0/255" not in czech.stdout
    english = run()
    assert "13/13 points  PASS" in english.stdout and "Kontrola" not in english.stdout
    refused = run("--lang", "xx")
    assert refused.returncode == 2 and "glgrade speaks en, cs" in refused.stderr


def test_a_labs_feedback_language_is_read_and_checked(tmp_path):
    from grader.io.labs import load_lab
    from grader.model.errors import LabError

    source = (ROOT / "labs" / "lighting-terms" / "lab.toml").read_text()
    folder = tmp_path / "lighting-terms"
    folder.mkdir()
    (folder / "lab.toml").write_text(source + '\n[feedback]\nlanguage = "cs"\n')
    assert load_lab(folder / "lab.toml").feedback_language == "cs"
    (folder / "lab.toml").write_text(source + '\n[feedback]\nlanguage = "Czech"\n')
    with pytest.raises(LabError, match="feedback.language"):
        load_lab(folder / "lab.toml")
    (folder / "lab.toml").write_text(source + '\n[feedback]\nlangauge = "cs"\n')
    with pytest.raises(LabError, match="did you mean"):
        load_lab(folder / "lab.toml")


def test_a_czech_html_report_in_the_browser(ctx, tmp_path):
    """The HTML report's own words and grading's sentences in Czech, numbers with a decimal comma,
    every picture decoded."""
    from test_report_browser import CHROMIUM, shown

    from grader.diagnose.submission import write_reference_submission
    from grader.grading.session import GradingSession
    from grader.io.labs import find_lab
    from grader.report.html import write_html

    if CHROMIUM is None:
        pytest.skip("needs Chromium (scripts/setup.sh installs it)")
    lab = find_lab("lighting-terms")
    folder = write_reference_submission(lab, tmp_path / "student", "half-vector-not-normalized")
    result = GradingSession(ctx).grade(GradingRequest.of(lab, artifacts=tmp_path / "pictures", images=True), folder)
    page = write_html(result, tmp_path / "report.html", lang="cs")
    assert '<html lang="cs">' in page.read_text(encoding="utf-8")
    seen = shown(page, 1280)
    assert seen["undecoded"] == []
    text = seen["text"]
    for word in ("Kontroly", "Největší chyba", "Průměrná chyba", "Chybné pixely", "Váš shader", "tepelná mapa",
                 "vypadá přesně jako", "bodů", "Doba běhu"):
        assert word.casefold() in text.casefold(), word  # table headers are shown in capitals
    # the report's figures have a decimal comma ...
    cells = re.findall(r'<td class="num">([^<]*)</td>', page.read_text(encoding="utf-8"))
    decimals = [c for c in cells if re.search(r"\d[.,]\d", c)]
    assert decimals and all("," in c and "." not in c for c in decimals), decimals
    # ... what grading wrote is Czech too (its messages, the catalogue's mistake), its code as written
    assert "Poloviční vektor l + v není normalizovaný" in text and "normalize(l + v)" in text
    assert "The half vector" not in text and "differs from the reference" not in text


def test_gradescopes_words_in_czech_and_english_by_default(some_fail):
    from grader.report.gradescope import gradescope_results

    czech = gradescope_results(some_fail, lang="cs")
    assert czech["output"].startswith("phong: 2/6 bodů, prošlo 1 z 3 kontrol.")
    assert any(t["output"].startswith("The picture differs") and "\nHodnoty: max 181,0/255" in t["output"]
               for t in czech["tests"])  # grading's sentence as written, the report's words and digits Czech
    assert czech["score"] == 2.0  # numbers stored as numbers
    english = gradescope_results(some_fail)
    assert english["output"].startswith("phong: 2/6 points, 1 of 3 checks passed.")


def test_prairielearns_words_in_czech(some_fail):
    from grader.report.prairielearn import prairielearn_results

    czech = prairielearn_results(some_fail, lang="cs")
    assert czech["message"].startswith("phong: 2/6 bodů, prošlo 1 z 3 kontrol.")
    assert czech["tests"][0]["message"] == "Prošlo." and "Hodnoty: " in czech["tests"][1]["output"]
    assert prairielearn_results(some_fail)["tests"][0]["message"] == "Passed."


def test_junit_and_githubs_words_in_czech(some_fail):
    """The CI sinks speak the report's language like the others; what is stored stays English."""
    import xml.etree.ElementTree as ET

    from grader.model.message import say
    from grader.report.github import annotations, markdown_summary
    from grader.report.junit import junit_tree

    result = some_fail.with_skipped([say("{n} hidden check(s) are graded by the teacher only", n=1)])
    with i18n.speaking("cs"):
        xml = ET.tostring(junit_tree(result).getroot(), encoding="unicode")
        summary = markdown_summary(result)
        notes = "\n".join(annotations(result))
    assert "bodů" in xml and "Hodnoty: max 181,0/255" in xml and "Nezkontrolováno:" in xml
    assert "skryté testy (počet: 1) hodnotí jen vyučující" in xml
    assert "| Kontrola | Stav |" in summary and "❌ CHYBA" in summary and "bodů" in summary
    assert "skryté testy (počet: 1)" in summary and "points" not in summary
    assert notes and "points" not in notes
    english = ET.tostring(junit_tree(result).getroot(), encoding="unicode")
    assert "Figures: max 181.0/255" in english and "1 hidden check(s) are graded by the teacher only" in english


@pytest.mark.parametrize("readme", sorted((ROOT / "labs").glob("*/README.md")) + [ROOT / "examples" / "submissions" / "README.md"],
                         ids=lambda p: p.parent.name)
def test_every_students_readme_has_a_czech_version_with_the_same_code(readme):
    """README.cs.md beside each README.md a student reads: the same GLSL blocks, check ids and
    backquoted names (a translation changes the words, never the code)."""
    czech = readme.with_name("README.cs.md")
    assert czech.is_file(), f"{czech} is missing"
    english_text, czech_text = readme.read_text(encoding="utf-8"), czech.read_text(encoding="utf-8")
    fenced = lambda t: re.findall(r"```\w*\n(.*?)```", t, re.S)  # noqa: E731
    assert [b for b in fenced(english_text) if "//" not in b] == [b for b in fenced(czech_text) if "//" not in b]
    quoted = lambda t: sorted(set(re.findall(r"`([^`\n]+)`", t)))  # noqa: E731
    # (a command line is the exception: the Czech one adds --lang cs and its own path placeholders)
    missing = [q for q in quoted(english_text) if f"`{q}`" not in czech_text and not q.startswith("glgrade ")]
    assert not missing, f"{czech}: {missing}"


def test_a_czech_sentence_that_names_the_readme_names_the_czech_one():
    from grader.model.message import sayn

    listed = sayn("Your shader reads the uniform {listed}, which is not part of the shader interface: the grader "
                  "never sets it, so it stays zero (black for a colour). Use the interface's names "
                  "(lights[i].diffuse, material.diffuse, globalAmbient, ...; see the lab's README).",
                  "Your shader reads the uniforms {listed}, which are not part of the shader interface: the grader "
                  "never sets them, so they stay zero (black for a colour). Use the interface's names "
                  "(lights[i].diffuse, material.diffuse, globalAmbient, ...; see the lab's README).", 2,
                  listed="`a` and `b`")
    with i18n.speaking("cs"):
        assert "README.cs.md" in i18n.said(listed) and "`a` and `b`" in i18n.said(listed)


def test_every_template_written_in_the_code_is_in_the_catalogue_template():
    """Babel misses a template two calls deep (``say(..., x=f(say("...")))``): every literal
    ``say``/``sayn``/``N_`` template in grader/ must still be one the extraction found, so that
    the completeness test above holds it to a translation."""
    marked = {m if isinstance(m, str) else m[0] for m in _marked()}
    missed = []
    for path in sorted((ROOT / "grader").rglob("*.py")):
        source = path.read_text(encoding="utf-8")
        for m in re.finditer(r'(?<![\w.])(say|sayn|N_)\(\s*((?:"(?:[^"\\\n]|\\.)*"\s*)+)[,)]', source):
            template = ast.literal_eval("(" + m.group(2) + ")")  # the literal, its parts joined
            if template and template not in marked:
                missed.append(f"{path.relative_to(ROOT)}:{source.count(chr(10), 0, m.start()) + 1}: {template[:60]}")
    assert not missed, missed
