"""The batch's SQLite database: one row per submission and attempt, one per check and verdict.

Schema (``PRAGMA user_version`` = 3; docs/batch.md explains every column)::

    meta(key TEXT PRIMARY KEY, value TEXT)             -- e.g. "seed:<lab>" -> the batch's seed
    submissions(id INTEGER PRIMARY KEY, student, lab, files_sha256, attempt,
                status ('done' | 'failed'), score, max_score, passed, renderer,
                grader_version, seed, include_hidden, started_at, finished_at,
                time_s, result_json, name, lab_sha256, interface,
                UNIQUE(lab, student, attempt))
    checks(submission_id -> submissions.id, position, check_id, passed, score,
           max_score, time_s, message, metrics_json, diagnoses, hidden,
           UNIQUE(submission_id, check_id))
    verdicts(submission_id -> submissions.id, position, id, message, file, line,
             stage, program)

Each finished submission is written in ONE transaction (``BEGIN IMMEDIATE``:
its attempt number, its row, its checks and verdicts), in WAL mode with
``synchronous=FULL``, so a process killed at any moment leaves all of a
submission or nothing of it.  ``status`` is ``'failed'`` when the grader itself
failed (a ``grader-failed`` verdict: the batch grades it again next time) and
``'done'`` for every other result, a timeout or crash included.  A ``'done'``
result with a verdict of the teacher's (``lab-error``) stands only for the lab
it was graded with: ``lab_sha256`` records that lab (provenance.lab_fingerprint)
and the batch grades it again once the lab has changed.  ``interface`` is the
interface profile the result was graded through (provenance.interface_identity).

``name`` is the submission's original name (``José García.zip``); ``student``
is its id (unpack.student_id).  Version 1 had no ``name`` and ids that could
collide: opening it adds the column, and ``adopt_legacy`` moves each old id to
its new one only where exactly one submission can have given it; the rest are
kept under ``legacy:<old id>`` and left out of the exports.  Version 2 did not
record the lab or the interface: opening it adds both columns, NULL in its rows
(a NULL lab is one that differs from every lab; a NULL interface is unknown).
"""
from __future__ import annotations

import json
import os
import sqlite3
from dataclasses import dataclass
from datetime import datetime, timezone
from pathlib import Path
from typing import Any, Iterator, Optional

from ..model.errors import GraderError
from ..model.result import SubmissionResult, dumps
from ..model.verdicts import Fault, VerdictKind, kind_of

SCHEMA_VERSION = 3
LEGACY_PREFIX = "legacy:"  # old-id rows that could belong to more than one submission
DB_NAME = "results.sqlite"
GRADER_FAILED = VerdictKind.GRADER_FAILED

_SCHEMA = """
CREATE TABLE IF NOT EXISTS meta (
    key   TEXT PRIMARY KEY,
    value TEXT NOT NULL
);
CREATE TABLE IF NOT EXISTS submissions (
    id             INTEGER PRIMARY KEY,
    student        TEXT    NOT NULL,
    lab            TEXT    NOT NULL,
    files_sha256   TEXT    NOT NULL,
    attempt        INTEGER NOT NULL CHECK (attempt >= 1),
    status         TEXT    NOT NULL CHECK (status IN ('done', 'failed')),
    score          REAL    NOT NULL,
    max_score      REAL    NOT NULL,
    passed         INTEGER NOT NULL CHECK (passed IN (0, 1)),
    renderer       TEXT    NOT NULL DEFAULT '',
    grader_version TEXT    NOT NULL DEFAULT '',
    seed           INTEGER,
    include_hidden INTEGER NOT NULL CHECK (include_hidden IN (0, 1)),
    started_at     TEXT    NOT NULL,
    finished_at    TEXT    NOT NULL,
    time_s         REAL    NOT NULL,
    result_json    TEXT    NOT NULL,
    name           TEXT,
    lab_sha256     TEXT,
    interface      TEXT,
    UNIQUE (lab, student, attempt)
);
CREATE TABLE IF NOT EXISTS checks (
    submission_id INTEGER NOT NULL REFERENCES submissions(id) ON DELETE CASCADE,
    position      INTEGER NOT NULL,
    check_id      TEXT    NOT NULL,
    passed        INTEGER NOT NULL CHECK (passed IN (0, 1)),
    score         REAL    NOT NULL,
    max_score     REAL    NOT NULL,
    time_s        REAL,
    message       TEXT    NOT NULL DEFAULT '',
    metrics_json  TEXT    NOT NULL DEFAULT '{}',
    diagnoses     TEXT    NOT NULL DEFAULT '',
    hidden        INTEGER NOT NULL DEFAULT 0,
    PRIMARY KEY (submission_id, check_id)
);
CREATE TABLE IF NOT EXISTS verdicts (
    submission_id INTEGER NOT NULL REFERENCES submissions(id) ON DELETE CASCADE,
    position      INTEGER NOT NULL,
    id            TEXT    NOT NULL,
    message       TEXT    NOT NULL,
    file          TEXT,
    line          INTEGER,
    stage         TEXT,
    program       TEXT,
    PRIMARY KEY (submission_id, position)
);
CREATE INDEX IF NOT EXISTS verdicts_by_id ON verdicts(id);
"""


def now_iso() -> str:
    return datetime.now(timezone.utc).isoformat(timespec="milliseconds")


@dataclass
class StoredSubmission:
    """One row of ``submissions`` (an attempt), with its result read back from ``result_json``."""

    id: int
    student: str
    lab: str
    files_sha256: str
    attempt: int
    status: str
    score: float
    max_score: float
    passed: bool
    renderer: str
    grader_version: str
    seed: Optional[int]
    include_hidden: bool
    started_at: str
    finished_at: str
    time_s: float
    result_json: str
    name: Optional[str] = None  # the submission's original name (None for rows of a version-1 database)
    lab_sha256: Optional[str] = None  # the lab it was graded with (None before version 3)
    interface: Optional[str] = None  # the interface profile it was graded through ("" none; None before version 3)
    base: Optional[Path] = None  # image paths in the JSON are relative to this folder

    @property
    def result(self) -> SubmissionResult:
        d = json.loads(self.result_json)
        for c in d.get("checks", []):
            c["images"] = {k: str(self.base / v) if self.base is not None else v
                           for k, v in (c.get("images") or {}).items()}
        return SubmissionResult.from_dict(d)

    @property
    def verdict_ids(self) -> list[str]:
        return [e["id"] for e in json.loads(self.result_json).get("errors", [])]

    @property
    def lab_at_fault(self) -> bool:
        """A verdict of the teacher's (``lab-error``): the result stands for the lab as it was, not for the student."""
        return any(kind_of(v).fault is Fault.TEACHER for v in self.verdict_ids)


_COLUMNS = ("id", "student", "lab", "files_sha256", "attempt", "status", "score", "max_score", "passed", "renderer",
            "grader_version", "seed", "include_hidden", "started_at", "finished_at", "time_s", "result_json", "name",
            "lab_sha256", "interface")
_SELECT = f"SELECT {', '.join('s.' + c for c in _COLUMNS)} FROM submissions s"


_ADDED_COLUMNS = ("name", "lab_sha256", "interface")  # added to the first version's submissions, in this order


class StoreError(GraderError):
    """The database cannot be used as it is; the message says how to recover."""


def _recovery(path: Path) -> str:
    return (f"restore {path.name} from a backup, or move it aside (mv {path} {path}.broken) and run the batch "
            "again to grade everyone afresh (pass the --seed you used, or the hidden scenes change); "
            f"'sqlite3 {path.name}.broken .recover' may save some of its rows")


def _remove_unwritten(path: Path) -> None:
    """The file SQLite began for a database it could not create, and its journals: no results were in
    them, and a later run would otherwise find a 0-byte or half-made file and call it damaged."""
    for leftover in (path, path.with_name(path.name + "-wal"), path.with_name(path.name + "-shm"),
                     path.with_name(path.name + "-journal")):
        try:
            leftover.unlink()
        except OSError:
            pass


MOUNTS = Path("/proc/self/mounts")
# File systems whose locks are the server's (or a FUSE daemon's) to honour across machines.
_SHARED_FS = ("nfs", "nfs4", "cifs", "smb3", "smbfs", "ceph", "glusterfs", "lustre", "gpfs", "9p", "afs")


def shared_filesystem(folder: Path, mounts: Path = MOUNTS) -> Optional[str]:
    """The type of the network file system ``folder`` is on (its longest mount point's), or None
    when it is local or cannot be told (no /proc: not Linux)."""
    try:
        lines = mounts.read_text().splitlines()
    except OSError:
        return None
    real = os.path.realpath(folder)
    best, kind = "", None
    for line in lines:
        fields = line.split()
        if len(fields) < 3:
            continue
        point = fields[1].replace("\\040", " ").replace("\\011", "\t").replace("\\134", "\\")
        if (real == point or real.startswith(point.rstrip("/") + "/")) and len(point) >= len(best):
            best, kind = point, fields[2]
    if kind is None:
        return None
    return kind if kind.split(".")[0] in _SHARED_FS or kind.startswith("fuse.") else None


def lock_note(out_dir: Path, mounts: Path = MOUNTS) -> Optional[str]:
    """What a teacher must know when DIR is on a network file system: the lock and SQLite's own
    locking keep out a second batch on another machine only where the mount's locking works."""
    kind = shared_filesystem(out_dir, mounts)
    if kind is None:
        return None
    return (f"{out_dir} is on a network file system ({kind}): the batch lock (flock) and SQLite's locking keep a "
            "batch on another machine out only where the mount's locks reach the server (not with -o nolock or "
            "local_lock, nor on most FUSE mounts); run one batch per DIR at a time, from one machine, or put DIR "
            "on a local disk")


class BatchLock:
    """An exclusive OS lock (flock) on DIR/results.sqlite.lock while a batch runs.

    The kernel drops it when the process ends, even after kill -9, so there
    is never a stale lock to clear; the file holds the holder's pid for the message.
    """

    def __init__(self, db_path: Path):
        self.path = Path(db_path).with_name(Path(db_path).name + ".lock")
        self.fd: Optional[int] = None

    def acquire(self) -> "BatchLock":
        import fcntl

        try:
            fd = os.open(self.path, os.O_RDWR | os.O_CREAT | getattr(os, "O_CLOEXEC", 0) | getattr(os, "O_NOFOLLOW", 0),
                         0o644)
        except OSError as exc:
            raise StoreError(f"{self.path}: cannot create the batch's lock file ({exc.strerror}); "
                             "is the --out folder writable?") from None
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            holder = os.pread(fd, 64, 0).decode("ascii", "replace").strip()
            os.close(fd)
            who = f" (pid {holder})" if holder.isdigit() else ""
            raise StoreError(f"{self.path.parent}: another glgrade batch is running on this folder{who}; "
                             "wait for it to finish (it resumes where it stops, so running it again later is safe)"
                             ) from None
        os.ftruncate(fd, 0)
        os.pwrite(fd, str(os.getpid()).encode(), 0)
        self.fd = fd
        return self

    def release(self) -> None:
        if self.fd is not None:
            os.close(self.fd)  # closing drops the flock
            self.fd = None


class Store:
    """The database of one batch folder; use from one thread (the batch's main thread).

    ``lock=True`` (the batch) holds a BatchLock for as long as the store is
    open, so that two batches never grade one folder at once.  A database that
    is empty, damaged, of another schema or not glgrade's is refused with a
    StoreError saying how to recover, never replaced.
    """

    def __init__(self, path: str | Path, *, lock: bool = False):
        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self.base = self.path.parent.resolve()
        self.lock = BatchLock(self.path).acquire() if lock else None
        try:
            self.conn = self._open()
        except BaseException:
            if self.lock is not None:
                self.lock.release()
            raise

    def _open(self) -> sqlite3.Connection:
        existed = self.path.exists()
        if existed and (not self.path.is_file() or self.path.stat().st_size == 0):
            what = "is not a file" if not self.path.is_file() else "is empty (0 bytes: truncated or never written)"
            raise StoreError(f"{self.path} {what}, so its results and the batch's seed are gone; "
                             f"it is not replaced: {_recovery(self.path)}")
        conn = sqlite3.connect(self.path, isolation_level=None, timeout=30.0)
        try:
            if existed:
                self._verify(conn)
            conn.execute("PRAGMA journal_mode=WAL")
            conn.execute("PRAGMA synchronous=FULL")
            conn.execute("PRAGMA foreign_keys=ON")
            conn.execute("BEGIN IMMEDIATE")
            if conn.execute("PRAGMA user_version").fetchone()[0] in (1, 2):
                have = {r[1] for r in conn.execute("PRAGMA table_info(submissions)")}
                for column in _ADDED_COLUMNS:  # version 1 lacks all three, version 2 the last two
                    if column not in have:
                        conn.execute(f"ALTER TABLE submissions ADD COLUMN {column} TEXT")
            for statement in _SCHEMA.split(";"):
                if statement.strip():
                    conn.execute(statement)
            conn.execute(f"PRAGMA user_version={SCHEMA_VERSION}")
            conn.execute("COMMIT")
        except sqlite3.DatabaseError as exc:
            conn.close()
            if isinstance(exc, sqlite3.OperationalError) and "locked" in str(exc):
                raise StoreError(f"{self.path}: the database is locked by another process; try again when it is done"
                                 ) from None
            if not existed:  # nothing was in it: what failed is the disk or the folder, not a database
                _remove_unwritten(self.path)
                raise StoreError(f"{self.path} could not be created ({exc}), so nothing was graded; mend that "
                                 "(disk space, permissions) and run the same command again") from None
            if isinstance(exc, sqlite3.OperationalError):  # full, read-only, I/O: the file itself may be whole
                raise StoreError(f"{self.path} could not be opened for writing ({exc}); it is left as it was: mend "
                                 "that (disk space, permissions) and run the same command again: it resumes") from None
            raise StoreError(f"{self.path} cannot be read as a database ({exc}); {_recovery(self.path)}") from None
        except BaseException:
            conn.close()
            raise
        return conn

    def _verify(self, conn: sqlite3.Connection) -> None:
        """An existing file must be an intact glgrade database of a schema this version knows."""
        ok = conn.execute("PRAGMA quick_check").fetchone()[0]
        if ok != "ok":
            raise sqlite3.DatabaseError(f"damaged: {ok}")
        version = conn.execute("PRAGMA user_version").fetchone()[0]
        tables = {r[0] for r in conn.execute("SELECT name FROM sqlite_master WHERE type = 'table'")}
        if version == 0 and tables:
            raise StoreError(f"{self.path} is an SQLite database but not glgrade's (tables: "
                             f"{', '.join(sorted(tables))}); it is not touched: choose another --out")
        if version not in (0, 1, 2, SCHEMA_VERSION):
            raise StoreError(f"{self.path}: schema version {version}, but this glgrade knows {SCHEMA_VERSION}; "
                             "use the glgrade version that wrote it")
        missing = {"meta", "submissions", "checks", "verdicts"} - tables
        if version and missing:
            raise StoreError(f"{self.path} lacks the table(s) {', '.join(sorted(missing))}; {_recovery(self.path)}")

    def close(self) -> None:
        self.conn.close()
        if self.lock is not None:
            self.lock.release()

    def __enter__(self) -> "Store":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    # -- transactions -------------------------------------------------------------
    class _Tx:
        """BEGIN IMMEDIATE ... COMMIT, or ROLLBACK on any error; SQLite's own errors become a StoreError
        that names the file (what was committed before stays: each submission is its own transaction)."""

        def __init__(self, store: "Store"):
            self.store = store
            self.conn = store.conn

        def __enter__(self):
            try:
                self.conn.execute("BEGIN IMMEDIATE")
            except sqlite3.DatabaseError as exc:
                raise self.store._failed(exc) from None
            return self.conn

        def __exit__(self, exc_type, exc, tb):
            try:
                self.conn.execute("COMMIT" if exc_type is None else "ROLLBACK")
            except sqlite3.DatabaseError as commit_exc:
                raise self.store._failed(commit_exc) from None
            if exc_type in (sqlite3.DatabaseError, sqlite3.OperationalError):  # the file or the disk, not a bug
                raise self.store._failed(exc) from None
            return False

    def transaction(self) -> "_Tx":
        """``with store.transaction():`` everything inside is written together or not at all."""
        return Store._Tx(self)

    def _failed(self, exc: sqlite3.DatabaseError) -> StoreError:
        """SQLite failing mid-batch: locked, the disk (full, read-only, I/O), or the file itself damaged."""
        if isinstance(exc, sqlite3.OperationalError) and "locked" in str(exc):
            return StoreError(f"{self.path}: the database stayed locked by another process; try again when it is done")
        kept = "the submissions recorded before are kept, the one being written is not"
        if isinstance(exc, sqlite3.OperationalError):
            return StoreError(f"{self.path}: writing failed ({exc}); {kept}; mend that (disk space, permissions) and "
                              "run the same command again: it resumes")
        return StoreError(f"{self.path}: the database is damaged ({exc}); {kept}; {_recovery(self.path)}")

    # -- meta -----------------------------------------------------------------------
    def get_meta(self, key: str) -> Optional[str]:
        row = self.conn.execute("SELECT value FROM meta WHERE key = ?", (key,)).fetchone()
        return row[0] if row else None

    def set_meta(self, key: str, value: str) -> None:
        with self.transaction():
            self.conn.execute("INSERT INTO meta(key, value) VALUES (?, ?) "
                              "ON CONFLICT(key) DO UPDATE SET value = excluded.value", (key, str(value)))

    # -- writing --------------------------------------------------------------------
    def record(self, *, student: str, lab: str, files_sha256: str, result: SubmissionResult,
               include_hidden: bool, started_at: str, finished_at: Optional[str] = None,
               time_s: Optional[float] = None, name: Optional[str] = None, lab_sha256: Optional[str] = None,
               profile_identity: Optional[str] = None) -> StoredSubmission:
        """Add one finished attempt (the next attempt number) with its checks and verdicts, atomically.

        ``lab_sha256`` and ``profile_identity`` (the interface column): what it was graded with
        (provenance.py).
        """
        finished_at = finished_at or now_iso()
        time_s = float(result.timings.get("wall", result.time_s) if time_s is None else time_s)
        # The grader failed: regraded on the next run whatever changed.  A lab error is 'done' for the
        # lab it was graded with (lab_sha256), and the batch grades it again once the lab changes.
        status = "failed" if any(kind_of(v.id).fault is Fault.GRADER for v in result.errors) else "done"
        # image paths are kept relative to the batch folder, so the folder can move; changed in the
        # result's JSON form, not by remaking every CheckResult (which canonicalised each check and
        # said its messages again: a third of the coordinator's storing time, for the same JSON)
        d = result.to_dict(images=True)
        for c in d["checks"]:
            c["images"] = {k: self._relative(v) for k, v in c["images"].items()}
        result_json = dumps(d)
        with self.transaction() as conn:
            attempt = conn.execute("SELECT COALESCE(MAX(attempt), 0) + 1 FROM submissions WHERE lab = ? AND student = ?",
                                   (lab, student)).fetchone()[0]
            cur = conn.execute(
                "INSERT INTO submissions(student, lab, files_sha256, attempt, status, score, max_score, passed, renderer, "
                "grader_version, seed, include_hidden, started_at, finished_at, time_s, result_json, name, "
                "lab_sha256, interface) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)",
                (student, lab, files_sha256, attempt, status, float(result.score), float(result.max_score),
                 int(bool(result.passed)), result.renderer or "", result.grader_version or "", result.seed,
                 int(bool(include_hidden)), started_at, finished_at, time_s, result_json, name, lab_sha256,
                 profile_identity))
            sid = cur.lastrowid
            conn.executemany(
                "INSERT INTO checks(submission_id, position, check_id, passed, score, max_score, time_s, message, "
                "metrics_json, diagnoses, hidden) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)",
                [(sid, i, c["id"], int(c["passed"]), c["score"], c["max_score"], c["time_s"], c["message"] or "",
                  dumps(c["metrics"]), ",".join(x["id"] for x in c["diagnoses"]), int(c["hidden"]))
                 for i, c in enumerate(d["checks"])])
            conn.executemany(
                "INSERT INTO verdicts(submission_id, position, id, message, file, line, stage, program) "
                "VALUES (?, ?, ?, ?, ?, ?, ?, ?)",
                [(sid, i, v.id, v.message, v.file, v.line, v.stage, v.program) for i, v in enumerate(result.errors)])
        return self._one(f"{_SELECT} WHERE s.id = ?", (sid,))

    def _relative(self, path: str) -> str:
        p = Path(path)
        try:
            return p.resolve().relative_to(self.base).as_posix()
        except ValueError:
            return str(p)

    # -- reading --------------------------------------------------------------------
    def _rows(self, sql: str, args=()) -> Iterator[StoredSubmission]:
        for row in self.conn.execute(sql, args):
            d = dict(zip(_COLUMNS, row))
            d["passed"], d["include_hidden"] = bool(d["passed"]), bool(d["include_hidden"])
            yield StoredSubmission(**d, base=self.base)

    def _one(self, sql: str, args=()) -> Optional[StoredSubmission]:
        return next(self._rows(sql, args), None)

    def latest(self, lab: str, student: str) -> Optional[StoredSubmission]:
        """The student's latest attempt at ``lab``, or None."""
        return self._one(f"{_SELECT} WHERE s.lab = ? AND s.student = ? ORDER BY s.attempt DESC LIMIT 1", (lab, student))

    def latest_all(self, lab: str) -> list[StoredSubmission]:
        """The latest attempt of every student at ``lab``, by student id."""
        return list(self._rows(
            f"{_SELECT} JOIN (SELECT student, MAX(attempt) AS attempt FROM submissions WHERE lab = ? GROUP BY student) l "
            "ON s.student = l.student AND s.attempt = l.attempt WHERE s.lab = ? AND s.student NOT LIKE 'legacy:%' "
            "ORDER BY s.student", (lab, lab)))

    def attempts(self, lab: str, student: Optional[str] = None) -> list[StoredSubmission]:
        """Every attempt (of one student, or of all), oldest first."""
        if student is None:
            return list(self._rows(f"{_SELECT} WHERE s.lab = ? ORDER BY s.student, s.attempt", (lab,)))
        return list(self._rows(f"{_SELECT} WHERE s.lab = ? AND s.student = ? ORDER BY s.attempt", (lab, student)))

    # -- ids of version 1 -------------------------------------------------------------
    def adopt_legacy(self, lab: str, claims: dict[str, list[tuple[str, str]]]) -> tuple[list[str], list[str]]:
        """Move rows without a name (version 1) to the submissions that gave them; (moved, set aside).

        ``claims``: old id -> [(new id, original name)] of the submissions now in
        SUBMISSIONS whose name gave that old id.  An old id claimed by exactly
        one submission, whose new id has no rows yet, becomes that id (with its
        name); every other old id (two claimants: the swap this scheme ended; or
        none) is renamed ``legacy:<old id>``, kept but not exported.
        """
        moved, aside = [], []
        with self.transaction() as conn:
            old_ids = [r[0] for r in conn.execute(
                "SELECT DISTINCT student FROM submissions WHERE lab = ? AND name IS NULL AND student NOT LIKE "
                "'legacy:%' ORDER BY student", (lab,))]
            for old in old_ids:
                owners = claims.get(old, [])
                taken = len(owners) == 1 and owners[0][0] != old and conn.execute(
                    "SELECT 1 FROM submissions WHERE lab = ? AND student = ?", (lab, owners[0][0])).fetchone()
                if len(owners) == 1 and not taken:
                    new, name = owners[0]
                    conn.execute("UPDATE submissions SET student = ?, name = ? WHERE lab = ? AND student = ? "
                                 "AND name IS NULL", (new, name, lab, old))
                    moved.append(old)
                else:
                    conn.execute("UPDATE submissions SET student = ? WHERE lab = ? AND student = ? AND name IS NULL",
                                 (LEGACY_PREFIX + old, lab, old))
                    aside.append(old)
        return moved, aside

    def labs(self) -> list[str]:
        return [r[0] for r in self.conn.execute("SELECT DISTINCT lab FROM submissions ORDER BY lab")]

    def check_ids(self, lab: str) -> list[str]:
        """The check ids of the latest attempts, in the lab's order (first seen position)."""
        rows = self.conn.execute(
            "SELECT c.check_id, MIN(c.position) FROM checks c JOIN submissions s ON s.id = c.submission_id "
            "JOIN (SELECT student, MAX(attempt) AS attempt FROM submissions WHERE lab = ? GROUP BY student) l "
            "ON s.student = l.student AND s.attempt = l.attempt WHERE s.lab = ? AND s.student NOT LIKE 'legacy:%' "
            "GROUP BY c.check_id "
            "ORDER BY MIN(c.position), c.check_id", (lab, lab))
        return [r[0] for r in rows]

    def verdict_counts(self, lab: str) -> dict[str, int]:
        """Verdict id -> number of students whose latest attempt has it."""
        rows = self.conn.execute(
            "SELECT v.id, COUNT(DISTINCT s.student) FROM verdicts v JOIN submissions s ON s.id = v.submission_id "
            "JOIN (SELECT student, MAX(attempt) AS attempt FROM submissions WHERE lab = ? GROUP BY student) l "
            "ON s.student = l.student AND s.attempt = l.attempt WHERE s.lab = ? AND s.student NOT LIKE 'legacy:%' "
            "GROUP BY v.id ORDER BY 2 DESC, 1",
            (lab, lab))
        return {r[0]: r[1] for r in rows}

    def query(self, sql: str, args: Any = ()) -> list[tuple]:
        """A read-only query, for tests and teachers' own exports."""
        return self.conn.execute(sql, args).fetchall()
