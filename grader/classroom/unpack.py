"""Safe intake of a class's submissions: folders and zip files -> one clean folder per student.

SUBMISSIONS, as an LMS exports it, holds one entry per student: a folder, or a
zip file (possibly nested one level: a zip whose files sit in one folder, or a
folder or zip holding one more zip).  Each is copied or extracted into
``WORK/<student>/`` under these rules, so that nothing a student sends can
reach outside that folder or stall the batch:

- no path traversal: a zip entry with a ``..`` component, an absolute path or a
  drive letter (``C:``) rejects the archive;
- no symlinks: zip entries with symlink mode bits are skipped, symlinks in a
  student's folder are neither followed nor copied, and none is ever created;
  only regular files are copied (no FIFOs or devices);
- caps on the total uncompressed size, the number of files and the size of one
  file, counted on the bytes actually written (a zip's header may lie);
- names are made safe: entries without the UTF-8 flag (0x800) are decoded as
  cp437 (or as UTF-8 when that is what the bytes are, as macOS writes them),
  names that are not UTF-8 on disk are decoded as Latin-1, then every name is
  reduced to ``[A-Za-z0-9._+@-]`` (accents dropped, the rest ``_``).

A problem is never raised: an archive that breaks a rule gives an ``Intake``
with a ``bad-archive`` verdict (the student gets 0 and the message); what was
merely left out (a symlink, a ``__MACOSX`` folder) is listed in ``notes``.

Student id (``student_id``) = a function of the entry's exact name alone, so
that ids never move between runs and two students never share one: a plain
lower-case name is its own id (``alice``), any other is a slug plus ``~`` and a
short hash of the exact name (``José García.zip`` -> ``Jose_Garcia~<hash>``).
The original name travels with the intake (``Intake.name``) into the store and
the exports.
"""
from __future__ import annotations

import errno
import hashlib
import os
import re
import shutil
import stat
import unicodedata
import zipfile
import zlib
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Iterable, Optional, Sequence

from ..model.result import SubmissionResult, Verdict
from ..model.verdicts import VerdictKind

BAD_ARCHIVE = VerdictKind.BAD_ARCHIVE
GRADER_FAILED = VerdictKind.GRADER_FAILED
_ALLOWED = re.compile(r"[^A-Za-z0-9._+@-]+")
_DRIVE = re.compile(r"^[A-Za-z]:")
_JUNK_DIRS = {"__MACOSX", ".git", ".svn", ".idea", ".vscode", "__pycache__"}
_JUNK_FILES = {".DS_Store", "Thumbs.db", "desktop.ini"}
_CHUNK = 1 << 16


@dataclass(frozen=True)
class Limits:
    """What one student's submission may hold once extracted."""

    max_total_bytes: int = 5 * 1024 * 1024
    max_files: int = 200
    max_file_bytes: int = 2 * 1024 * 1024
    max_entries: int = 1000  # zip entries, folders included (a central directory can be huge)
    max_depth: int = 12  # folder nesting


@dataclass
class Intake:
    """One student's submission after intake."""

    student: str
    source: Path
    folder: Optional[Path]  # where the lab's files are; None when the submission was rejected
    files_sha256: str  # combined hash of the lab's files (of the source when rejected)
    verdicts: list[Verdict] = field(default_factory=list)  # bad-archive: nothing is graded
    notes: list[str] = field(default_factory=list)  # what was left out, and why

    @property
    def ok(self) -> bool:
        return self.folder is not None and not self.verdicts

    @property
    def name(self) -> str:
        """The submission's original name, as the LMS exported it (kept in the store and the exports)."""
        return decode_name(self.source.name)


class _Reject(Exception):
    """The submission breaks a rule: becomes a bad-archive verdict.

    ``todo`` is what the student should do about it (one of ``_TODO``), said
    after what is wrong: a message a student cannot act on is half a message.
    """

    def __init__(self, message: str, todo: str = "unreadable"):
        super().__init__(message)
        self.todo = todo


# What a student does about a rejected upload; {files} is the lab's files, {zip_tool} how to make a zip.
_ZIP_TOOL = "a standard zip tool (Compress in the macOS Finder, Send to > Compressed folder in Windows, or zip -r)"
_TODO = {
    "unreadable": "The upload could not be read, so nothing in it was graded: make the zip again with {zip_tool} "
                  "and upload it again.",
    "too-large": "Nothing in it was graded: upload a zip of only the lab's files ({files}), made with {zip_tool}.",
    "ambiguous": "Nothing in it was graded: keep one copy of each of the lab's files ({files}) and upload the zip "
                 "again.",
    "encrypted": "The upload could not be read, so nothing in it was graded: make the zip again without a password "
                 "with {zip_tool} and upload it again.",
    "not-a-zip": "Nothing in it was graded: put the lab's files ({files}) in a zip with {zip_tool} and upload that.",
}
# A submission that is a folder (an LMS export unpacked it) was not zipped by the student in a form we saw.
_FOLDER_TODO = "Nothing in it was graded: upload the lab's files ({files}) again."


def _todo(exc: "_Reject", lab_files: Sequence[str], is_folder: bool) -> str:
    files = ", ".join(lab_files) or "the lab's files"
    text = _FOLDER_TODO if is_folder and exc.todo != "ambiguous" else _TODO[exc.todo]
    return text.format(files=files, zip_tool=_ZIP_TOOL)


# -- names ---------------------------------------------------------------------


def decode_name(name: str | bytes) -> str:
    """A file name from disk as text: UTF-8 when it is, else Latin-1 (never fails)."""
    raw = name if isinstance(name, bytes) else os.fsencode(name)
    try:
        return raw.decode("utf-8")
    except UnicodeDecodeError:
        return raw.decode("latin-1")


def safe_component(name: str, *, max_len: int = 120) -> str:
    """One path component reduced to ``[A-Za-z0-9._+@-]``; never empty, ``.`` or ``..``."""
    text = unicodedata.normalize("NFKD", name).encode("ascii", "ignore").decode("ascii")
    text = _ALLOWED.sub("_", text).strip("_")
    if text.startswith("-"):
        text = "_" + text[1:]
    if len(text) > max_len:
        stem, dot, ext = text.rpartition(".")
        text = (stem[: max_len - len(ext) - 1] + "." + ext) if dot and len(ext) < 16 else text[:max_len]
    if text.strip(".") == "":
        text = "_" * max(1, len(text))
    return text


_PLAIN_ID = re.compile(r"^[a-z0-9][a-z0-9._+@-]{0,63}$")
# names Windows keeps for devices: a feedback file "con.html" could not be opened there
_RESERVED = {"con", "prn", "aux", "nul", *(f"com{i}" for i in range(10)), *(f"lpt{i}" for i in range(10))}
HASH_MARK = "~"  # never produced by safe_component, so a hashed id never equals a plain one


def submission_stem(name: str | bytes) -> str:
    """The name of a submission entry as text, without a trailing ``.zip``."""
    text = decode_name(name)
    return text[:-4] if text.lower().endswith(".zip") else text


# What a learning platform's export adds to a student's name, so that it can be taken off for
# the name a person reads: Moodle's "<name>_<participant id>_assignsubmission_<plugin>_" folders.
_EXPORT_SUFFIXES = (re.compile(r"_\d+_assignsubmission_[a-z]+_?$"),)


def display_name(name: str | bytes) -> str:
    """The student's name as the class report and the feedback's title show it, from the
    submission's original name: ``José García.zip`` -> ``José García``; Moodle's
    ``Ana Nováková_1234_assignsubmission_file_`` -> ``Ana Nováková``; underscores between
    words read as spaces (``ana_novakova`` -> ``ana novakova``).  Composed (NFC), so a name
    a Mac decomposed reads and sorts as the same name; characters that do not print (a
    hostile name's control codes) become spaces.  The id stays what files and the CSV use.
    """
    text = unicodedata.normalize("NFC", submission_stem(name))
    for suffix in _EXPORT_SUFFIXES:
        text = suffix.sub("", text)
    text = "".join(ch if ch.isprintable() else " " for ch in text).replace("_", " ")
    return " ".join(text.split())


def _name_hash(name: str | bytes, digits: int) -> str:
    raw = name if isinstance(name, bytes) else os.fsencode(name)
    return hashlib.sha256(raw).hexdigest()[:digits]


def student_id(name: str | bytes, digits: int = 8, *, plain: bool = True) -> str:
    """The student id of a submission entry (a folder's or a zip's exact name).

    It depends on that name alone, so ids never move between runs when other
    students join or leave, and two names never share one:

    - a name already plain (lower-case ``a-z 0-9 . _ + @ -``, at most 64 characters,
      ``.zip`` aside) is its own id: ``alice``, ``s12345.zip`` -> ``s12345``;
    - any other name is a readable slug plus ``~`` and the first ``digits`` hex
      digits of the SHA-256 of its exact bytes: ``José García.zip`` ->
      ``Jose_Garcia~<8 hex>``, ``Jose Garcia.zip`` -> ``Jose_Garcia~<8 other hex>``.

    Plain ids are lower case, so ids differ also on a case-insensitive disk.
    """
    stem = submission_stem(name)
    if plain and _PLAIN_ID.match(stem) and not stem.endswith(".") and stem.split(".")[0] not in _RESERVED:
        return stem
    slug = safe_component(stem, max_len=48).strip("._")
    return (slug if any(ch.isalnum() for ch in slug) else "student") + HASH_MARK + _name_hash(name, digits)


def legacy_student_id(name: str | bytes) -> str:
    """The id glgrade gave this name before ids carried a hash (for moving old databases over)."""
    text = submission_stem(name)
    sid = safe_component(text, max_len=80).strip(".")
    if not any(ch.isalnum() for ch in sid):
        sid = "student-" + hashlib.sha256(text.encode("utf-8", "surrogateescape")).hexdigest()[:8]
    return sid


def _zip_entry_name(info: zipfile.ZipInfo) -> str:
    name = info.filename
    if not info.flag_bits & 0x800:  # zipfile decoded it as cp437
        try:
            raw = name.encode("cp437")
        except UnicodeEncodeError:
            return name
        try:
            return raw.decode("utf-8")  # macOS and many tools write UTF-8 without the flag
        except UnicodeDecodeError:
            return name
    return name


def _entry_parts(name: str) -> list[str]:
    """A zip entry's path as safe components; raises _Reject for traversal or absolute paths."""
    if "\x00" in name:
        raise _Reject(f"entry {name!r} has a NUL byte in its name")
    path = name.replace("\\", "/")
    if path.startswith("/") or _DRIVE.match(path):
        raise _Reject(f"entry {name!r} has an absolute path")
    parts = [p for p in path.split("/") if p not in ("", ".")]
    if any(p == ".." for p in parts):
        raise _Reject(f"entry {name!r} points outside the submission (..)")
    return parts


def _is_junk(parts: Sequence[str]) -> bool:
    return any(p in _JUNK_DIRS for p in parts[:-1]) or (bool(parts) and (parts[-1] in _JUNK_FILES or parts[-1] in _JUNK_DIRS))


# -- copying within the caps ------------------------------------------------------


class _Budget:
    def __init__(self, limits: Limits):
        self.limits = limits
        self.bytes = 0
        self.files = 0

    def new_file(self, name: str, declared: int = 0) -> None:
        self.files += 1
        if self.files > self.limits.max_files:
            raise _Reject(f"more than {self.limits.max_files} files", "too-large")
        if declared > self.limits.max_file_bytes:
            raise _Reject(f"{name}: {declared} bytes is over the {_mb(self.limits.max_file_bytes)} limit for one file",
                          "too-large")
        if self.bytes + declared > self.limits.max_total_bytes:
            raise _Reject(f"more than {_mb(self.limits.max_total_bytes)} uncompressed", "too-large")

    def copy(self, name: str, src, dst_fd: int) -> None:
        written = 0
        while True:
            chunk = src.read(_CHUNK)
            if not chunk:
                return
            written += len(chunk)
            self.bytes += len(chunk)
            if written > self.limits.max_file_bytes:
                raise _Reject(f"{name}: over the {_mb(self.limits.max_file_bytes)} limit for one file", "too-large")
            if self.bytes > self.limits.max_total_bytes:
                raise _Reject(f"more than {_mb(self.limits.max_total_bytes)} uncompressed", "too-large")
            view = memoryview(chunk)
            while view:
                n = os.write(dst_fd, view)
                view = view[n:]


def _mb(n: int) -> str:
    return f"{n / (1024 * 1024):g} MB"


def _create(target: Path) -> int:
    """A new regular file; refuses to follow or replace anything already there."""
    flags = os.O_WRONLY | os.O_CREAT | os.O_EXCL | getattr(os, "O_NOFOLLOW", 0) | getattr(os, "O_BINARY", 0)
    return os.open(target, flags, 0o644)


def _mkdirs(root: Path, parts: Sequence[str]) -> Path:
    path = root
    for p in parts:
        path = path / p
        if path.is_symlink() or (path.exists() and not path.is_dir()):
            raise _Reject(f"{'/'.join(parts)}: a file and a folder have the same name")
        path.mkdir(exist_ok=True)
    return path


def _extract_zip(archive: Path, dest: Path, budget: _Budget, notes: list[str], label: str) -> None:
    """Extract ``archive`` (named ``label`` in messages) into ``dest``; every refusal names the zip."""
    try:
        _extract_entries(archive, dest, budget, notes, label)
    except _Reject as exc:
        if not str(exc).startswith(label):
            raise _Reject(f"{label}: {exc}", exc.todo) from None
        raise


def _extract_entries(archive: Path, dest: Path, budget: _Budget, notes: list[str], label: str) -> None:
    try:
        zf = zipfile.ZipFile(archive)
    except Exception as exc:  # noqa: BLE001 - BadZipFile, NotImplementedError ("zip file version 9.9"), ...
        raise _Reject(f"{label} is not a readable zip file ({_reason(exc)})") from None
    written: dict[Path, tuple[str, int, int]] = {}  # target -> (entry name, CRC, size): a second one is ambiguous
    with zf:
        infos = zf.infolist()
        if len(infos) > budget.limits.max_entries:
            raise _Reject(f"{label} has {len(infos)} entries (at most {budget.limits.max_entries})", "too-large")
        for info in infos:
            name = _zip_entry_name(info)
            parts = _entry_parts(name)
            if not parts or _is_junk(parts):
                continue
            if len(parts) > budget.limits.max_depth:
                raise _Reject(f"entry {name!r} is nested too deeply")
            mode = info.external_attr >> 16
            if stat.S_ISLNK(mode):
                notes.append(f"skipped the symlink {name!r} in {label} (symlinks are not followed)")
                continue
            safe = [safe_component(p) for p in parts]
            if info.is_dir():
                _mkdirs(dest, safe)
                continue
            if stat.S_IFMT(mode) not in (0, stat.S_IFREG):
                notes.append(f"skipped {name!r} in {label}: not a regular file")
                continue
            if info.flag_bits & 0x1:
                raise _Reject(f"{label} is encrypted", "encrypted")
            budget.new_file(name, info.file_size)
            parent = _mkdirs(dest, safe[:-1])
            target = parent / safe[-1]
            if target.exists() or target.is_symlink():
                first = written.get(target)
                if first is None or (first[1], first[2]) != (info.CRC, info.file_size):
                    raise _Reject(_ambiguous(first[0] if first else "/".join(safe), name,
                                             target.relative_to(dest).as_posix()), "ambiguous")
                notes.append(f"skipped {name!r} in {label}: the same file as {first[0]!r}")
                continue
            written[target] = (name, info.CRC, info.file_size)
            fd = _create(target)
            try:
                with zf.open(info) as src:
                    budget.copy(name, src, fd)
            except _Reject:
                raise
            except OSError as exc:
                if exc.errno in _SERVER_ERRNOS:
                    raise  # the grading machine's disk, not the student's zip
                raise _Reject(f"{label}: entry {name!r} could not be extracted ({_reason(exc)})") from None
            except Exception as exc:  # noqa: BLE001 - zlib.error, NotImplementedError, ...: a damaged or odd zip
                raise _Reject(f"{label}: entry {name!r} could not be extracted ({_reason(exc)})") from None
            finally:
                os.close(fd)


def _ambiguous(first: Optional[str], second: str, target: str) -> str:
    """Why two entries that become one file reject the submission (unzip would keep the last, we the first)."""
    who = f"{first!r} and {second!r} are" if first else f"{second!r} and another file are"
    return f"{who} both {target!r} with different contents, so which one to grade is ambiguous"


def _same_bytes(a: Path, b: Path, limit: int) -> bool:
    try:
        if a.stat().st_size != b.stat().st_size or a.stat().st_size > limit:
            return False
        return a.read_bytes() == b.read_bytes()
    except OSError:
        return False


def _copy_folder(src: Path, dest: Path, budget: _Budget, notes: list[str], rel: str = "", depth: int = 0) -> None:
    if depth > budget.limits.max_depth:
        raise _Reject(f"{rel or src.name}: folders nested too deeply")
    try:
        entries = sorted(os.scandir(src), key=lambda e: os.fsencode(e.name))
    except OSError as exc:
        raise _Reject(f"{rel or src.name}: cannot be read ({exc.strerror})") from None
    for entry in entries:
        shown = decode_name(entry.name)
        where = f"{rel}/{shown}" if rel else shown
        if shown in _JUNK_DIRS or shown in _JUNK_FILES:
            continue
        if entry.is_symlink():
            notes.append(f"skipped the symlink {where!r} (symlinks are not followed)")
            continue
        safe = safe_component(shown)
        target = dest / safe
        if entry.is_dir(follow_symlinks=False):
            if target.exists() and not target.is_dir():
                raise _Reject(f"{where}: a file and a folder have the same name")
            target.mkdir(exist_ok=True)  # "My Lab" and "My_Lab" merge; their files must not clash
            _copy_folder(Path(entry.path), target, budget, notes, where, depth + 1)
            continue
        if target.exists():
            if not (entry.is_file(follow_symlinks=False) and target.is_file()
                    and _same_bytes(Path(entry.path), target, budget.limits.max_file_bytes)):
                raise _Reject(_ambiguous(None, where, (f"{rel}/" if rel else "") + safe), "ambiguous")
            notes.append(f"skipped {where!r}: the same file as another one named {safe!r} once made safe")
            continue
        elif entry.is_file(follow_symlinks=False):
            budget.new_file(where, entry.stat(follow_symlinks=False).st_size)
            flags = os.O_RDONLY | getattr(os, "O_NOFOLLOW", 0) | getattr(os, "O_NONBLOCK", 0)
            try:
                in_fd = os.open(entry.path, flags)
            except OSError as exc:
                notes.append(f"skipped {where!r}: cannot be read ({exc.strerror})")
                continue
            with os.fdopen(in_fd, "rb") as fin:
                if not stat.S_ISREG(os.fstat(fin.fileno()).st_mode):
                    notes.append(f"skipped {where!r}: not a regular file")
                    continue
                fd = _create(target)
                try:
                    budget.copy(where, fin, fd)
                finally:
                    os.close(fd)
        else:
            notes.append(f"skipped {where!r}: not a regular file")


# -- finding the lab's files ------------------------------------------------------


def _levels(root: Path, max_depth: int) -> Iterable[list[Path]]:
    """The folders under ``root`` level by level (root first), by name, symlinks not followed."""
    level = [root]
    for _ in range(max_depth + 1):
        yield level
        level = [p for d in level for p in sorted(d.iterdir()) if p.is_dir() and not p.is_symlink()]


def _find_root(dest: Path, lab_files: Sequence[str], notes: list[str]) -> tuple[Path, int]:
    """The shallowest folder holding the most of the lab's files, and how many it holds.

    Two folders at that depth holding as many of the lab's files, different
    ones (``v1/phong.frag`` and ``v2/phong.frag``), are ambiguous: rejected.
    """
    best, best_n = dest, 0
    for level in _levels(dest, 2):
        counts = [(d, sum((d / f).is_file() for f in lab_files)) for d in level]
        n = max((c for _, c in counts), default=0)
        if n <= best_n:
            continue
        tied = [d for d, c in counts if c == n]
        if len(tied) > 1 and len({lab_files_hash(d, lab_files) for d in tied}) > 1:
            names = ", ".join(repr(d.relative_to(dest).as_posix() + "/") for d in tied)
            raise _Reject(f"the lab's files are in {len(tied)} folders ({names}) with different contents, so which "
                          "to grade is ambiguous", "ambiguous")
        best, best_n = tied[0], n
        if n == len(lab_files):
            break
    if best != dest and best_n:
        notes.append(f"the lab's files were found in the folder {best.relative_to(dest).as_posix()!r}")
    return best, best_n


def _inner_zip(dest: Path) -> Optional[Path]:
    """The one zip in ``dest`` (or in its only folder), if that is all there is."""
    entries = [p for p in dest.iterdir()]
    if len(entries) == 1 and entries[0].is_dir():
        entries = list(entries[0].iterdir())
    zips = [p for p in entries if p.name.lower().endswith(".zip") and p.is_file()]
    return zips[0] if len(zips) == 1 else None


def lab_files_hash(folder: Optional[Path], lab_files: Sequence[str]) -> str:
    """One SHA-256 over the lab's files in ``folder`` (name, then content hash; "-" when missing)."""
    h = hashlib.sha256()
    for name in sorted(lab_files):
        path = Path(folder) / name if folder is not None else None
        digest = hashlib.sha256(path.read_bytes()).hexdigest() if path is not None and path.is_file() else "-"
        h.update(f"{name}\0{digest}\n".encode())
    return h.hexdigest()


def _source_hash(source: Path) -> str:
    """A cheap fingerprint of a rejected source (names, sizes, times), so a new upload is noticed."""
    h = hashlib.sha256(b"rejected\n")
    try:
        paths = [source] if not source.is_dir() or source.is_symlink() else [source, *sorted(source.rglob("*"))[:10000]]
        for p in paths:
            st = p.lstat()
            h.update(f"{os.fsencode(str(p.relative_to(source.parent)))!r}\0{st.st_size}\0{st.st_mtime_ns}\n".encode())
    except OSError:
        pass
    return h.hexdigest()


# -- intake -----------------------------------------------------------------------


def intake(student: str, source: Path, dest: Path, lab_files: Sequence[str], limits: Limits = Limits()) -> Intake:
    """Copy or extract ``source`` into ``dest`` (emptied first) and find the lab's files in it.

    Never raises: whatever goes wrong with this one submission becomes its
    verdict, so that one student's broken zip cannot stop a class.
    """
    source = Path(source)
    dest = Path(dest)
    notes: list[str] = []
    label = decode_name(source.name)
    try:
        _empty(dest)
        budget = _Budget(limits)
        if source.is_symlink():
            raise _Reject(f"{label} is a symlink (not followed)")
        if source.is_dir():
            _copy_folder(source, dest, budget, notes)
        elif source.is_file() and source.name.lower().endswith(".zip"):
            _extract_zip(source, dest, budget, notes, label)
        elif source.name.lower().endswith(_OTHER_ARCHIVES):
            raise _Reject(f"{label} is not a zip file; only zip files and folders are accepted", "not-a-zip")
        else:
            raise _Reject(f"{label} is neither a folder nor a zip file", "not-a-zip")
        root, found = _find_root(dest, lab_files, notes)
        if not found:
            inner = _inner_zip(dest)
            if inner is not None:
                unpacked = dest / (safe_component(inner.stem) + ".unzipped")
                unpacked.mkdir()
                _extract_zip(inner, unpacked, budget, notes, decode_name(inner.name))
                notes.append(f"unpacked the zip {inner.relative_to(dest).as_posix()!r} inside the submission")
                root, found = _find_root(unpacked, lab_files, notes)
                if not found and _why_none(unpacked):
                    notes.append(_why_none(unpacked))
            elif _why_none(dest):
                notes.append(_why_none(dest))
        for name in lab_files:  # a folder under a lab file's name: copied as a folder, and no file
            if (root / name).is_dir():
                notes.append(f"skipped {name!r}: it is a folder, not a file")
        return Intake(student, source, root, lab_files_hash(root, lab_files), [], notes)
    except Exception as exc:  # noqa: BLE001 - every failure of one submission is that submission's verdict
        verdict = _intake_verdict(exc, label, (source.parent, dest), lab_files,
                                  source.is_dir() and not source.is_symlink())
    _empty(dest, missing_ok=True)
    return Intake(student, source, None, _source_hash(source), [verdict], notes)


def _empty(dest: Path, missing_ok: bool = False) -> None:
    """``dest`` as an empty folder (whatever was there before is removed, never followed)."""
    try:
        if dest.is_symlink() or dest.is_file():
            dest.unlink()
        elif dest.exists():
            shutil.rmtree(dest)
        dest.mkdir(parents=True)
    except OSError:
        if not missing_ok:
            raise


# Errors of this machine, not of the submission: the batch grades the student again next run.
_SERVER_ERRNOS = {errno.ENOSPC, errno.EDQUOT, errno.EROFS, errno.EMFILE, errno.ENFILE, errno.ENOMEM,
                  errno.EFBIG}  # EFBIG: this process's file-size limit (the submission's own caps are Limits)


def _intake_verdict(exc: BaseException, label: str, server_paths: Sequence[Path], lab_files: Sequence[str] = (),
                    is_folder: bool = False) -> Verdict:
    """The verdict of a submission whose intake raised ``exc``: what is wrong, then what to do; no server path."""
    if isinstance(exc, _Reject):
        message = str(exc) if str(exc).startswith(label) else f"{label}: {exc}"
        message = f"{message.rstrip('.')}. {_todo(exc, lab_files, is_folder)}"
        return Verdict(BAD_ARCHIVE, _without_paths(message, server_paths))
    if isinstance(exc, MemoryError) or (isinstance(exc, OSError) and exc.errno in _SERVER_ERRNOS):
        reason = exc.strerror if isinstance(exc, OSError) and exc.strerror else type(exc).__name__
        return Verdict(GRADER_FAILED, f"{label} could not be unpacked on the grading machine ({reason}); "
                                      "it is not the submission's fault and it is graded again on the next run")
    message = f"{label} could not be unpacked ({_reason(exc)}). {_todo(_Reject(''), lab_files, is_folder)}"
    return Verdict(BAD_ARCHIVE, _without_paths(message, server_paths))


_SKIPPED = re.compile(r"^skipped (?:the symlink )?(?P<q>['\"])(?P<name>.*?)(?P=q)")
_NO_LAB_FILES = "none of the lab's files is in the submission"  # the start of _why_none's notes


def explain_missing(result: SubmissionResult, notes: Sequence[str]) -> SubmissionResult:
    """``result`` with each ``missing-file`` verdict saying why, where the intake knows: the file
    was in the upload but left out (a symlink, a FIFO or device, a folder of that name), or
    the lab's files were in no place the intake looks (zips inside zips).  The notes alone
    used to carry it, after a bare "the submission has no phong.frag"."""
    by_file: dict[str, str] = {}
    for note in notes:
        m = _SKIPPED.match(note)
        if m:
            by_file.setdefault(m.group("name").rsplit("/", 1)[-1], note)
    general = next((n for n in notes if n.startswith(_NO_LAB_FILES)), None)
    errors, changed = [], False
    for v in result.errors:
        why = by_file.get(v.file or "") or general
        if v.id == VerdictKind.MISSING_FILE and why:
            v, changed = replace(v, message=f"{v.message}: {why}"), True
        errors.append(v)
    return replace(result, errors=errors) if changed else result


def _why_none(dest: Path) -> Optional[str]:
    """Why no lab file was found when zips were there that the intake does not open (it opens
    one zip inside the upload, in it or in its only folder, and nothing deeper)."""
    zips = sorted(p.relative_to(dest).as_posix() for p in dest.rglob("*")
                  if p.name.lower().endswith(".zip") and p.is_file() and not p.is_symlink())
    if not zips:
        return None
    listed = ", ".join(repr(z) for z in zips[:5]) + (" ..." if len(zips) > 5 else "")
    if len(zips) > 1:
        return (f"{_NO_LAB_FILES}, which holds {len(zips)} zip files ({listed}): only one zip inside the upload "
                "is unpacked, so put the lab's files in the upload itself, or in a single zip")
    return (f"{_NO_LAB_FILES}: the zip {listed} is inside a zip inside the upload, and only one level of zip "
            "inside the upload is unpacked; upload the lab's files, or one zip of them")


def without_server_paths(result: SubmissionResult, folders: Sequence[Path]) -> SubmissionResult:
    """``result`` with the grading machine's folders taken out of every sentence a student reads.

    A path inside one of ``folders`` (the submission's copy) is shown relative to it
    (``phong.frag``), the folder itself as "the submission"; so the feedback never
    reveals where the server keeps its files, whichever layer wrote the sentence.
    """
    roots = _absolute_roots(folders)

    def clean(text: str) -> str:
        for r in roots:
            text = text.replace(r + os.sep, "").replace(r, "the submission")
        return text

    if not any(r in text for r in roots for text in _sentences(result)):
        return result
    return replace(result,
                   errors=[replace(v, message=clean(v.message), file=clean(v.file) if v.file else v.file)
                           for v in result.errors],
                   checks=[replace(c, message=clean(c.message)) for c in result.checks],
                   skipped=[clean(t) for t in result.skipped])


def _sentences(result: SubmissionResult) -> Iterable[str]:
    yield from (v.message for v in result.errors)
    yield from (v.file for v in result.errors if v.file)
    yield from (c.message for c in result.checks)
    yield from result.skipped


def _reason(exc: BaseException) -> str:
    """Why reading a submission failed, in words and without the exception's paths."""
    if isinstance(exc, OSError) and not isinstance(exc, zipfile.BadZipFile):
        return exc.strerror or type(exc).__name__
    if isinstance(exc, NotImplementedError):
        return f"it uses a zip feature this grader cannot read: {exc or 'unsupported'}"
    if isinstance(exc, zlib.error):
        return f"its compressed data is damaged: {exc}"
    if isinstance(exc, zipfile.BadZipFile):
        return str(exc) or "not a zip file"
    return f"{type(exc).__name__}: {exc}" if str(exc) else type(exc).__name__


def _without_paths(text: str, paths: Sequence[Path]) -> str:
    """``text`` with the grading machine's folders left out (students see only their own names)."""
    for p in _absolute_roots(paths):
        text = text.replace(p + os.sep, "").replace(p, "<submission>")
    return text


def _absolute_roots(paths: Sequence[Path]) -> list[str]:
    """The absolute spellings of ``paths`` (as given and resolved), longest first; never "/" or a bare word,
    which would also match inside ordinary words."""
    roots = {str(Path(p)) for p in paths if Path(p).is_absolute()} | {str(Path(p).resolve()) for p in paths}
    return sorted((r for r in roots if r != os.sep and len(Path(r).parts) > 1), key=len, reverse=True)


# other archive formats: a student's submission in the wrong format, not a stray file
_OTHER_ARCHIVES = (".rar", ".7z", ".tar", ".tgz", ".tar.gz", ".gz", ".bz2", ".xz", ".zst", ".zipx")


def discover(submissions_dir: Path, skip: Sequence[Path] = (),
             ignored: Optional[list[tuple[str, str]]] = None) -> list[tuple[str, Path]]:
    """(student id, source) for every submission in ``submissions_dir``, by name.

    A submission is a folder, a zip, or an archive of another format (which
    intake turns into a bad-archive verdict). Zips are taken whatever their
    name, ``...zip`` and ``.zip`` included. What is left out (junk, dot
    folders, other files) is appended to ``ignored`` as (name, why), so that
    nothing disappears unsaid. ``skip``: folders that are not submissions.

    Two entries can only share an id when a folder ``x`` sits beside ``x.zip``
    (or in the 1-in-4-billion case of equal short hashes): the folder keeps the
    id, the zip gets its name's longer hash; either way the id is a function of
    the names that share it, never of the rest of the class.
    """
    submissions_dir = Path(submissions_dir)
    skipped = {Path(p).resolve() for p in skip}
    ignored = [] if ignored is None else ignored
    if not submissions_dir.is_dir():
        from ..model.errors import GraderError

        raise GraderError(f"{submissions_dir}: not a folder of submissions")
    found: list[tuple[str, Path]] = []
    for entry in sorted(submissions_dir.iterdir(), key=lambda p: os.fsencode(p.name)):
        name = decode_name(entry.name)
        lower = name.lower()
        is_zip = lower.endswith(".zip") and not entry.is_dir()
        if name in _JUNK_DIRS or name in _JUNK_FILES or name.startswith("._"):
            ignored.append((name, "system junk"))
            continue
        if not entry.is_symlink() and entry.resolve() in skipped:
            continue
        if name.startswith(".") and not is_zip:
            ignored.append((name, "a hidden (dot) entry, not a folder or zip of a student"))
            continue
        if not (entry.is_dir() or entry.is_symlink() or is_zip or lower.endswith(_OTHER_ARCHIVES)):
            ignored.append((name, "neither a folder nor a zip (not a submission)"))
            continue
        found.append((student_id(entry.name), entry))
    by_id: dict[str, list[Path]] = {}
    for sid, entry in found:
        by_id.setdefault(sid, []).append(entry)
    out = []
    for sid, entry in found:
        group = sorted(by_id[sid], key=lambda p: (p.is_file(), os.fsencode(p.name)))
        if group[0] != entry:
            sid = student_id(entry.name, digits=16 + 8 * group.index(entry), plain=False)
        out.append((sid, entry))
    return out


def find_student(entries: Sequence[tuple[str, Path]], wanted: str) -> list[tuple[str, Path]]:
    """The entries ``--only wanted`` means: by id, by exact name, or by name without ``.zip``."""
    return [(sid, p) for sid, p in entries
            if wanted in (sid, decode_name(p.name), submission_stem(p.name))]


def unpack_all(submissions_dir: Path, work_dir: Path, lab_files: Sequence[str], limits: Limits = Limits(),
               only: Optional[str] = None, skip: Sequence[Path] = (),
               ignored: Optional[list[tuple[str, str]]] = None) -> list[Intake]:
    """Intake of every submission in ``submissions_dir`` (or of student ``only``) into ``work_dir/<student>``.

    ``only``: a student id or a submission's name (see ``find_student``).
    """
    entries = discover(submissions_dir, skip, ignored)
    if only is not None:
        entries = find_student(entries, only)
    return intake_all(entries, work_dir, lab_files, limits)


def intake_all(entries: Sequence[tuple[str, Path]], work_dir: Path, lab_files: Sequence[str],
               limits: Limits = Limits()) -> list[Intake]:
    """Intake of each (student id, source) of ``discover`` into ``work_dir/<student>``."""
    work_dir = Path(work_dir)
    work_dir.mkdir(parents=True, exist_ok=True)
    return [_intake_or_verdict(sid, src, work_dir / sid, lab_files, limits) for sid, src in entries]


def _intake_or_verdict(student: str, source: Path, dest: Path, lab_files: Sequence[str], limits: Limits) -> Intake:
    """``intake``, and should it ever raise, a grader-failed verdict for this student alone (retried next run)."""
    try:
        return intake(student, source, dest, lab_files, limits)
    except Exception as exc:  # noqa: BLE001 - a bug here must not cost the rest of the class its grades
        message = f"{decode_name(source.name)} could not be taken in ({type(exc).__name__}); graded again next run"
        return Intake(student, source, None, _source_hash(source), [Verdict(GRADER_FAILED, message)], [])
