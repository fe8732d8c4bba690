"""The teacher's view of a class: real names, causes several students share, similar submissions."""
from __future__ import annotations

import re
import unicodedata

import pytest

from grader.classroom.unpack import display_name, student_id
from grader.diagnose.submission import write_reference_submission
from grader.io.labs import find_lab
from grader.report.class_report import render_class_report, shared_causes


@pytest.mark.parametrize("name, shown", [
    ("José García.zip", "José García"),
    ("Ana Nováková_1234_assignsubmission_file_", "Ana Nováková"),  # a Moodle export folder
    ("ana_novakova", "ana novakova"),
    (unicodedata.normalize("NFD", "Jiří Černý"), "Jiří Černý"),  # decomposed, as macOS names files
    ("Eve\x1b[31m\x07.zip", "Eve [31m"),  # what does not print is not passed on
    ("s12345.zip", "s12345"),
])
def test_display_names(name, shown):
    assert display_name(name) == shown
    assert unicodedata.is_normalized("NFC", display_name(name))


@pytest.fixture(scope="module")
def small_class(grading, tmp_path_factory):
    """Six students graded for real: three share a Phong highlight, two an unclamped diffuse term."""
    lab = find_lab("lighting-terms")
    root = tmp_path_factory.mktemp("class")
    plan = {"José García.zip": "specular-phong-reflect", "Ana Nováková.zip": "specular-phong-reflect",
            "bob": "specular-phong-reflect", "Čeněk Dvořák.zip": "diffuse-not-clamped",
            "dana": "diffuse-not-clamped", "erik": None}
    rows, names = [], {}
    for name, mutant in plan.items():
        sid = student_id(name)
        folder = write_reference_submission(lab, root / sid, mutant)
        rows.append((sid, grading.grade(lab, folder, seed=0)))
        names[sid] = display_name(name)
    return rows, names


def test_shared_mistakes_are_grouped_by_cause_with_who_and_where(small_class):
    rows, names = small_class
    groups = shared_causes(rows)
    assert [(g.key, len(g.students)) for g in groups] == [("specular-phong-reflect", 3), ("diffuse-not-clamped", 2)]
    phong = groups[0]
    assert set(phong.students) == {student_id("José García.zip"), student_id("Ana Nováková.zip"), "bob"}
    assert "reflect" in phong.words and dict(phong.checks)["specular"] == 3
    page = render_class_report(rows, names=names)
    section = page[page.index('<section id="shared-causes">'):]
    section = section[:section.index("</section>")]
    assert re.search(r"<b>3 students</b>: The highlight uses Phong", section)
    assert re.search(r"<b>2 students</b>: dot\(n, l\) is used without max", section)
    assert "José García</a>" in section and "Ana Nováková</a>" in section and "Čeněk Dvořák</a>" in section
    assert "erik" not in section  # who passed shares no mistake


def test_the_class_report_names_students_by_name_and_keeps_the_id(small_class):
    rows, names = small_class
    page = render_class_report(rows, names=names)
    jose = student_id("José García.zip")
    assert f'<a href="feedback/{jose}.html">José García</a> <span class="id">{jose}</span>' in page
    table = page[page.index("<h2>Students</h2>"):]
    order = [m for m in re.findall(r'\.html">([^<]+)</a>', table)]
    # a class list: by name, accents and case aside
    assert order == ["Ana Nováková", "bob", "Čeněk Dvořák", "dana", "erik", "José García"]
    assert '<a href="feedback/bob.html">bob</a></td>' in page  # a plain id is its own name: not said twice
