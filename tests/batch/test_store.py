"""The batch database: schema, attempts, latest rows, and all-or-nothing writes (SIGKILL included)."""
from __future__ import annotations

import signal
import sqlite3
import subprocess
import sys
import textwrap
import time
from dataclasses import replace
from pathlib import Path

import pytest

from grader.model.result import CheckResult, Diagnosis, SubmissionResult, Verdict
from grader.classroom.store import Store, StoreError
from grader.io.labs import find_lab
from grader.model.request import GradingRequest


def _result(score: float = 3.0, *, errors=(), n_checks: int = 3, image: str | None = None) -> SubmissionResult:
    checks = []
    for i in range(n_checks):
        passed = i < score
        checks.append(CheckResult(
            id=f"c{i}", title=f"check {i}", passed=passed, max_score=1.0,
            message="ok" if passed else "too dark", metrics={"mean_error": 0.01 * i, "render_s": 0.1, "severity": float("inf")},
            diagnoses=[] if passed else [Diagnosis("diffuse-not-clamped", "dot without max", 0.001, 0.05)],
            hidden=i == n_checks - 1, images={"student": image} if image else {}))
    return SubmissionResult(lab="lab", max_score=float(n_checks), checks=checks, errors=list(errors), time_s=1.5,
                            renderer="llvmpipe", grader_version="0.1.0", seed=7, files={"a.frag": "00"})


def _record(store, student="alice", result=None, sha="h1"):
    return store.record(student=student, lab="lab", files_sha256=sha, result=result or _result(), include_hidden=True,
                        started_at="2026-01-01T00:00:00+00:00")


def test_schema_pragmas_and_round_trip(tmp_path):
    with Store(tmp_path / "results.sqlite") as store:
        assert store.query("PRAGMA journal_mode")[0][0] == "wal"
        assert store.query("PRAGMA foreign_keys")[0][0] == 1
        tables = {r[0] for r in store.query("SELECT name FROM sqlite_master WHERE type = 'table'")}
        assert {"meta", "submissions", "checks", "verdicts"} <= tables
        row = _record(store, result=_result(1, errors=[Verdict("compile-error", "syntax", "fragment", "a.frag", 3)]))
        assert (row.attempt, row.status, row.score, row.max_score, row.passed, row.seed) == (1, "done", 1.0, 3.0, False, 7)
        back = row.result
        assert [c.id for c in back.checks] == ["c0", "c1", "c2"]
        assert back.checks[1].diagnoses[0].id == "diffuse-not-clamped" and back.checks[2].hidden
        assert back.checks[0].metrics["severity"] == float("inf")  # strict JSON in the database, a float again here
        assert back.errors == (Verdict("compile-error", "syntax", "fragment", "a.frag", 3),)
        checks = store.query("SELECT check_id, passed, score, diagnoses, hidden FROM checks WHERE submission_id = ? "
                             "ORDER BY position", (row.id,))
        assert checks == [("c0", 1, 1.0, "", 0), ("c1", 0, 0.0, "diffuse-not-clamped", 0),
                          ("c2", 0, 0.0, "diffuse-not-clamped", 1)]
        assert store.query("SELECT id, file, line, stage FROM verdicts") == [("compile-error", "a.frag", 3, "fragment")]


def test_results_read_back_equal_the_ones_written(tmp_path):
    """The store keeps a result exactly: infinities, NaN, NumPy scalars, images and verdicts included."""
    np = pytest.importorskip("numpy")
    image = tmp_path / "artifacts" / "alice" / "c1.student.png"
    odd = CheckResult(id="odd", title="odd numbers", passed=False, max_score=2.0, message="NaN on 17 pixels",
                      metrics={"max_error": float("nan"), "mean_error": float("inf"), "coverage_mismatch": -float("inf"),
                               "bad_fraction": np.float64(0.25), "nonfinite_pixels": np.int64(17),
                               "nonfinite_at": (3, 4), "nonfinite_cause": "the normal is zero there"},
                      time_s=float("nan"), diagnoses=[Diagnosis("no-specular", "no highlight")],
                      images={"student": str(image)}, scene="sphere", term="specular")
    written = replace(_result(1, errors=[Verdict("nan-output", "NaN", program="phong")]),
                      checks=_result(1).checks + (odd,), timings={"compile": float("nan"), "wall": 1.5})
    with Store(tmp_path / "results.sqlite") as store:
        back = _record(store, result=written).result
    assert back == written
    assert back.score == written.score == 1.0 and back.passed is written.passed is False
    assert SubmissionResult.from_json(written.to_json(images=True)) == written


def test_attempts_latest_and_status(tmp_path):
    with Store(tmp_path / "results.sqlite") as store:
        _record(store, "alice")
        _record(store, "bob")
        again = _record(store, "alice", _result(0, errors=[Verdict("grader-failed", "KeyError: 'x'")]), sha="h2")
        assert again.attempt == 2 and again.status == "failed"
        assert [r.attempt for r in store.attempts("lab", "alice")] == [1, 2]
        assert store.latest("lab", "alice").files_sha256 == "h2"
        assert [(r.student, r.attempt) for r in store.latest_all("lab")] == [("alice", 2), ("bob", 1)]
        assert store.check_ids("lab") == ["c0", "c1", "c2"]
        assert store.verdict_counts("lab") == {"grader-failed": 1}
        assert store.labs() == ["lab"]
        assert store.latest("lab", "carol") is None


def test_a_version_2_database_gains_the_lab_and_interface_columns_and_its_lab_errors_count_as_changed(tmp_path):
    """Version 2 stored a lab error as 'failed' and recorded neither the lab nor the profile: after opening it,
    its rows have NULL for both; the lab error is graded again (its lab is unknown), the student's own kept."""
    from grader.classroom.batch import regrade_reason
    from grader.classroom.unpack import Intake

    path = tmp_path / "results.sqlite"
    with Store(path) as store:
        _record(store, "alice", _result(2, errors=[Verdict("lab-error", "checks[1].scene: leaves 0 pixels")]))
        _record(store, "bob", _result(0, errors=[Verdict("compile-error", "syntax", "fragment", "a.frag", 3)]))
    with sqlite3.connect(path) as conn:
        conn.execute("UPDATE submissions SET status = 'failed' WHERE student = 'alice'")  # version 2's rule
        for column in ("lab_sha256", "interface"):
            conn.execute(f"ALTER TABLE submissions DROP COLUMN {column}")
        conn.execute("PRAGMA user_version=2")
    with Store(path) as store:
        assert store.query("PRAGMA user_version")[0][0] == 3
        columns = [r[1] for r in store.query("PRAGMA table_info(submissions)")]
        assert columns[-3:] == ["name", "lab_sha256", "interface"]
        alice, bob = store.latest("lab", "alice"), store.latest("lab", "bob")
        assert (alice.lab_sha256, alice.interface, alice.lab_at_fault) == (None, None, True)
        assert (bob.lab_sha256, bob.interface, bob.lab_at_fault) == (None, None, False)
        now = dict(request=GradingRequest.of(find_lab("lighting-terms"), include_hidden=True, seed=7), varies=False,
                   lab_sha256="f" * 64, profile_identity="glgrade#0")
        assert regrade_reason(alice, Intake("alice", Path("alice"), None, "h1"), **now) == "grader-failed"
        store.conn.execute("UPDATE submissions SET status = 'done' WHERE student = 'alice'")  # as version 3 writes it
        alice = store.latest("lab", "alice")
        assert regrade_reason(alice, Intake("alice", Path("alice"), None, "h1"), **now) == "lab-changed"
        assert regrade_reason(bob, Intake("bob", Path("bob"), None, "h1"), **now) is None
        mine = replace(alice, lab_sha256="f" * 64, interface="glgrade#0")
        assert regrade_reason(mine, Intake("alice", Path("alice"), None, "h1"), **now) is None
        assert regrade_reason(replace(mine, interface="learnopengl#1"), Intake("alice", Path("alice"), None, "h1"),
                              **now) == "interface"


def test_image_paths_are_stored_relative_to_the_folder(tmp_path):
    image = tmp_path / "artifacts" / "alice" / "c1.student.png"
    with Store(tmp_path / "results.sqlite") as store:
        row = _record(store, result=_result(image=str(image)))
        assert "artifacts/alice/c1.student.png" in row.result_json and str(tmp_path) not in row.result_json
        assert row.result.checks[0].images["student"] == str(image)


def test_a_failed_write_leaves_nothing(tmp_path):
    with Store(tmp_path / "results.sqlite") as store:
        good = _result()
        bad = replace(good, checks=good.checks + good.checks[:1])  # duplicate check id: the checks insert fails mid-transaction
        with pytest.raises(sqlite3.IntegrityError):
            _record(store, result=bad)
        assert store.query("SELECT COUNT(*) FROM submissions")[0][0] == 0
        assert store.query("SELECT COUNT(*) FROM checks")[0][0] == 0
        with pytest.raises(sqlite3.IntegrityError):
            store.conn.execute("INSERT INTO checks(submission_id, position, check_id, passed, score, max_score) "
                               "VALUES (999, 0, 'x', 0, 0, 1)")


WRITER = textwrap.dedent("""
    import sys
    sys.path.insert(0, sys.argv[2])
    from test_store import _result
    from grader.classroom.store import Store
    store = Store(sys.argv[1])
    print("ready", flush=True)
    i = 0
    while True:
        store.record(student=f"s{i:05}", lab="lab", files_sha256="h", result=_result(n_checks=40),
                     include_hidden=True, started_at="2026-01-01T00:00:00+00:00")
        i += 1
""")


@pytest.mark.parametrize("delay", [0.3, 0.7])
def test_sigkill_mid_write_leaves_whole_submissions_only(tmp_path, delay):
    db = tmp_path / "results.sqlite"
    here = str(__import__("pathlib").Path(__file__).parent)
    proc = subprocess.Popen([sys.executable, "-c", WRITER, str(db), here], stdout=subprocess.PIPE, text=True)
    assert proc.stdout.readline().strip() == "ready"
    time.sleep(delay)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    with Store(db) as store:
        assert store.query("PRAGMA integrity_check")[0][0] == "ok"
        counts = store.query("SELECT s.id, COUNT(c.check_id) FROM submissions s LEFT JOIN checks c "
                             "ON c.submission_id = s.id GROUP BY s.id")
        assert counts, "the writer should have finished a few submissions"
        assert {n for _, n in counts} == {40}
        assert store.query("SELECT COUNT(*) FROM checks WHERE submission_id NOT IN (SELECT id FROM submissions)")[0][0] == 0


# -- a damaged database is refused with a way out; two batches never share one ------------


def _store_with_rows(path, n=40):
    with Store(path) as store:
        store.set_meta("seed:lab", "7")
        for i in range(n):
            _record(store, student=f"s{i:03}")
    return path


def test_an_empty_database_is_refused_not_replaced(tmp_path):
    path = tmp_path / "results.sqlite"
    path.write_bytes(b"")
    with pytest.raises(StoreError) as err:
        Store(path)
    message = str(err.value)
    assert "empty (0 bytes" in message and "not replaced" in message and "--seed" in message and "mv " in message
    assert path.stat().st_size == 0, "the file is left as it was"


@pytest.mark.parametrize("damage", ["garbage", "header", "page"])
def test_a_damaged_database_is_refused_with_how_to_recover(tmp_path, damage):
    path = _store_with_rows(tmp_path / "results.sqlite")
    data = bytearray(path.read_bytes())
    if damage == "garbage":
        data = bytearray(b"this is not a database at all " * 200)
    elif damage == "header":
        data[:16] = b"SQLite format 2\x00"
    else:  # a b-tree page of the submissions table overwritten, the header intact
        page = int.from_bytes(data[16:18], "big")
        for at in range(2 * page, min(len(data), 6 * page)):
            data[at] = 0xA5
    path.write_bytes(bytes(data))
    before = path.read_bytes()
    with pytest.raises(StoreError) as err:
        Store(path)
    assert "recover" in str(err.value) and "backup" in str(err.value)
    assert path.read_bytes() == before


def test_another_programs_sqlite_database_is_not_touched(tmp_path):
    path = tmp_path / "results.sqlite"
    with sqlite3.connect(path) as conn:
        conn.execute("CREATE TABLE grades (who TEXT, mark REAL)")
    with pytest.raises(StoreError, match="not glgrade's"):
        Store(path)
    with sqlite3.connect(path) as conn:
        assert [r[0] for r in conn.execute("SELECT name FROM sqlite_master")] == ["grades"]


def test_the_batch_lock_is_exclusive_and_dies_with_its_process(tmp_path):
    path = tmp_path / "results.sqlite"
    holder = subprocess.Popen([sys.executable, "-c", textwrap.dedent(f"""
        import sys, time
        from grader.classroom.store import Store
        store = Store({str(path)!r}, lock=True)
        print("locked", flush=True)
        time.sleep(120)
    """)], stdout=subprocess.PIPE, text=True)
    try:
        assert holder.stdout.readline().strip() == "locked"
        with pytest.raises(StoreError) as err:
            Store(path, lock=True)
        assert "another glgrade batch is running" in str(err.value) and f"pid {holder.pid}" in str(err.value)
        with Store(path) as reader:  # reading (glgrade export) needs no lock
            assert reader.labs() == []
    finally:
        holder.send_signal(signal.SIGKILL)
        holder.wait()
    with Store(path, lock=True) as store:  # kill -9 left no stale lock
        assert store.lock is not None


def test_a_lock_file_that_cannot_be_made_is_a_clear_error(tmp_path):
    (tmp_path / "results.sqlite.lock").symlink_to(tmp_path / "elsewhere")  # never followed
    with pytest.raises(StoreError, match="cannot create the batch's lock file"):
        Store(tmp_path / "results.sqlite", lock=True)
    assert not (tmp_path / "elsewhere").exists()


def test_a_read_only_database_mid_batch_is_a_clear_error_and_keeps_what_was_written(tmp_path):
    path = tmp_path / "results.sqlite"
    store = Store(path)
    _record(store, student="alice")
    store.conn.execute("PRAGMA query_only=ON")  # as a disk turned read-only would: SQLite refuses the write
    with pytest.raises(StoreError, match="writing failed .* it resumes"):
        _record(store, student="bob")
    store.close()
    with Store(path) as again:
        assert [r.student for r in again.latest_all("lab")] == ["alice"]
