"""Grading a class: unpack, decide what to grade, grade in warm child processes, store, export.

``run_batch`` is what ``glgrade batch`` runs (docs/batch.md is the teacher's guide)::

    SUBMISSIONS/<student>/ or <student>.zip
        -> DIR/work/<student>/            safe copy (unpack.py)
        -> executor (executor.py)         N warm workers, a time and a memory limit each
        -> DIR/results.sqlite             one transaction per finished submission (store.py)
        -> DIR/grades.csv, DIR/feedback/<student>.json|.html, DIR/class-report.html

A submission whose latest attempt is done and whose files, seed, hidden
setting and interface profile are unchanged is not graded again, so running
the same command after a crash or a kill resumes where it stopped.  Every
verdict about a submission (compile-error, timeout, crash, bad-archive, ...)
is a result with the points it earned, usually 0, and the batch goes on.

What is not the student's doing is not final: a ``grader-failed`` result is
graded again by the next run, and a ``lab-error`` (the teacher's) once the lab
has changed since it was graded (provenance.lab_fingerprint); a student's own
verdict is never graded again for the lab's sake.  One folder holds results of
one interface profile: a run asking for another is refused unless it
regrades everyone (``--regrade``).
"""
from __future__ import annotations

import os
import secrets
import shutil
import threading
import time
from collections import Counter
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Callable, Optional, Protocol

from ..io import cache_files
from ..model.errors import GraderError
from ..model.lab import BATCH_REPAIR_BUDGET_S, LabSpec
from ..model.request import GradingRequest
from ..model.result import SubmissionResult
from ..report import class_report
from ..isolation.executor import Executor, Job, LocalProcessExecutor
from ..isolation.forked import Beside
from ..isolation.sandbox import WorkerProcess, control_run
from .provenance import interface_identity, interface_name, lab_fingerprint
from .similarity import class_similarity, import_detector
from .store import DB_NAME, Store, StoredSubmission, lock_note
from .unpack import decode_name, display_name
from .unpack import (Intake, Limits, discover, explain_missing, find_student, intake_all, legacy_student_id,
                     without_server_paths)


# docs/batch.md, "Memory": llvmpipe reserves a lot of address space.  Below this a batch first
# grades the lab's reference under its limits (a few seconds) before grading anyone.
ADVISED_MEMORY_MB = 2048


@dataclass
class BatchSummary:
    """What one ``run_batch`` did."""

    lab: str
    out_dir: Path
    database: Path
    seed: Optional[int]
    students: int = 0  # submissions found
    graded: int = 0  # graded in this run
    unchanged: int = 0  # skipped: already graded, files unchanged
    failed: int = 0  # graded in this run with a grader-failed verdict (graded again next run)
    lab_errors: int = 0  # latest results that are the lab's fault (graded again once the lab changes)
    verdicts: Counter = field(default_factory=Counter)  # verdict id -> students, over this run's grades
    grading_s: float = 0.0  # wall time of the grading itself
    elapsed_s: float = 0.0  # the whole run (unpacking and exports included)
    exports: dict[str, Path] = field(default_factory=dict)
    latest: list[StoredSubmission] = field(default_factory=list)  # every student's latest attempt after the run
    notes: list[str] = field(default_factory=list)  # what the teacher should know (left-out files, old ids)

    @property
    def rate(self) -> float:
        """Submissions graded per second of grading."""
        return self.graded / self.grading_s if self.grading_s > 0 else 0.0


class BatchProgress(Protocol):
    """What a running batch tells whoever watches it; a reporter renders it
    (grader/report/batch_console.py draws a progress bar and a line per student)."""

    def start(self, lab: str, total: int) -> None:
        """Grading ``total`` submissions of ``lab`` begins."""

    def graded(self, student: str, result: SubmissionResult, name: str = "") -> None:
        """``student``'s result is stored (``name``: the submission's own file or folder name)."""

    def note(self, text: str) -> None:
        """Something the teacher should know (a file left out, old results kept aside)."""

    def stop(self) -> None:
        """Grading ended (finished or not)."""


def _seed_key(lab: LabSpec) -> str:
    return f"seed:{lab.id}"


def batch_seed(store: Store, lab: LabSpec, seed: Optional[int]) -> int:
    """The seed of the batch's hidden variations: the given one, else the one recorded, else a new random one."""
    from ..model.seeds import seed_problem

    if seed is None:
        stored = store.get_meta(_seed_key(lab))
        seed = int(stored) if stored is not None else secrets.randbelow(2**31)
    if seed_problem(seed):
        raise GraderError(f"the seed {seed_problem(seed)}")
    store.set_meta(_seed_key(lab), str(int(seed)))
    return int(seed)


def _varies(request: GradingRequest) -> bool:
    """Whether the seed changes what is graded: hidden lighting checks that vary their scene (a colour
    lab's checks have no scene to vary)."""
    return request.include_hidden and any(getattr(c, "vary", ()) for c in request.lab.checks)


def regrade_reason(latest: Optional[StoredSubmission], intake: Intake, request: GradingRequest, *, varies: bool,
                   lab_sha256: Optional[str] = None, profile_identity: Optional[str] = None) -> Optional[str]:
    """Why the latest attempt no longer stands, graded as ``request`` asks (its hidden checks and
    its seed, the batch's), or None when it does.

    ``"new"``, ``"grader-failed"``, ``"files"`` (the student's files changed),
    ``"hidden"``, ``"seed"``, ``"interface"`` (graded through another profile:
    a resumed ``--regrade`` that switched profiles) or ``"lab-changed"`` (a
    lab error, and the lab is no longer what it was).  A result without a lab
    error stands whatever the lab is now: the student's own verdicts are
    final.  ``lab_sha256`` / ``profile_identity`` (provenance.interface_identity) None: not compared.
    """
    if latest is None:
        return "new"
    if latest.status != "done":
        return "grader-failed"
    if latest.files_sha256 != intake.files_sha256:
        return "files"
    if latest.include_hidden != request.include_hidden:
        return "hidden"
    if varies and latest.seed != request.seed:
        return "seed"
    if profile_identity is not None and latest.interface is not None and latest.interface != profile_identity:
        return "interface"
    if lab_sha256 is not None and latest.lab_at_fault and latest.lab_sha256 != lab_sha256:
        return "lab-changed"  # a version-2 row (lab_sha256 NULL) counts as changed: its lab is unknown
    return None


def _interface_key(lab: LabSpec) -> str:
    return f"interface:{lab.id}"


def check_interface(store: Store, lab: LabSpec, identity: str, *, regrade: bool, out_dir: Path,
                    note: Callable[[str], None]) -> None:
    """Refuse a run whose interface profile differs from the one DIR's results were graded through.

    Refused rather than regraded: a forgotten ``--interface`` on a resume
    would otherwise grade the whole class again through the wrong profile.
    ``--regrade`` switches the folder to the new profile (everyone is graded
    again; a resume of that regrade grades whoever still has the old one).
    """
    recorded = store.get_meta(_interface_key(lab))
    recorded_ref = store.get_meta(_interface_key(lab) + ":ref") or ""
    if recorded is not None and recorded != identity and not regrade:
        old, new = interface_name(recorded), interface_name(identity)
        edited = " (the same name: its profile file was edited since)" if old == new else ""
        again = f"--interface {recorded_ref}" if recorded_ref else "no --interface (the lab's own profile)"
        raise GraderError(
            f"{out_dir}: its results of {lab.id} were graded through the interface profile {old!r}, and this run "
            f"asks for {new!r}{edited}; one folder never mixes results of two profiles. To resume, run with {again}; "
            "to grade everyone again through the new profile, add --regrade (old attempts are kept); or choose "
            "another --out")
    if recorded is None:
        unknown = [r for r in store.latest_all(lab.id) if r.interface is None]
        if unknown:
            note(f"{len(unknown)} result(s) were graded by an older glgrade that did not record the interface "
                 f"profile; they are kept as graded through {interface_name(identity)!r} (run with --regrade if "
                 "they were not)")
    store.set_meta(_interface_key(lab), identity)
    store.set_meta(_interface_key(lab) + ":ref", lab.interface_ref or "")


def run_batch(
    request: GradingRequest,
    submissions_dir: str | Path,
    out_dir: str | Path,
    *,
    jobs: int = 1,
    regrade: bool = False,
    only: Optional[str] = None,
    progress: Optional[BatchProgress] = None,
    executor: Optional[Executor] = None,
    limits: Limits = Limits(),
    on_result: Optional[Callable[[StoredSubmission], None]] = None,
) -> BatchSummary:
    """Grade every submission in ``submissions_dir`` into ``out_dir`` as ``request`` asks (see the
    module docstring).

    Of the request: its lab (loaded, through its interface profile), hidden checks and limits;
    its seed (None: the one this folder used, else a random one); ``images`` writes the
    pictures of failed checks for the HTML feedback (DIR/artifacts/<student>),
    ``passed_images`` those of passed checks too; its ``repair_budget`` (None: batch's
    default; 0: none, as a lab's ``repairs = "off"``).  A teacher's batch always sees the edits.
    ``limits``: the unpacking's (unpack.py); ``only``: grade this student (a new attempt) and
    nobody else; ``regrade``: grade everyone again (new attempts, old rows kept); ``progress``
    hears of each stored result (nothing is printed here).
    """
    t_start = time.monotonic()
    lab = request.lab
    # A teacher's batch has time for a longer repair search, and sees the edits.
    request = replace(request, show_edits=True, repair_budget=BATCH_REPAIR_BUDGET_S if request.repair_budget is None
                      else request.repair_budget)
    out_dir = Path(out_dir).resolve()
    refuse_overlap(Path(submissions_dir), out_dir)
    for folder in (submissions_dir, out_dir):  # the students' files: a cache among them is not used
        cache_files.exclude(folder)
    out_dir.mkdir(parents=True, exist_ok=True)
    with Store(out_dir / DB_NAME, lock=True) as store:
        notes: list[str] = []

        def note(text: str) -> None:
            notes.append(text)
            if progress is not None:
                progress.note(text)

        shared = lock_note(out_dir)
        if shared:
            note(shared)
        interface = interface_identity(lab)
        # only a regrade of everyone may switch profiles (--only would leave the rest on the old one)
        check_interface(store, lab, interface, regrade=regrade and only is None, out_dir=out_dir, note=note)
        lab_sha256 = lab_fingerprint(lab, skip=[out_dir])
        request = replace(request, seed=batch_seed(store, lab, request.seed))
        seed = request.seed
        store.set_meta(f"lab:{lab.id}", str(Path(lab.root).resolve()))
        store.set_meta("last_lab", lab.id)
        ignored: list[tuple[str, str]] = []
        entries = discover(Path(submissions_dir), [out_dir], ignored)

        _adopt_legacy_ids(store, lab.id, entries, note)
        if only is not None:
            entries = find_student(entries, only)
            if not entries:
                raise GraderError(f"no submission of a student {only!r} in {submissions_dir} "
                                  "(give a student id from grades.csv or the submission's name)")
            if len(entries) > 1:
                raise GraderError(f"--only {only!r} names several submissions "
                                  f"({', '.join(sid for sid, _ in entries)}): give one of these ids")
        for name, why in ignored:
            note(f"not a submission, left out: {name!r} ({why})")
        intakes = intake_all(entries, out_dir / "work", lab.files, limits)
        summary = BatchSummary(lab=lab.id, out_dir=out_dir, database=store.path, seed=seed, students=len(intakes),
                               notes=notes)
        varies = _varies(request)
        reasons = {it.student: regrade_reason(store.latest(lab.id, it.student), it, request, varies=varies,
                                              lab_sha256=lab_sha256, profile_identity=interface)
                   for it in intakes}
        todo = [it for it in intakes if regrade or only is not None or reasons[it.student] is not None]
        summary.unchanged = len(intakes) - len(todo)
        if not regrade and only is None:
            _note_lab_state(store, lab, intakes, reasons, lab_sha256, note)
            switched = sorted(s for s, why in reasons.items() if why == "interface")
            if switched:  # left by a --regrade through this profile that was stopped
                note(f"{len(switched)} result(s) were graded through another interface profile than "
                     f"{interface_name(interface)!r}: grading them again ({_listed(switched)})")
        by_student = {it.student: it for it in todo}

        def store_result(student: str, result: SubmissionResult) -> None:
            intake = by_student[student]
            result = explain_missing(result, intake.notes).with_skipped(f"unpack: {n}" for n in intake.notes)
            result = without_server_paths(result, [p for p in (intake.folder, out_dir / "work" / student) if p])
            wall = float(result.timings.get("wall", result.time_s))
            row = store.record(student=student, lab=lab.id, files_sha256=intake.files_sha256, result=result,
                               include_hidden=request.include_hidden, started_at=_iso_before(wall), time_s=wall,
                               name=intake.name, lab_sha256=lab_sha256, profile_identity=interface)
            summary.graded += 1
            summary.failed += row.status == "failed"
            summary.verdicts.update({v.id for v in result.errors})
            if progress is not None:
                progress.graded(student, result, intake.name)
            if on_result is not None:
                on_result(row)

        jobs_to_run = []
        for it in todo:
            artifacts = out_dir / "artifacts" / it.student
            if artifacts.exists():
                shutil.rmtree(artifacts)
            if it.ok:
                jobs_to_run.append(Job(it.student, it.folder,
                                       replace(request, artifacts=artifacts if request.images else None)))

        memory_mb, timeout = request.limits.memory_mb, request.limits.timeout
        if jobs_to_run and executor is None and 0 < memory_mb < ADVISED_MEMORY_MB:
            # A limit below what docs/batch.md advises: proved on the lab's own reference before a
            # class is graded under it (else every student would be stored grader-failed).
            failure = control_run(WorkerProcess(memory_mb=memory_mb), jobs_to_run[0].message(), timeout).failure
            if failure is not None:
                raise GraderError(f"--memory {memory_mb} MB is too little for the grader itself: the lab's own "
                                  f"reference solution fails under it ({failure}, timeout {timeout:g} s); nothing "
                                  f"was graded: raise --memory ({ADVISED_MEMORY_MB} or more is advised) or --timeout")
        t_grade = time.monotonic()
        # The class report's plotting library, imported beside the grading rather than after
        # it: 0.3-0.5 s of every batch command, most of it hidden in the workers' waits
        # (a class of 32: the whole command 3.9-5.4 s -> 3.8-4.4 s).  Then the class's similar
        # pairs, which read only the safe copies (written above, read-only from here on): found
        # while the workers grade instead of after them (0.4-0.6 s of CPU on the failing class
        # of 32), for the students the export will list, which it checks before using them.
        class_students = sorted({r.student for r in store.latest_all(lab.id)} | {it.student for it in todo})
        early: dict = {}
        prepare = threading.Thread(target=_prepare_exports, args=(early, out_dir / "work", class_students, lab),
                                   name="prepare-exports", daemon=True)
        prepare.start()
        if progress is not None:
            progress.start(lab.id, len(todo))
        try:
            for it in todo:
                if not it.ok:  # rejected at intake: a verdict, no worker needed
                    job = Job(it.student, Path("."), request)
                    store_result(it.student, job.failed(it.verdicts[0]))
            if jobs_to_run:
                executor = executor or LocalProcessExecutor(jobs=jobs, limits=request.limits)
                executor.map(jobs_to_run, lambda job, result: store_result(job.student, result))
        finally:
            if progress is not None:
                progress.stop()
        summary.grading_s = time.monotonic() - t_grade
        prepare.join()
        summary.exports = export_batch(out_dir, lab.id, store=store, lab=lab, include_hidden=request.include_hidden,
                                       similar=early.get("similar"))
        summary.latest = store.latest_all(lab.id)
        summary.lab_errors = sum(r.lab_at_fault for r in summary.latest)
    summary.elapsed_s = time.monotonic() - t_start
    return summary


def _prepare_exports(into: dict, work: Path, students: list[str], lab: LabSpec) -> None:
    class_report.import_plotting()  # first: copydetect's own import needs matplotlib
    import_detector()
    try:
        into["similar"] = (tuple(students), class_similarity(work, students, lab))
    except Exception:  # noqa: BLE001 - the export finds them again, and says what went wrong there
        pass


def _listed(ids: list[str], limit: int = 8) -> str:
    shown = ", ".join(ids[:limit])
    return shown + (f" and {len(ids) - limit} more" if len(ids) > limit else "")


def _note_lab_state(store: Store, lab: LabSpec, intakes, reasons: dict[str, Optional[str]], lab_sha256: str,
                    note: Callable[[str], None]) -> None:
    """Tell the teacher which results depend on the lab: lab errors graded again or kept, grades of an older lab."""
    what = f"the lab {lab.id} (its files, scenes or reference shaders)"
    changed = sorted(s for s, why in reasons.items() if why == "lab-changed")
    if changed:
        note(f"{what} or glgrade changed since {len(changed)} lab-error result(s) were graded, which were the "
             f"lab's fault, not the students': grading them again ({_listed(changed)})")
    latest = {it.student: store.latest(lab.id, it.student) for it in intakes if reasons[it.student] is None}
    still = sorted(s for s, row in latest.items() if row.lab_at_fault)
    if still:
        note(f"{len(still)} result(s) are lab errors and {what} has not changed since they were graded "
             f"({_listed(still)}): fix the lab (glgrade validate {lab.id} names what is wrong) and run again; "
             "they are graded again then")
    older = sorted(s for s, row in latest.items()
                   if not row.lab_at_fault and row.lab_sha256 is not None and row.lab_sha256 != lab_sha256)
    if older:
        note(f"{what} or glgrade changed since {len(older)} result(s) were graded; they keep their grades, which "
             "are the students' own (--regrade grades everyone against the lab as it is now)")


def _adopt_legacy_ids(store: Store, lab_id: str, entries, note: Callable[[str], None]) -> None:
    """Move a version-1 database's rows (ids without a hash, which could collide) to today's ids."""
    claims: dict[str, list[tuple[str, str]]] = {}
    for sid, path in entries:
        claims.setdefault(legacy_student_id(path.name), []).append((sid, decode_name(path.name)))
    moved, aside = store.adopt_legacy(lab_id, claims)
    if aside:
        note(f"{len(aside)} result(s) of an older glgrade could belong to more than one submission or to none now "
             f"in the folder ({', '.join(aside)}): kept in the database as legacy:<id>, not exported; those "
             "students are graded afresh")


def refuse_overlap(submissions_dir: Path, out_dir: Path) -> None:
    """Refuse SUBMISSIONS and DIR that are the same folder or one inside the other.

    DIR/work/<student> is emptied before each intake, so SUBMISSIONS inside DIR
    (``batch lab RES/work --out RES``) would delete the students' files, and
    DIR inside SUBMISSIONS would make the batch's own folders look like students.
    """
    subs, out = Path(submissions_dir).resolve(), Path(out_dir).resolve()
    if subs == out:
        raise GraderError(f"--out {out_dir} is the submissions folder itself: choose a folder outside it")
    if out in subs.parents:
        raise GraderError(f"the submissions folder {submissions_dir} is inside --out {out_dir}, whose work/ folder "
                          "the batch empties: copy the submissions elsewhere or choose another --out")
    if subs in out.parents:
        raise GraderError(f"--out {out_dir} is inside the submissions folder {submissions_dir}: choose a folder "
                          "outside it (the batch's own folders would be graded as students)")


def _iso_before(seconds: float) -> str:
    from datetime import datetime, timedelta, timezone

    return (datetime.now(timezone.utc) - timedelta(seconds=max(0.0, seconds))).isoformat(timespec="milliseconds")


# -- exports ----------------------------------------------------------------------


def _atomic(path: Path, write: Callable[[Path], object]) -> Path:
    """Write ``path`` through a temporary file beside it, so that a kill never leaves half a file."""
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.tmp{os.getpid()}")
    try:
        write(tmp)
        os.replace(tmp, path)
    finally:
        if tmp.exists():
            tmp.unlink()
    return path


def _with_existing_images(result: SubmissionResult) -> SubmissionResult:
    """``result`` without the images whose files are gone (the page then says so once, not per image)."""
    return replace(result, checks=[replace(c, images={k: v for k, v in c.images.items() if Path(v).is_file()})
                                   for c in result.checks])


def check_columns(store: Store, lab_id: str, lab: Optional[LabSpec] = None,
                  include_hidden: Optional[bool] = None) -> list[str]:
    """The per-check columns of grades.csv: the lab's checks in order (those the results have)."""
    found = store.check_ids(lab_id)
    if lab is None:
        return found
    ids = [c.id for c in lab.checks if include_hidden is not False or not c.hidden]
    hidden = {c.id for c in lab.checks if c.hidden}
    return ids + [c for c in found if c not in ids and not (include_hidden is False and c in hidden)]


def _remove_stale_feedback(folder: Path, students: set[str]) -> None:
    """Feedback of ids no longer exported (an old id scheme's, set aside as legacy): never handed out by mistake."""
    for path in folder.glob("*"):
        if path.suffix in (".json", ".html") and path.is_file() and path.stem not in students:
            path.unlink()


def _write_feedback_json(student: str, name: str, result: SubmissionResult, path: Path) -> None:
    """The result's JSON (docs/result-schema.md) with whose it is: ``"submission": {"id", "name"}``."""
    from ..model.result import dumps_by_line

    d = {"submission": {"id": student, "name": name}, **result.to_dict()}
    path.write_text(dumps_by_line(d) + "\n", encoding="utf-8")


def _stored_lab(store: Store, lab_id: str) -> Optional[LabSpec]:
    """The lab a batch was run with (its folder is recorded), or None when it cannot be loaded."""
    from ..io.labs import load_lab

    root = store.get_meta(f"lab:{lab_id}")
    try:
        return load_lab(root) if root else None
    except GraderError:
        return None


def export_batch(out_dir: str | Path, lab_id: Optional[str] = None, *, store: Optional[Store] = None,
                 lab: Optional[LabSpec] = None, include_hidden: Optional[bool] = None,
                 feedback: bool = True, similar: Optional[tuple] = None) -> dict[str, Path]:
    """Write DIR's exports from its database (no grading): grades.csv, feedback/, class-report.html.

    ``similar``: (students, class_similarity's pairs of them) found before, used when those are
    the students exported, in their order (by id), else found again."""
    from ..report.class_report import write_class_report
    from ..report.html import write_html
    from ..report.sinks import sink
    out_dir = Path(out_dir).resolve()
    own = store is None
    if own:
        if not (out_dir / DB_NAME).is_file():
            raise GraderError(f"{out_dir}: no {DB_NAME} here (run glgrade batch first)")
        store = Store(out_dir / DB_NAME)
    try:
        if lab_id is None:
            labs = store.labs()
            if not labs:
                raise GraderError(f"{store.path}: no results yet")
            if len(labs) > 1:
                raise GraderError(f"{store.path} holds several labs ({', '.join(labs)}): name one with --lab")
            lab_id = labs[0]
        if lab is None:
            lab = _stored_lab(store, lab_id)
        rows = store.latest_all(lab_id)
        results = [(r.student, r.result) for r in rows]
        names = {r.student: r.name or "" for r in rows}
        # The name a person reads (José García, not Jose_Garcia~3b20dc8a) in the class report and
        # the feedback's title; ids stay in file names and the CSV's student column.
        shown = {student: display_name(name) or student for student, name in names.items()}
        columns = check_columns(store, lab_id, lab, include_hidden)
        # Every pair of the class, on the files as submitted (their safe copies); grades.csv is not
        # touched by it.  None (no section) without the `teacher` extra's copydetect.
        students = [s for s, _ in results]
        # The very students in the very order (the order gives the normalised names their letters)
        if similar is not None and similar[0] == tuple(students) and lab is not None:
            similar = similar[1]
        else:
            similar = class_similarity(out_dir / "work", students, lab) if lab is not None else None
        # The class report's plots (about 0.7 s for a class of 32) are drawn beside the gradebook
        # and the feedback pages, each in a forked copy of this process where one can be made
        # (forked.py): after grading, nothing else keeps the other cores busy.
        drawing = [(title, Beside(draw)) for title, draw, _ in
                   class_report.class_plots(results, check_ids=columns, names=shown)]
        gradebook = sink("csv").load()  # the class sink of report/sinks.py
        paths = {"grades": _atomic(out_dir / "grades.csv",
                                   lambda p: gradebook.write_class(results, p, columns, names=names))}
        if feedback:
            from ..report.i18n import resolve

            # The students' pages speak the lab's [feedback] language (the teacher's locale decides nothing).
            language = resolve(None, getattr(lab, "feedback_language", None), {})
            folder = out_dir / "feedback"
            for student, result in results:
                _atomic(folder / f"{student}.json", lambda p: _write_feedback_json(student, names[student], result, p))
                title = f"{lab_id}: {shown[student]}"
                _atomic(folder / f"{student}.html",
                        lambda p: write_html(_with_existing_images(result), p, title=title, lang=language))
            if store.labs() == [lab_id]:  # a folder of several labs shares feedback/: leave the others' files
                _remove_stale_feedback(folder, {student for student, _ in results})
            paths["feedback"] = folder
        drawn = {title: plot.wait() for title, plot in drawing}
        paths["class_report"] = _atomic(
            out_dir / "class-report.html",
            lambda p: write_class_report(results, p, lab=lab_id, check_ids=columns, names=shown, similar=similar,
                                         feedback="feedback" if feedback else None, drawn=drawn))
        paths["database"] = store.path
        return paths
    finally:
        if own:
            store.close()
