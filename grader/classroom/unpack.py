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

Student id = the folder's name or the zip's stem, sanitised the same way (a
name with no Latin letter left becomes ``student-<hash>``); when two entries
give the same id, the later ones (in name order) get ``-2``, ``-3``.
"""
from __future__ import annotations

import hashlib
import os
import re
import shutil
import stat
import unicodedata
import zipfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Iterable, Optional, Sequence

from ..model.result import Verdict
from ..model.verdicts import VerdictKind

BAD_ARCHIVE = VerdictKind.BAD_ARCHIVE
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


class _Reject(Exception):
    """The submission breaks a rule: becomes a bad-archive verdict."""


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


def student_id(name: str) -> str:
    """The student id of a submission entry (folder name or zip stem)."""
    text = decode_name(name)
    if text.lower().endswith(".zip"):
        text = text[:-4]
    sid = safe_component(text, max_len=80).strip(".")
    if not any(ch.isalnum() for ch in sid):  # nothing Latin left (e.g. a name in kanji): keep ids apart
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
            raise _Reject(f"more than {self.limits.max_files} files")
        if declared > self.limits.max_file_bytes:
            raise _Reject(f"{name}: {declared} bytes is over the {_mb(self.limits.max_file_bytes)} limit for one file")
        if self.bytes + declared > self.limits.max_total_bytes:
            raise _Reject(f"more than {_mb(self.limits.max_total_bytes)} uncompressed")

    def copy(self, name: str, src, dst_fd: int) -> None:
        written = 0
        while True:
            chunk = src.read(_CHUNK)
            if not chunk:
                return
            written += len(chunk)
            self.bytes += len(chunk)
            if written > self.limits.max_file_bytes:
                raise _Reject(f"{name}: over the {_mb(self.limits.max_file_bytes)} limit for one file")
            if self.bytes > self.limits.max_total_bytes:
                raise _Reject(f"more than {_mb(self.limits.max_total_bytes)} uncompressed")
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
    try:
        zf = zipfile.ZipFile(archive)
    except (zipfile.BadZipFile, OSError, ValueError, EOFError) as exc:
        raise _Reject(f"{label} is not a readable zip file ({exc})") from None
    with zf:
        infos = zf.infolist()
        if len(infos) > budget.limits.max_entries:
            raise _Reject(f"{label} has {len(infos)} entries (at most {budget.limits.max_entries})")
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
                raise _Reject(f"{label} is encrypted")
            budget.new_file(name, info.file_size)
            parent = _mkdirs(dest, safe[:-1])
            target = parent / safe[-1]
            if target.exists() or target.is_symlink():
                notes.append(f"skipped {name!r} in {label}: another entry has the same (sanitised) name")
                continue
            fd = _create(target)
            try:
                with zf.open(info) as src:
                    budget.copy(name, src, fd)
            except _Reject:
                raise
            except (zipfile.BadZipFile, OSError, EOFError, RuntimeError, NotImplementedError, ValueError) as exc:
                raise _Reject(f"{label}: entry {name!r} could not be extracted ({exc})") from None
            finally:
                os.close(fd)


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
        if target.exists():
            notes.append(f"skipped {where!r}: another file has the same (sanitised) name")
            continue
        if entry.is_dir(follow_symlinks=False):
            target.mkdir()
            _copy_folder(Path(entry.path), target, budget, notes, where, depth + 1)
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


def _dirs_by_depth(root: Path, max_depth: int) -> Iterable[Path]:
    level = [root]
    for _ in range(max_depth + 1):
        nxt = []
        for d in level:
            yield d
            nxt.extend(sorted(p for p in d.iterdir() if p.is_dir() and not p.is_symlink()))
        level = nxt


def _find_root(dest: Path, lab_files: Sequence[str], notes: list[str]) -> tuple[Path, int]:
    """The shallowest folder holding the most of the lab's files, and how many it holds."""
    best, best_n = dest, 0
    for d in _dirs_by_depth(dest, 2):
        n = sum((d / f).is_file() for f in lab_files)
        if n > best_n:
            best, best_n = d, n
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
    zips = [p for p in entries if p.suffix.lower() == ".zip" and p.is_file()]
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
    """Copy or extract ``source`` into ``dest`` (emptied first) and find the lab's files in it."""
    source = Path(source)
    dest = Path(dest)
    if dest.is_symlink() or dest.is_file():
        dest.unlink()
    elif dest.exists():
        shutil.rmtree(dest)
    dest.mkdir(parents=True)
    notes: list[str] = []
    budget = _Budget(limits)
    label = decode_name(source.name)
    try:
        if source.is_symlink():
            raise _Reject(f"{label} is a symlink (not followed)")
        if source.is_dir():
            _copy_folder(source, dest, budget, notes)
        elif source.is_file() and source.suffix.lower() == ".zip":
            _extract_zip(source, dest, budget, notes, label)
        else:
            raise _Reject(f"{label} is neither a folder nor a zip file")
        root, found = _find_root(dest, lab_files, notes)
        if not found:
            inner = _inner_zip(dest)
            if inner is not None:
                unpacked = dest / (safe_component(inner.stem) + ".unzipped")
                unpacked.mkdir()
                _extract_zip(inner, unpacked, budget, notes, decode_name(inner.name))
                notes.append(f"unpacked the zip {inner.relative_to(dest).as_posix()!r} inside the submission")
                root, found = _find_root(unpacked, lab_files, notes)
    except _Reject as exc:
        shutil.rmtree(dest, ignore_errors=True)
        dest.mkdir(parents=True, exist_ok=True)
        message = str(exc) if str(exc).startswith(label) else f"{label}: {exc}"
        return Intake(student, source, None, _source_hash(source), [Verdict(BAD_ARCHIVE, message)], notes)
    return Intake(student, source, root, lab_files_hash(root, lab_files), [], notes)


def discover(submissions_dir: Path, skip: Sequence[Path] = ()) -> list[tuple[str, Path]]:
    """(student id, source) for every folder and zip file in ``submissions_dir``, by name.

    ``skip``: folders that are not submissions even when they sit in
    ``submissions_dir`` (the batch's own output folder).
    """
    submissions_dir = Path(submissions_dir)
    skipped = {Path(p).resolve() for p in skip}
    if not submissions_dir.is_dir():
        from ..model.errors import GraderError

        raise GraderError(f"{submissions_dir}: not a folder of submissions")
    out, seen = [], set()
    for entry in sorted(submissions_dir.iterdir(), key=lambda p: os.fsencode(p.name)):
        name = decode_name(entry.name)
        if name.startswith(".") or name in _JUNK_DIRS or name in _JUNK_FILES:
            continue
        if not (entry.is_dir() or entry.is_symlink() or entry.suffix.lower() == ".zip"):
            continue
        if not entry.is_symlink() and entry.resolve() in skipped:
            continue
        sid, n = student_id(entry.name), 1
        while (sid if n == 1 else f"{sid}-{n}") in seen:
            n += 1
        sid = sid if n == 1 else f"{sid}-{n}"
        seen.add(sid)
        out.append((sid, entry))
    return out


def unpack_all(submissions_dir: Path, work_dir: Path, lab_files: Sequence[str], limits: Limits = Limits(),
               only: Optional[str] = None, skip: Sequence[Path] = ()) -> list[Intake]:
    """Intake of every submission in ``submissions_dir`` (or of student ``only``) into ``work_dir/<student>``."""
    work_dir = Path(work_dir)
    work_dir.mkdir(parents=True, exist_ok=True)
    return [intake(sid, src, work_dir / sid, lab_files, limits)
            for sid, src in discover(submissions_dir, skip) if only is None or sid == only]
