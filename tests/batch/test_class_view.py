"""The teacher's view of a class: real names, causes several students share, similar submissions."""
from __future__ import annotations

import re
import unicodedata

import pytest

from grader.classroom.unpack import display_name, student_id
from grader.diagnose.submission import write_reference_submission
from grader.io.labs import find_lab
from grader.report.class_report import render_class_report, shared_causes
from grader.model.request import GradingRequest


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
        rows.append((sid, grading.grade(GradingRequest.of(lab, seed=0), folder)))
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


def test_ties_between_a_causes_checks_are_in_the_labs_order_in_every_run(small_class):
    """Checks failed by as many students with one cause are listed in the results' order (a set's
    order had changed from one process to the next, and the report with it)."""
    rows, _ = small_class
    for group in shared_causes(rows):
        order = [c.id for c in rows[0][1].checks]
        counts = [n for _, n in group.checks]
        assert counts == sorted(counts, reverse=True)
        for (a, n), (b, m) in zip(group.checks, group.checks[1:]):
            assert n > m or order.index(a) < order.index(b)


def test_plots_drawn_in_forked_copies_make_the_same_page(small_class, tmp_path):
    """The batch draws each plot in a forked copy of its own (isolation/forked.py) and gives the
    page their pictures: the page is the one drawn here, byte for byte.  The copies are forked
    from a fresh interpreter, as a batch's coordinator is by then: one Python thread."""
    import json
    import subprocess
    import sys
    from pathlib import Path

    from grader.model.result import SubmissionResult

    rows, names = small_class
    given = tmp_path / "rows.json"  # through the results' own codec, as the store keeps them
    given.write_text(json.dumps({"rows": [(s, r.to_json(images=True)) for s, r in rows], "names": names}))
    rows = [(s, SubmissionResult.from_dict(json.loads(text))) for s, text in json.loads(given.read_text())["rows"]]
    root = Path(__file__).resolve().parents[2]
    script = (f"import json, os, sys; sys.path.insert(0, {str(root)!r})\n"
              "from grader.isolation.forked import Beside, can_fork\n"
              "from grader.model.result import SubmissionResult\n"
              "from grader.report.class_report import class_plots\n"
              f"given = json.loads(open({str(given)!r}).read())\n"
              "rows = [(s, SubmissionResult.from_dict(json.loads(t))) for s, t in given['rows']]\n"
              "names = given['names']\n"
              "assert can_fork()\n"
              "drawing = [(t, Beside(lambda d=d: (os.getpid(), d()))) for t, d, _ in class_plots(rows, names=names)]\n"
              "print(json.dumps({'parent': os.getpid(), 'drawn': {t: b.wait() for t, b in drawing}}))\n")
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    out = json.loads(done.stdout.splitlines()[-1])
    pids = {pid for pid, _ in out["drawn"].values()}
    assert len(pids) == 4 and out["parent"] not in pids  # four copies, one plot each
    drawn = {title: uri for title, (_, uri) in out["drawn"].items()}
    assert render_class_report(rows, names=names, drawn=drawn) == render_class_report(rows, names=names)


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


# -- similar submissions ---------------------------------------------------------------

def _lab_inputs():
    from grader.classroom.similarity import fixed_names, lab_files_of
    from grader.io.shaders import reference_texts

    lab = find_lab("lighting-terms")
    starter = lab_files_of(lab.root / "starter", lab.files)
    return lab, starter, fixed_names([t for _, t in starter] + list(reference_texts().values()))


def test_normalised_glsl_sets_aside_comments_layout_names_and_literal_spelling():
    from grader.classroom.similarity import normalise

    _, _, fixed = _lab_inputs()
    one = "float nDotL = max(dot(n, l), 0.0); // Lambert\nfragColour = vec4(nDotL * 2.5f);\n"
    two = "/* the diffuse factor */ float  lambert=max(dot(N,L),0.);\n\n  outC = vec4( lambert*2.50 );"
    other = "float nDotL = max(dot(n, l), 1.0);\nfragColour = vec4(nDotL * 2.5);\n"  # another number
    builtin = "float nDotL = min(dot(n, l), 0.0);\nfragColour = vec4(nDotL * 2.5);\n"  # another built-in
    alphabet: dict[str, str] = {}
    text = [normalise([("a.frag", t)], fixed, alphabet).text for t in (one, two, other, builtin)]
    assert text[0] == text[1]
    assert text[2] != text[0] and text[3] != text[0]
    doc = normalise([("a.frag", one)], fixed, alphabet)
    assert [one[a:b] for _, a, b in doc.spans[:4]] == ["float", "nDotL", "=", "max"]  # back to the source


def test_a_class_of_33_lists_the_planted_near_copies_and_no_independent_pair():
    """30 solutions written independently (similar_class.py) and near-copies of three of them:
    renamed, helpers reordered, comments rewritten, layout changed."""
    from grader.classroom.similarity import similar_pairs

    from .similar_class import independent_files, near_copy

    lab, starter, fixed = _lab_inputs()
    subs = {f"s{i:02d}": independent_files(i) for i in range(30)}
    planted = {}
    for j, source in enumerate(["s03", "s11", "s20"]):
        planted[f"copy{j}"] = source
        subs[f"copy{j}"] = near_copy(subs[source], 100 + j)
    pairs = similar_pairs({s: [(n, f[n]) for n in lab.files] for s, f in subs.items()}, starter, fixed)
    found = {frozenset((p.a.student, p.b.student)) for p in pairs}
    assert found == {frozenset(pair) for pair in planted.items()}, [(p.a.student, p.b.student, p.a.shared, p.b.shared)
                                                                     for p in pairs]
    for p in pairs:
        assert min(p.a.shared, p.b.shared) >= 0.8
        for side in (p.a, p.b):  # the shared regions are text of that student's own files
            texts = dict(side.files)
            assert side.regions and all(0 <= r.start < r.end <= len(texts[r.file]) for r in side.regions)
            frag = [r for r in side.regions if r.file == "phong.frag"]
            # much of main() is marked, not all: what many of the class write too is left out
            assert len(texts["phong.frag"]) / 4 < sum(r.end - r.start for r in frag) < len(texts["phong.frag"])


def test_the_starter_is_nobodys_own_code():
    from grader.classroom.similarity import similar_pairs

    lab, starter, fixed = _lab_inputs()
    untouched = dict(starter)
    lightly = {n: t + "\n// done?\n" for n, t in untouched.items()}
    assert similar_pairs({"ann": list(untouched.items()), "ben": list(lightly.items())}, starter, fixed) == []
    # without the starter left out, the same two are one code
    assert len(similar_pairs({"ann": list(untouched.items()), "ben": list(lightly.items())}, (), fixed)) == 1


def _graded_into(store, grading, lab, work, files: dict, named: bool = False) -> None:
    """Each student's files written to ``work/<student>`` (the batch's safe copies), graded and stored."""
    for student, texts in files.items():
        folder = work / student
        folder.mkdir(parents=True)
        for name, text in texts.items():
            (folder / name).write_text(text)
        store.record(student=student, lab=lab.id, files_sha256=student, include_hidden=False,
                     result=grading.grade(GradingRequest.of(lab, seed=0), folder),
                     started_at="2026-01-01T00:00:00+00:00",
                     **({"name": f"{student.capitalize()} Novák.zip"} if named else {}))


def test_the_class_report_shows_similar_pairs_side_by_side_and_grades_stay(grading, tmp_path):
    """Through the export: the store's results, the students' safe copies under work/."""
    import csv

    from grader.classroom.batch import export_batch
    from grader.classroom.store import Store

    from .similar_class import independent_files, near_copy

    lab = find_lab("lighting-terms")
    files = {"ann": independent_files(3), "ben": independent_files(4), "cid": independent_files(5)}
    files["dan"] = near_copy(files["ann"], 7)
    with Store(tmp_path / "results.sqlite") as store:
        _graded_into(store, grading, lab, tmp_path / "work", files, named=True)
        export_batch(tmp_path, lab.id, store=store, lab=lab)
    page = (tmp_path / "class-report.html").read_text()
    section = page[page.index('<section id="similar">'):]
    section = section[:section.index("</section>")]
    assert section.count("<details>") == 1
    assert re.search(r"<summary>Ann Novák and Dan Novák: \d+% and \d+% of their distinctive code shared</summary>", section), section[:600]
    assert section.count('<div class="side">') == 2 and "<mark>" in section
    assert "copied" not in page.lower() and "plagiar" not in page.lower()
    with (tmp_path / "grades.csv").open(encoding="utf-8") as f:
        header = next(csv.reader(f))
    assert header == ["student", "submission", "score", "max_score", *[c.id for c in lab.checks]]  # nothing added
    assert '<html lang="en">' in (tmp_path / "feedback" / "ann.html").read_text()
    # a lab whose students read Czech: their feedback pages are Czech, the teacher's class report is not
    from dataclasses import replace

    with Store(tmp_path / "results.sqlite") as store:
        export_batch(tmp_path, lab.id, store=store, lab=replace(lab, feedback_language="cs"))
    ann = (tmp_path / "feedback" / "ann.html").read_text()
    assert '<html lang="cs">' in ann and "Kontroly" in ann and "Ann Novák" in ann
    assert '<html lang="en">' in (tmp_path / "class-report.html").read_text()


def test_similar_pairs_found_before_the_export_are_used_only_for_the_students_it_lists(grading, tmp_path):
    """A batch finds the pairs while its workers grade (classroom/batch.py) and hands them to the
    export with the students they were found for; any other students, or another order, and the
    export finds them again from the safe copies."""
    from grader.classroom.batch import export_batch
    from grader.classroom.similarity import class_similarity
    from grader.classroom.store import Store

    from .similar_class import independent_files, near_copy

    lab = find_lab("lighting-terms")
    files = {"ann": independent_files(3), "ben": independent_files(4), "dan": near_copy(independent_files(3), 7)}
    with Store(tmp_path / "results.sqlite") as store:
        _graded_into(store, grading, lab, tmp_path / "work", files)

        def similar_section(**kw) -> str:
            export_batch(tmp_path, lab.id, store=store, lab=lab, feedback=False, **kw)
            page = (tmp_path / "class-report.html").read_text()
            return page[page.index('<section id="similar">'):].split("</section>")[0]

        found_after = similar_section()
        assert found_after.count("<details>") == 1  # ann and dan
        students = ("ann", "ben", "dan")
        early = class_similarity(tmp_path / "work", list(students), lab)
        assert similar_section(similar=(students, early)) == found_after
        # pairs given for these very students are what the report shows (here: none) ...
        assert "<details>" not in similar_section(similar=(students, []))
        # ... and for other students, or in another order, they are found again
        assert similar_section(similar=(("ann", "ben"), [])) == found_after
        assert similar_section(similar=(("dan", "ben", "ann"), [])) == found_after
