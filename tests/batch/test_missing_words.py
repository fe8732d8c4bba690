"""Why a lab file is missing, said where the student reads "the submission has no phong.frag"
(issue 24, item 12), and a database a full disk never let be written is not called damaged."""
from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from grader.classroom.unpack import explain_missing, intake
from grader.io.labs import find_lab
from grader.model.result import SubmissionResult, Verdict
from grader.model.verdicts import VerdictKind

from .classgen import _zip_bytes, reference_files, symlink_entry, write_folder, write_zip
from grader.model.request import GradingRequest

LAB_FILES = ("phong.vert", "phong.frag")


def _missing(result_errors=("phong.frag",)):
    return SubmissionResult(lab="lighting-terms", max_score=13.0, errors=[
        Verdict(VerdictKind.MISSING_FILE, f"the submission has no {f}", file=f) for f in result_errors])


def _said(tmp_path, source) -> str:
    it = intake("s", source, tmp_path / "work", LAB_FILES)
    assert it.ok, it.verdicts
    (verdict,) = explain_missing(_missing(), it.notes).errors
    return verdict.message


def test_a_symlink_fifo_or_folder_named_like_the_file_says_so(tmp_path):
    vert = reference_files()["phong.vert"]
    link = write_folder(tmp_path / "link", {"phong.vert": vert})
    (link / "phong.frag").symlink_to(tmp_path / "elsewhere.frag")
    assert _said(tmp_path / "a", link) == ("the submission has no phong.frag: skipped the symlink 'phong.frag' "
                                           "(symlinks are not followed)")
    fifo = write_folder(tmp_path / "fifo", {"phong.vert": vert})
    os.mkfifo(fifo / "phong.frag")
    assert _said(tmp_path / "b", fifo) == "the submission has no phong.frag: skipped 'phong.frag': not a regular file"
    folder = write_folder(tmp_path / "folder", {"phong.vert": vert})
    (folder / "phong.frag").mkdir()
    assert _said(tmp_path / "c", folder) == ("the submission has no phong.frag: skipped 'phong.frag': it is a folder, "
                                             "not a file")
    zipped = write_zip(tmp_path / "z.zip", [("phong.vert", vert), symlink_entry("phong.frag")])
    assert "skipped the symlink 'phong.frag' in z.zip" in _said(tmp_path / "d", zipped)


def test_zips_the_intake_does_not_open_are_the_reason(tmp_path):
    files = list(reference_files().items())
    innermost = _zip_bytes(files)
    two_deep = write_zip(tmp_path / "deep.zip", [("middle.zip", _zip_bytes([("inner.zip", innermost)]))])
    said = _said(tmp_path / "a", two_deep)
    assert said.startswith("the submission has no phong.frag: none of the lab's files is in the submission: the zip "
                           "'inner.zip' is inside a zip inside the upload"), said
    two = write_zip(tmp_path / "two.zip", [("v1.zip", innermost), ("v2.zip", innermost)])
    said = _said(tmp_path / "b", two)
    assert "which holds 2 zip files ('v1.zip', 'v2.zip'): only one zip inside the upload is unpacked" in said


def test_every_check_of_a_student_without_the_file_says_it_is_missing_not_that_it_did_not_compile(tmp_path, grading):
    folder = write_folder(tmp_path / "s", {"phong.vert": reference_files()["phong.vert"]})
    result = grading.grade(GradingRequest.of(find_lab("lighting-terms")), folder)
    assert [v.id for v in result.errors] == [VerdictKind.MISSING_FILE]
    assert {c.message for c in result.checks} == {"not graded: the submission has no phong.frag"}
    (folder / "phong.frag").mkdir()  # `glgrade check` reads the folder itself: what is there is said
    assert result.errors[0].message == "the submission has no phong.frag"
    again = grading.grade(GradingRequest.of(find_lab("lighting-terms")), folder)
    assert again.errors[0].message == "the submission has no phong.frag file: phong.frag is a folder"


def test_a_database_the_disk_never_let_be_written_is_not_called_damaged(tmp_path):
    """A file-size limit of 8 kB stands in for a disk with 8 kB free (SIGXFSZ ignored: the write fails)."""
    script = ("import resource, signal, sys\n"
              "signal.signal(signal.SIGXFSZ, signal.SIG_IGN)\n"
              "resource.setrlimit(resource.RLIMIT_FSIZE, (8192, 8192))\n"
              "from grader.classroom.store import Store, StoreError\n"
              "try:\n    Store(sys.argv[1]).close()\nexcept StoreError as e:\n    print(e)\n")
    db = tmp_path / "results.sqlite"
    out = subprocess.run([sys.executable, "-c", script, str(db)], capture_output=True, text=True, timeout=60,
                         cwd=Path(__file__).resolve().parents[2])
    said = out.stdout.strip()
    assert said.startswith(f"{db} could not be created (") and "so nothing was graded" in said, out
    assert "backup" not in said and "damaged" not in said
    assert not db.exists()  # nothing half-made left for the next run to call damaged
