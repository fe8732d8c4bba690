"""``glgrade batch`` over a generated class, in real processes: verdicts, exports, kill and resume."""
from __future__ import annotations

import csv
import json
import os
import re
import shutil
import signal
import sqlite3
import subprocess
import time
from pathlib import Path

import pytest

from .classgen import EXPECTED, LAB, faulty_files, make_class, reference_files, write_folder
from .conftest import TIMEOUT_S, batch_args, glgrade_command, run_glgrade
from grader.io.labs import find_lab
from grader.model.request import GradingRequest, WorkerLimits

pytestmark = pytest.mark.slow
FULL = 15.0  # lighting-terms with its hidden check


def _db(out: Path) -> sqlite3.Connection:
    return sqlite3.connect(f"file:{out / 'results.sqlite'}?mode=ro", uri=True, timeout=30)


def _rows(out: Path) -> list[tuple]:
    with _db(out) as conn:
        return conn.execute("SELECT student, attempt, status, score FROM submissions ORDER BY student, attempt").fetchall()


def _latest(out: Path) -> dict[str, dict]:
    with _db(out) as conn:
        rows = conn.execute("SELECT student, attempt, status, score, result_json FROM submissions s WHERE attempt = "
                            "(SELECT MAX(attempt) FROM submissions t WHERE t.student = s.student)").fetchall()
    return {s: {"attempt": a, "status": st, "score": sc, "result": json.loads(rj)} for s, a, st, sc, rj in rows}


def _verdicts(entry: dict) -> set[str]:
    return {e["id"] for e in entry["result"]["errors"]}


def test_every_student_gets_the_expected_verdict(graded_class):
    _, out, proc = graded_class
    assert proc.returncode == 0, proc.stdout + proc.stderr
    latest = _latest(out)
    assert sorted(latest) == sorted(EXPECTED)
    for student, want in EXPECTED.items():
        got = latest[student]
        assert got["status"] == "done" and got["attempt"] == 1, student
        if want.get("score") == "full":
            assert got["score"] == FULL and _verdicts(got) == set(), (student, got["result"]["errors"])
        if "verdicts" in want:
            assert len(_verdicts(got)) == 1 and _verdicts(got) <= want["verdicts"], (student, _verdicts(got))
            assert got["score"] == 0
        if "diagnosis" in want:
            diagnosed = {d["id"] for c in got["result"]["checks"] for d in c["diagnoses"][:1]}
            assert want["diagnosis"] in diagnosed and got["score"] < FULL
    # every check is recorded, also for the students who were never rendered
    with _db(out) as conn:
        per_submission = conn.execute("SELECT COUNT(*) FROM checks GROUP BY submission_id").fetchall()
    assert {n for (n,) in per_submission} == {9}


def test_runaway_shader_and_hostile_archives_are_explained(graded_class):
    _, out, _ = graded_class
    latest = _latest(out)
    (runaway,) = latest["erin"]["result"]["errors"]
    if runaway["id"] == "too-slow":  # measured before the time limit: which stage, how much slower
        assert runaway["stage"] == "fragment" and "times slower than the reference" in runaway["message"]
    else:  # the time limit came first (a loaded machine): said as such (classgen.EXPECTED)
        assert runaway["id"] == "timeout" and f"{TIMEOUT_S:g}" in runaway["message"], runaway
    assert "points outside the submission" in latest["mallory"]["result"]["errors"][0]["message"] or \
        "absolute path" in latest["mallory"]["result"]["errors"][0]["message"]
    assert "zeros.bin" in latest["hugo"]["result"]["errors"][0]["message"]
    assert any("symlink" in s for s in latest["linky"]["result"]["skipped"])


def test_nothing_escapes_the_work_folder(graded_class):
    subs, out, _ = graded_class
    assert not (out.parent / "evil.txt").exists() and not (out / "evil.txt").exists()
    assert not (subs.parent / "evil.txt").exists() and not Path("/tmp/glgrade-abs-evil.txt").exists()
    for dirpath, dirnames, filenames in os.walk(out / "work"):
        for name in dirnames + filenames:
            assert not os.path.islink(os.path.join(dirpath, name))
    assert (out / "work" / "zoe" / "cafe_notes.txt").is_file()


def test_exports(graded_class):
    _, out, proc = graded_class
    with (out / "grades.csv").open(newline="", encoding="utf-8") as f:
        rows = list(csv.reader(f))
    header = rows[0]
    assert header[:4] == ["student", "submission", "score", "max_score"]
    assert header[4:] == ["ambient", "diffuse", "specular", "specular-backlit", "emission", "sum-directional",
                          "sum-point", "sum-emission", "hidden-sum"]
    by_student = {r[0]: r for r in rows[1:]}
    assert sorted(by_student) == sorted(EXPECTED)
    assert by_student["alice"][1:4] == ["alice", "15", "15"] and by_student["dave"][2] == "0"
    assert by_student["mallory"][1] == "mallory.zip"
    assert sum(float(x) for x in by_student["carol"][4:]) == float(by_student["carol"][2])
    for student in EXPECTED:
        data = json.loads((out / "feedback" / f"{student}.json").read_text())
        assert data["lab"] == LAB and data["seed"] == 7
        html = (out / "feedback" / f"{student}.html").read_text()
        assert html.startswith("<!DOCTYPE html>")
    assert "data:image/png;base64," in (out / "feedback" / "carol.html").read_text()
    report = (out / "class-report.html").read_text()
    assert report.count("data:image/png;base64,") == 4  # scores, pass rates, diagnoses, error vs time
    assert "diffuse-not-clamped" in report and 'href="feedback/carol.html"' in report
    assert "http://" not in report and "https://" not in report  # self-contained
    runaway = _latest(out)["erin"]["result"]["errors"][0]["id"]  # too-slow, or timeout under load
    assert "submissions" in proc.stdout and runaway in proc.stdout  # the summary table


def _children(pid: int) -> list[int]:
    out = []
    for task in Path(f"/proc/{pid}/task").iterdir():
        try:
            out += [int(x) for x in (task / "children").read_text().split()]
        except OSError:
            pass
    return out


def _alive(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return False
    return state != "Z"


def test_sigkill_mid_batch_then_resume(graded_class, tmp_path):
    subs, uninterrupted, _ = graded_class
    out = tmp_path / "out"
    env = {**os.environ, "COLUMNS": "160"}
    proc = subprocess.Popen([*glgrade_command(), *map(str, batch_args(subs, out))], stdout=subprocess.DEVNULL,
                            stderr=subprocess.PIPE, env=env)
    try:
        deadline = time.monotonic() + 120
        graded = 0
        while time.monotonic() < deadline and proc.poll() is None:
            if (out / "results.sqlite").exists():
                try:
                    with _db(out) as conn:
                        graded = conn.execute("SELECT COUNT(*) FROM submissions s WHERE NOT EXISTS (SELECT 1 FROM "
                                              "verdicts v WHERE v.submission_id = s.id AND v.id = 'bad-archive')"
                                              ).fetchone()[0]
                except sqlite3.OperationalError:
                    graded = 0
            if graded >= 1:
                break
            time.sleep(0.05)
        assert proc.poll() is None, "the batch finished before it could be killed"
        workers = _children(proc.pid)
        assert workers, "the batch has worker processes"
        proc.send_signal(signal.SIGKILL)
        proc.wait()
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    # the workers do not outlive the batch, even one stuck in a shader
    deadline = time.monotonic() + 15
    while any(_alive(p) for p in workers) and time.monotonic() < deadline:
        time.sleep(0.1)
    assert not any(_alive(p) for p in workers)

    killed = _rows(out)
    assert 1 <= len(killed) < len(EXPECTED), killed
    resumed = run_glgrade(*batch_args(subs, out))
    assert resumed.returncode == 0, resumed.stdout + resumed.stderr
    rows = _rows(out)
    students = [r[0] for r in rows]
    assert sorted(students) == sorted(EXPECTED), "every student exactly once: nothing lost, nothing twice"
    assert all(r[1] == 1 and r[2] == "done" for r in rows)
    assert {r[0]: r[3] for r in rows} == {r[0]: r[3] for r in _rows(uninterrupted)}
    kept = re.search(r"unchanged \(kept\)\s*\S\s*(\d+)", resumed.stdout)
    assert kept and int(kept.group(1)) == len(killed), resumed.stdout

    again = run_glgrade(*batch_args(subs, out))  # nothing left to do
    assert _rows(out) == rows and "graded now" in again.stdout


@pytest.fixture
def small_class(tmp_path):
    return make_class(tmp_path / "subs", hostile=False), tmp_path / "out"


def test_resume_changes_regrade_and_only(small_class):
    subs, out = small_class
    run_glgrade(*batch_args(subs, out))
    first = {r[0]: r for r in _rows(out)}
    assert sorted(first) == ["alice", "bob", "carol"] and first["carol"][3] < FULL

    # carol fixes her shader: only she is graded again
    write_folder(subs / "carol", reference_files())
    run_glgrade(*batch_args(subs, out))
    assert _rows(out) == [("alice", 1, "done", FULL), ("bob", 1, "done", FULL), ("carol", 1, "done", first["carol"][3]),
                          ("carol", 2, "done", FULL)]

    run_glgrade(*batch_args(subs, out, "--only", "bob"))
    assert [r[:2] for r in _rows(out)] == [("alice", 1), ("bob", 1), ("bob", 2), ("carol", 1), ("carol", 2)]

    run_glgrade(*batch_args(subs, out, "--regrade"))
    assert [r[:2] for r in _rows(out)] == [("alice", 1), ("alice", 2), ("bob", 1), ("bob", 2), ("bob", 3),
                                           ("carol", 1), ("carol", 2), ("carol", 3)]
    assert all(r[2] == "done" for r in _rows(out))

    # a new seed changes the hidden scenes: everyone is graded again
    run_glgrade("batch", LAB, subs, "--out", out, "--seed", "8", "--no-progress", "--no-images")
    latest = _latest(out)
    assert {s: v["attempt"] for s, v in latest.items()} == {"alice": 3, "bob": 4, "carol": 4}
    assert all(v["result"]["seed"] == 8 for v in latest.values())

    # export again from the database alone
    (out / "grades.csv").unlink()
    shutil.rmtree(out / "feedback")
    exported = run_glgrade("export", out)
    assert exported.returncode == 0 and (out / "grades.csv").is_file() and (out / "feedback" / "carol.html").is_file()
    assert len(list(csv.reader((out / "grades.csv").open()))) == 4


def test_unknown_only_student_is_a_usage_error(small_class):
    subs, out = small_class
    proc = run_glgrade(*batch_args(subs, out, "--only", "nobody"), check=False)
    assert proc.returncode == 2 and "nobody" in proc.stderr


def test_faulty_class_member_diagnosed_in_process_api(tmp_path):
    """run_batch called as a library: the summary it returns, the progress bar off."""
    from rich.console import Console

    from grader.classroom.batch import run_batch
    from grader.report.batch_console import BatchConsole

    subs = tmp_path / "subs"
    write_folder(subs / "carol", faulty_files())
    console = Console(record=True, width=120)
    request = GradingRequest.of(find_lab(LAB), seed=3, images=False, include_hidden=True,
                                limits=WorkerLimits(timeout=30))
    summary = run_batch(request, subs, tmp_path / "out", jobs=1, progress=BatchConsole(console, bar=False))
    assert (summary.students, summary.graded, summary.unchanged, summary.failed) == (1, 1, 0, 0)
    (row,) = summary.latest
    assert row.student == "carol" and row.seed == 3 and row.renderer.startswith("llvmpipe")
    assert any(d.id == "diffuse-not-clamped" for c in row.result.checks for d in c.diagnoses)
    assert any(c.repairs for c in row.result.checks)  # the batch's repair search verified the edit
    assert summary.exports["grades"].is_file() and summary.rate > 0
    assert "carol" in console.export_text()


def test_repair_budget_zero_turns_the_search_off(tmp_path):
    """--repair-budget reaches the workers: 0 searches nothing (the same student as above, whose
    edit the default budget verifies), and the failing checks are still graded and diagnosed."""
    subs = tmp_path / "subs"
    write_folder(subs / "carol", faulty_files())
    run_glgrade(*batch_args(subs, tmp_path / "out", "--jobs", "1", "--no-images", "--repair-budget", "0"))
    feedback = json.loads((tmp_path / "out" / "feedback" / "carol.json").read_text())
    failing = [c for c in feedback["checks"] if not c["passed"]]
    assert failing and not any(c["repairs"] for c in failing)
    assert any(d["id"] == "diffuse-not-clamped" for c in failing for d in c["diagnoses"])


def test_damaged_zips_are_their_students_verdicts_and_the_class_is_graded(tmp_path):
    """Flipped deflate bytes (zlib.error) and an unknown zip version (NotImplementedError) once killed the batch."""
    from .classgen import flipped_deflate_zip, version_needed_zip

    subs = tmp_path / "subs"
    write_folder(subs / "alice", reference_files())
    flipped_deflate_zip(subs / "flip.zip", reference_files())
    version_needed_zip(subs / "ver.zip", reference_files())
    write_folder(subs / "zed", faulty_files())
    write_folder(subs / "nofrag", {"phong.vert": reference_files()["phong.vert"]})
    (subs / "notes.txt").write_text("not a student")
    out = tmp_path / "out"
    first = run_glgrade(*batch_args(subs, out, "--no-images"), check=False)
    assert first.returncode == 0, first.stdout + first.stderr
    assert "Traceback" not in first.stderr
    assert "left out: 'notes.txt'" in first.stdout
    latest = _latest(out)
    assert sorted(latest) == ["alice", "flip", "nofrag", "ver", "zed"]
    assert _verdicts(latest["nofrag"]) == {"missing-file"} and "phong.frag" in latest["nofrag"]["result"]["errors"][0]["message"]
    for student, entry in latest.items():  # what students read never shows where the server keeps files
        text = json.dumps(entry["result"]["errors"]) + json.dumps(entry["result"]["skipped"])
        text += json.dumps([c["message"] for c in entry["result"]["checks"]])
        assert str(tmp_path) not in text and "/work/" not in text, (student, text)
    assert latest["alice"]["score"] == FULL and 0 < latest["zed"]["score"] < FULL
    for student in ("flip", "ver"):
        assert _verdicts(latest[student]) == {"bad-archive"} and latest[student]["score"] == 0
        assert latest[student]["status"] == "done"  # the student's fault: not graded again and again
    assert "damaged" in latest["flip"]["result"]["errors"][0]["message"]
    assert "9.9" in latest["ver"]["result"]["errors"][0]["message"]
    rows = _rows(out)
    again = run_glgrade(*batch_args(subs, out, "--no-images"), check=False)
    assert again.returncode == 0 and _rows(out) == rows, again.stdout + again.stderr


@pytest.mark.parametrize("layout", ["equal", "out-inside", "subs-inside-work", "subs-inside-out", "symlinked"])
def test_overlapping_folders_are_refused(tmp_path, layout):
    """``batch lab RES/work --out RES --regrade`` once emptied its own input; every overlap is exit 2, nothing touched."""
    res = tmp_path / "res"
    if layout == "equal":
        subs, out = res, res
    elif layout == "out-inside":
        subs, out = res, res / "graded"
    elif layout == "subs-inside-work":
        subs, out = res / "work", res
    elif layout == "subs-inside-out":
        subs, out = res / "classes" / "lab1", res
    else:
        subs, out = res / "subs", tmp_path / "link" / "out"
        (tmp_path / "link").symlink_to(res, target_is_directory=True)
        out = tmp_path / "link" / "subs" / "out"
    write_folder(subs / "alice", reference_files())
    before = sorted(p.relative_to(tmp_path) for p in tmp_path.rglob("*"))
    proc = run_glgrade(*batch_args(subs, out, "--regrade"), check=False)
    assert proc.returncode == 2, proc.stdout + proc.stderr
    assert "Traceback" not in proc.stderr and "--out" in proc.stderr
    assert sorted(p.relative_to(tmp_path) for p in tmp_path.rglob("*")) == before
    assert (subs / "alice" / "phong.frag").read_text() == reference_files()["phong.frag"]


def test_empty_database_and_a_running_batch_are_refused_by_the_command(tmp_path):
    from grader.classroom.store import BatchLock

    subs = tmp_path / "subs"
    write_folder(subs / "alice", reference_files())
    out = tmp_path / "out"
    out.mkdir()
    (out / "results.sqlite").write_bytes(b"")
    proc = run_glgrade(*batch_args(subs, out), check=False)
    assert proc.returncode == 2 and "empty (0 bytes" in proc.stderr and "Traceback" not in proc.stderr
    assert (out / "results.sqlite").stat().st_size == 0 and not (out / "work").exists()
    exported = run_glgrade("export", out, check=False)
    assert exported.returncode == 2 and "empty (0 bytes" in exported.stderr

    (out / "results.sqlite").unlink()
    lock = BatchLock(out / "results.sqlite").acquire()  # another batch, as the kernel sees it
    try:
        proc = run_glgrade(*batch_args(subs, out), check=False)
    finally:
        lock.release()
    assert proc.returncode == 2 and "another glgrade batch is running" in proc.stderr, proc.stderr
    assert not (out / "work").exists(), "the second batch touched nothing"


# -- student ids: stable, collision-safe, the original name kept ------------------------


def _csv(out: Path) -> dict[str, dict]:
    with (out / "grades.csv").open(newline="", encoding="utf-8") as f:
        return {r["student"]: r for r in csv.DictReader(f)}


def test_look_alike_students_keep_their_ids_files_and_names(tmp_path):
    """José García.zip then Jose Garcia.zip: once the newcomer took the first id and the other's files."""
    from .classgen import write_zip

    subs, out = tmp_path / "subs", tmp_path / "out"
    write_zip(subs / "José García.zip", list(reference_files().items()))
    run_glgrade(*batch_args(subs, out, "--no-images"))
    ((jose_id, first),) = _latest(out).items()
    assert first["score"] == FULL
    write_zip(subs / "Jose Garcia.zip", list(faulty_files().items()))
    second = run_glgrade(*batch_args(subs, out, "--no-images"))
    assert re.search(r"unchanged \(kept\)\s*\S\s*1\b", second.stdout), second.stdout
    latest = _latest(out)
    assert len(latest) == 2 and latest[jose_id]["attempt"] == 1 and latest[jose_id]["score"] == FULL
    (other,) = set(latest) - {jose_id}
    assert latest[other]["score"] < FULL
    with _db(out) as conn:
        names = dict(conn.execute("SELECT student, name FROM submissions"))
    assert names == {jose_id: "José García.zip", other: "Jose Garcia.zip"}
    grades = _csv(out)
    assert grades[jose_id]["submission"] == "José García.zip" and grades[other]["submission"] == "Jose Garcia.zip"
    feedback = json.loads((out / "feedback" / f"{jose_id}.json").read_text())
    assert feedback["submission"] == {"id": jose_id, "name": "José García.zip"} and feedback["score"] == FULL
    # The name a person reads in the feedback's title and the class report; the id in file names.
    assert f"<title>{LAB}: José García</title>" in (out / "feedback" / f"{jose_id}.html").read_text()
    report = (out / "class-report.html").read_text()
    assert f'>José García</a> <span class="id">{jose_id}</span>' in report
    only = run_glgrade(*batch_args(subs, out, "--no-images", "--only", "Jose Garcia"))
    assert only.returncode == 0 and _latest(out)[other]["attempt"] == 2 and _latest(out)[jose_id]["attempt"] == 1


def _version_1_store(path: Path, rows: dict[str, str]) -> None:
    """A database as glgrade wrote it before ids had a hash: old id -> files_sha256, no name column."""
    from grader.classroom.store import Store
    from grader.model.result import CheckResult, SubmissionResult

    with Store(path) as store:
        for old_id, sha in rows.items():
            result = SubmissionResult(lab=LAB, max_score=FULL, seed=7,
                                      checks=[CheckResult(id="all", title="all", passed=True, max_score=FULL,
                                                          message="")])
            store.record(student=old_id, lab=LAB, files_sha256=sha, result=result, include_hidden=True,
                         started_at="2026-01-01T00:00:00+00:00")
        store.set_meta(f"seed:{LAB}", "7")
    with sqlite3.connect(path) as conn:
        for column in ("name", "lab_sha256", "interface"):  # what versions 2 and 3 added
            conn.execute(f"ALTER TABLE submissions DROP COLUMN {column}")
        conn.execute("PRAGMA user_version=1")


@pytest.mark.parametrize("newcomer", [False, True])
def test_a_version_1_database_moves_over_only_where_it_is_unambiguous(tmp_path, newcomer):
    from grader.classroom.unpack import intake

    from .classgen import write_zip

    subs, out = tmp_path / "subs", tmp_path / "out"
    write_zip(subs / "José García.zip", list(reference_files().items()))
    write_folder(subs / "alice", reference_files())
    sha = intake("x", subs / "alice", tmp_path / "scratch", ("phong.vert", "phong.frag")).files_sha256
    out.mkdir()
    _version_1_store(out / "results.sqlite", {"Jose_Garcia": sha, "alice": sha, "gone-student": sha})
    write_folder(out / "feedback", {"Jose_Garcia.html": "an old export", "Jose_Garcia.json": "{}"})
    if newcomer:  # the old "Jose_Garcia" rows could now be either student's
        write_zip(subs / "Jose Garcia.zip", list(faulty_files().items()))
    proc = run_glgrade(*batch_args(subs, out, "--no-images"))
    assert proc.returncode == 0, proc.stdout + proc.stderr
    with _db(out) as conn:
        assert conn.execute("PRAGMA user_version").fetchone()[0] == 3
        rows = conn.execute("SELECT student, name, attempt FROM submissions ORDER BY student, attempt").fetchall()
    grades = _csv(out)
    assert ("alice", "alice", 1) in rows and grades["alice"]["submission"] == "alice"
    assert ("legacy:gone-student", None, 1) in rows and "legacy:gone-student" not in grades
    jose = [s for s, r in grades.items() if r["submission"] == "José García.zip"]
    assert len(jose) == 1 and jose[0].startswith("Jose_Garcia~")
    assert sorted(p.stem for p in (out / "feedback").glob("*.html")) == sorted(grades), "no stale feedback left"
    if newcomer:
        assert ("legacy:Jose_Garcia", None, 1) in rows and "legacy:" in proc.stdout
        assert len(grades) == 3 and (jose[0], "José García.zip", 1) in rows  # graded afresh, as attempt 1
        assert re.search(r"graded now\s*\S\s*2\b", proc.stdout), proc.stdout
    else:
        assert (jose[0], "José García.zip", 1) in rows and not any(s == "legacy:Jose_Garcia" for s, _, _ in rows)
        assert len(grades) == 2 and re.search(r"graded now\s*\S\s*0\b", proc.stdout), proc.stdout


def test_a_hostile_submission_name_is_escaped_in_every_export(tmp_path):
    """The original name travels into HTML, CSV and JSON: markup and formulas stay text."""
    from grader.classroom.batch import export_batch
    from grader.classroom.store import Store
    from grader.classroom.unpack import student_id
    from grader.model.result import CheckResult, SubmissionResult

    name = "<script>alert(1)</script>=HYPERLINK(\"x\").zip"
    sid = student_id(name)
    with Store(tmp_path / "results.sqlite") as store:
        result = SubmissionResult(lab=LAB, max_score=1.0, checks=[
            CheckResult(id="all", title="all", passed=True, max_score=1.0, message="")])
        store.record(student=sid, lab=LAB, files_sha256="x", result=result, include_hidden=True,
                     started_at="2026-01-01T00:00:00+00:00", name=name)
    export_batch(tmp_path, LAB)
    html = (tmp_path / "feedback" / f"{sid}.html").read_text()
    assert "<script>alert" not in html and "&lt;script&gt;alert(1)&lt;/script&gt;" in html
    assert "<script>alert" not in (tmp_path / "class-report.html").read_text()
    assert json.loads((tmp_path / "feedback" / f"{sid}.json").read_text())["submission"]["name"] == name
    (row,) = csv.DictReader((tmp_path / "grades.csv").open(encoding="utf-8"))
    assert row["student"] == sid and row["submission"] == name  # starts with "<", not a formula
    assert re.fullmatch(r"script_alert_1_script_HYPERLINK_x~[0-9a-f]{8}", sid), sid


def test_the_colour_lab_is_graded_and_resumed_as_a_class(tmp_path):
    """The colour lab's checks have no scene to vary (a batch of it used to stop with an AttributeError)
    and no interface profile: graded, then resumed with nothing graded again."""
    example = Path(__file__).resolve().parents[2] / "examples" / "submissions" / "colour-models-correct"
    subs, out = tmp_path / "subs", tmp_path / "out"
    shutil.copytree(example, subs / "ann")
    shutil.copytree(example, subs / "ben")
    glsl = subs / "ben" / "colour.glsl"
    glsl.write_text(glsl.read_text() + "\nthis is not GLSL\n")
    args = ["batch", "colour-models", subs, "--out", out, "--jobs", "1", "--no-progress", "--no-images"]
    first = run_glgrade(*args)
    assert first.returncode == 0 and "Traceback" not in first.stderr, first.stdout + first.stderr
    latest = _latest(out)
    assert latest["ann"]["result"]["passed"] and _verdicts(latest["ben"]) == {"compile-error"}
    again = run_glgrade(*args)
    assert again.returncode == 0 and re.search(r"graded now\s*\S\s*0\b", again.stdout), again.stdout
    assert [r[:2] for r in _rows(out)] == [("ann", 1), ("ben", 1)]
