"""What a kept result was graded with: a lab error is graded again once the teacher fixes the lab, never
a student's own verdict; one folder never mixes results graded through two interface profiles.

Real batches (``glgrade batch`` in real processes) on a real SQLite store, with a course's lab broken the
way a teacher breaks one (a scene whose camera looks away: a check with nothing to compare) and then mended.
"""
from __future__ import annotations

import sqlite3
from pathlib import Path

import pytest

from .classgen import LAB, faulty_files, make_class, reference_files, syntax_error_files, write_folder
from .conftest import batch_args, run_glgrade

pytestmark = pytest.mark.slow
COURSE_LAB = "matte-sphere"


def _rows(out: Path) -> list[tuple]:
    with sqlite3.connect(f"file:{out / 'results.sqlite'}?mode=ro", uri=True) as conn:
        return conn.execute("SELECT s.student, s.attempt, s.status, s.score, GROUP_CONCAT(v.id) FROM submissions s "
                            "LEFT JOIN verdicts v ON v.submission_id = s.id GROUP BY s.id "
                            "ORDER BY s.student, s.attempt").fetchall()


def _course_batch(course: Path, subs: Path, out: Path):
    return run_glgrade("--course", course, "batch", COURSE_LAB, subs, "--out", out, "--jobs", "2", "--seed", "7",
                       "--no-progress", "--no-images")


@pytest.fixture
def broken_course(tmp_path) -> Path:
    """``glgrade init``'s course, whose specular check is drawn over a scene that looks away from the sphere."""
    course = tmp_path / "course"
    proc = run_glgrade("init", course, "--lab", COURSE_LAB)
    assert proc.returncode == 0, proc.stderr
    scene = (course / "scenes" / "course-sphere.toml").read_text()
    assert scene.count("target = [0.0, 0.0, 0.0]") == 1
    (course / "scenes" / "looks-away.toml").write_text(
        scene.replace('name = "course-sphere"', 'name = "looks-away"')
             .replace("target = [0.0, 0.0, 0.0]", "target = [0.0, 0.4, 9.0]"))
    lab = course / "labs" / COURSE_LAB / "lab.toml"
    text = lab.read_text()
    assert text.count('scene = "course-sphere"\nterm = "specular"') == 1
    lab.write_text(text.replace('scene = "course-sphere"\nterm = "specular"', 'scene = "looks-away"\nterm = "specular"'))
    return course


def test_a_lab_error_is_graded_again_once_the_teacher_mends_the_lab_and_only_then(broken_course, tmp_path):
    subs, out = tmp_path / "subs", tmp_path / "out"
    write_folder(subs / "alice", reference_files())  # correct: only the lab stands between her and full marks
    write_folder(subs / "bob", faulty_files())  # a mistake of his own, and the lab's error too
    write_folder(subs / "carol", syntax_error_files())  # her own fault: nothing was drawn, the lab played no part

    first = _course_batch(broken_course, subs, out)
    assert first.returncode == 1, first.stdout + first.stderr  # the lab's fault: the teacher must act
    rows = _rows(out)
    assert [(s, a, st) for s, a, st, _, _ in rows] == [("alice", 1, "done"), ("bob", 1, "done"), ("carol", 1, "done")]
    verdicts = {s: set((v or "").split(",")) - {""} for s, _, _, _, v in rows}
    assert verdicts == {"alice": {"lab-error"}, "bob": {"lab-error"}, "carol": {"compile-error"}}
    assert "lab errors" in first.stdout

    # the lab unchanged: nobody is graded again, and the teacher is told what to do
    same = _course_batch(broken_course, subs, out)
    assert same.returncode == 1 and _rows(out) == rows
    said = " ".join(same.stdout.split())
    assert "2 result(s) are lab errors" in said and "has not changed" in said and "glgrade validate" in said
    assert "alice, bob" in said and "carol" not in said

    # the teacher mends the scene (not lab.toml): exactly the two lab-error results are graded again
    scene = broken_course / "scenes" / "looks-away.toml"
    scene.write_text(scene.read_text().replace("target = [0.0, 0.4, 9.0]", "target = [0.0, 0.0, 0.0]"))
    mended = _course_batch(broken_course, subs, out)
    assert mended.returncode == 0, mended.stdout + mended.stderr
    said = " ".join(mended.stdout.split())
    assert "changed since 2 lab-error result(s) were graded" in said and "grading them again (alice, bob)" in said
    after = _rows(out)
    assert set(rows) <= set(after), "old attempts are kept"
    by_student = {}
    for s, a, st, score, v in after:
        by_student.setdefault(s, []).append((a, st, score, v))
    assert [a for a, *_ in by_student["alice"]] == [1, 2] and [a for a, *_ in by_student["bob"]] == [1, 2]
    assert by_student["carol"] == [(1, "done", 0.0, "compile-error")], "a student's own verdict is final"
    assert by_student["alice"][1][2] == 5.0 and by_student["alice"][1][3] is None  # full marks, no verdict
    assert by_student["bob"][1][3] is None and by_student["bob"][1][2] < 5.0  # his own mistake, graded now

    # and once mended, a further run grades nobody
    again = _course_batch(broken_course, subs, out)
    assert again.returncode == 0 and _rows(out) == after and "lab error" not in " ".join(again.stdout.split())


@pytest.fixture
def two_students(tmp_path):
    subs = tmp_path / "subs"
    write_folder(subs / "alice", reference_files())
    write_folder(subs / "bob", faulty_files())
    return subs, tmp_path / "out"


def _interfaces(out: Path) -> list[tuple]:
    with sqlite3.connect(f"file:{out / 'results.sqlite'}?mode=ro", uri=True) as conn:
        return conn.execute("SELECT student, attempt, interface FROM submissions ORDER BY student, attempt").fetchall()


def test_a_resume_through_another_interface_profile_is_refused_unless_everyone_is_regraded(two_students):
    subs, out = two_students
    base = batch_args(subs, out, "--no-images")
    first = run_glgrade(*base)
    assert first.returncode == 0, first.stdout + first.stderr
    rows = _interfaces(out)
    assert [r[:2] for r in rows] == [("alice", 1), ("bob", 1)] and {r[2].split("#")[0] for r in rows} == {"glgrade"}

    # the lab's own profile named explicitly is the same profile: a plain resume
    same = run_glgrade(*base, "--interface", "glgrade")
    assert same.returncode == 0 and _interfaces(out) == rows

    refused = run_glgrade(*base, "--interface", "learnopengl", check=False)
    assert refused.returncode == 2, refused.stdout + refused.stderr
    said = " ".join(refused.stderr.split())
    assert "'glgrade'" in said and "'learnopengl'" in said and "--regrade" in said
    assert "run with --interface glgrade;" in said  # the last run named it; the lab's own would do as well
    assert _interfaces(out) == rows, "nothing was graded"
    only = run_glgrade(*base, "--interface", "learnopengl", "--only", "bob", check=False)
    assert only.returncode == 2 and _interfaces(out) == rows

    switched = run_glgrade(*base, "--interface", "learnopengl", "--regrade")
    assert switched.returncode == 0, switched.stdout + switched.stderr
    latest = {s: i for s, a, i in _interfaces(out) if a == 2}
    assert sorted(latest) == ["alice", "bob"] and {i.split("#")[0] for i in latest.values()} == {"learnopengl"}

    # now the folder is learnopengl's: the lab's own profile is the one refused, naming the flag to resume with
    back = run_glgrade(*base, check=False)
    assert back.returncode == 2 and "--interface learnopengl" in " ".join(back.stderr.split())
    also_only = run_glgrade(*base, "--regrade", "--only", "bob", check=False)
    assert also_only.returncode == 2, "--only never switches the folder's profile, --regrade or not"

    # a switching --regrade stopped part way leaves alice graded through the old profile: the resume regrades her
    old = rows[0][2]
    with sqlite3.connect(out / "results.sqlite") as conn:
        conn.execute("UPDATE submissions SET interface = ? WHERE student = 'alice' AND attempt = 2", (old,))
    resumed = run_glgrade(*base, "--interface", "learnopengl")
    assert resumed.returncode == 0, resumed.stdout + resumed.stderr
    assert "1 result(s) were graded through another interface profile than 'learnopengl': grading them again " \
           "(alice)" in " ".join(resumed.stdout.split())
    assert [(s, a) for s, a, _ in _interfaces(out)][-3:] == [("alice", 3), ("bob", 1), ("bob", 2)]


def test_a_profile_file_edited_under_the_same_name_is_another_profile(two_students, tmp_path):
    """What a profile maps is its identity: a copy of glgrade's own file is glgrade's profile, a new description
    changes nothing, room for fewer lights makes it another profile of the same name."""
    from grader.io.locations import labs_dir

    subs, out = two_students
    profile = tmp_path / "course-names.toml"
    # A name of its own: a file may take a built-in's name only as a copy of it (test below).
    text = (labs_dir() / "interfaces" / "glgrade.toml").read_text().replace('name = "glgrade"', 'name = "ours"')
    assert text.count("\nlights = 8\n") == 1 and text.count('description = """') == 1
    profile.write_text(text)
    base = batch_args(subs, out, "--no-images", "--interface", profile)
    assert run_glgrade(*base).returncode == 0 and len(_interfaces(out)) == 2
    profile.write_text(text.replace('description = """', 'description = """Our course\'s copy. ', 1))
    assert run_glgrade(*base).returncode == 0 and len(_interfaces(out)) == 2
    profile.write_text(text.replace("\nlights = 8\n", "\nlights = 4\n"))
    edited = run_glgrade(*base, check=False)
    assert edited.returncode == 2 and "edited since" in " ".join(edited.stderr.split()), edited.stderr
    assert len(_interfaces(out)) == 2


def test_the_lab_fingerprint_follows_the_labs_scenes_and_references_not_the_batch_folder(tmp_path, monkeypatch):
    import shutil

    from grader.classroom.provenance import lab_fingerprint
    from grader.io.labs import find_lab, load_lab

    course = tmp_path / "course"
    lab_dir = course / "labs" / LAB
    shutil.copytree(find_lab(LAB).root, lab_dir)
    (course / "scenes").mkdir()
    (course / "reference_shaders").mkdir()
    scene = course / "scenes" / "extra.toml"
    scene.write_text("# a course scene\n")
    monkeypatch.setenv("GLGRADE_ROOT", str(course))
    lab = load_lab(lab_dir)
    first = lab_fingerprint(lab, skip=[lab_dir / "results"])
    assert lab_fingerprint(lab, skip=[lab_dir / "results"]) == first and len(first) == 64
    (lab_dir / "results").mkdir()
    (lab_dir / "results" / "results.sqlite").write_bytes(b"grown")
    assert lab_fingerprint(lab, skip=[lab_dir / "results"]) == first, "the batch's own --out is not the lab"
    for changed in (scene, lab_dir / "lab.toml", course / "reference_shaders" / "phong.frag"):
        before = changed.read_bytes() if changed.exists() else None
        changed.write_bytes((before or b"") + b"\n# changed\n")
        assert lab_fingerprint(lab, skip=[lab_dir / "results"]) != first, changed
        if before is None:
            changed.unlink()
        else:
            changed.write_bytes(before)
        assert lab_fingerprint(lab, skip=[lab_dir / "results"]) == first


def test_an_interface_identity_is_what_the_profile_maps(tmp_path):
    from grader.classroom.provenance import interface_identity
    from grader.io.labs import find_lab
    from grader.io.locations import labs_dir
    from grader.io.profiles import ProfileError, with_interface

    lab = find_lab(LAB)
    own = interface_identity(lab)
    assert own.startswith("glgrade#") and interface_identity(with_interface(lab, "glgrade")) == own
    assert interface_identity(with_interface(lab, "learnopengl")).startswith("learnopengl#")
    text = (labs_dir() / "interfaces" / "glgrade.toml").read_text()
    copy = tmp_path / "copy.toml"
    copy.write_text("# our copy\n" + text.replace('description = """', 'description = """Ours. ', 1))
    assert interface_identity(with_interface(lab, str(copy))) == own, "comments and descriptions are not mappings"
    copy.write_text(text.replace("\nlights = 8\n", "\nlights = 4\n"))
    with pytest.raises(ProfileError, match="the name of glgrade's own interface"):
        with_interface(lab, str(copy))  # glgrade's name on other mappings: graded as the default, it was 0/2
    copy.write_text(text.replace("\nlights = 8\n", "\nlights = 4\n").replace('name = "glgrade"', 'name = "ours"'))
    assert interface_identity(with_interface(lab, str(copy))) not in ("", own)
    assert interface_identity(find_lab("colour-models")) == ""
