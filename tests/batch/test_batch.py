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


def test_timeout_and_hostile_archives_are_explained(graded_class):
    _, out, _ = graded_class
    latest = _latest(out)
    (timeout,) = latest["erin"]["result"]["errors"]
    assert f"longer than {TIMEOUT_S} s" in timeout["message"]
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
    assert header[:3] == ["student", "score", "max_score"]
    assert header[3:] == ["ambient", "diffuse", "specular", "specular-backlit", "emission", "sum-directional",
                          "sum-point", "sum-emission", "hidden-sum"]
    by_student = {r[0]: r for r in rows[1:]}
    assert sorted(by_student) == sorted(EXPECTED)
    assert by_student["alice"][1:3] == ["15", "15"] and by_student["dave"][1] == "0"
    assert sum(float(x) for x in by_student["carol"][3:]) == float(by_student["carol"][1])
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
    assert "submissions" in proc.stdout and "timeout" in proc.stdout  # the summary table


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
    summary = run_batch(LAB, subs, tmp_path / "out", jobs=1, timeout=30, seed=3,
                        progress=BatchConsole(console, bar=False), images=False)
    assert (summary.students, summary.graded, summary.unchanged, summary.failed) == (1, 1, 0, 0)
    (row,) = summary.latest
    assert row.student == "carol" and row.seed == 3 and row.renderer.startswith("llvmpipe")
    assert any(d.id == "diffuse-not-clamped" for c in row.result.checks for d in c.diagnoses)
    assert summary.exports["grades"].is_file() and summary.rate > 0
    assert "carol" in console.export_text()
