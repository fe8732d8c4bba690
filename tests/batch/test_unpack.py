"""Intake of submissions: nothing escapes the student's folder, caps hold, names are made safe."""
from __future__ import annotations

import json
import os
import re
import struct
import unicodedata
import time
import zipfile
from pathlib import Path

import pytest

from grader.classroom.unpack import (BAD_ARCHIVE, Limits, discover, find_student, intake, lab_files_hash,
                                    safe_component, student_id, unpack_all)

from .classgen import (flipped_deflate_zip, huge_zip, reference_files, symlink_entry, version_needed_zip, write_folder,
                       write_zip)

FILES = ("phong.vert", "phong.frag")


def _no_symlinks(folder: Path) -> None:
    for dirpath, dirnames, filenames in os.walk(folder):
        for name in dirnames + filenames:
            assert not os.path.islink(os.path.join(dirpath, name)), os.path.join(dirpath, name)


def _files(folder: Path) -> list[str]:
    return sorted(p.relative_to(folder).as_posix() for p in folder.rglob("*") if p.is_file())


@pytest.mark.parametrize("name", [
    "../evil.txt", "a/../../evil.txt", "..\\evil.txt", "/tmp/evil.txt", "\\\\server\\share\\evil.txt",
    "C:/Windows/evil.txt", "C:\\Windows\\evil.txt", "c:evil.txt",
])
def test_traversal_and_absolute_entries_reject_the_archive(tmp_path, name):
    archive = write_zip(tmp_path / "in" / "mallory.zip", [*reference_files().items(), (name, "escaped")])
    dest = tmp_path / "work" / "mallory"
    it = intake("mallory", archive, dest, FILES)
    assert not it.ok and it.folder is None
    (verdict,) = it.verdicts
    assert verdict.id == BAD_ARCHIVE and "mallory.zip" in verdict.message
    assert list(dest.iterdir()) == [], "a rejected archive leaves nothing behind"
    assert not any(p.name == "evil.txt" for p in tmp_path.rglob("*"))
    assert not Path("/tmp/evil.txt").exists()


def test_symlink_entries_in_a_zip_are_skipped_not_created(tmp_path):
    archive = write_zip(tmp_path / "linky.zip", [*reference_files().items(), symlink_entry("passwd"),
                                                  symlink_entry("sub/phong.frag", "../../../etc/passwd")])
    it = intake("linky", archive, tmp_path / "work", FILES)
    assert it.ok and it.folder == tmp_path / "work"
    assert _files(it.folder) == ["phong.frag", "phong.vert"]
    _no_symlinks(tmp_path / "work")
    assert sum("symlink" in n for n in it.notes) == 2


def test_symlinks_in_a_student_folder_are_not_followed(tmp_path):
    secret = tmp_path / "secret"
    secret.mkdir()
    (secret / "phong.frag").write_text("the teacher's solution")
    student = write_folder(tmp_path / "sub" / "eve", {"phong.vert": reference_files()["phong.vert"]})
    (student / "phong.frag").symlink_to(secret / "phong.frag")
    (student / "everything").symlink_to(secret, target_is_directory=True)
    it = intake("eve", student, tmp_path / "work" / "eve", FILES)
    assert _files(tmp_path / "work" / "eve") == ["phong.vert"]
    _no_symlinks(tmp_path / "work")
    assert len([n for n in it.notes if "symlink" in n]) == 2
    assert it.files_sha256 == lab_files_hash(it.folder, FILES)  # the missing file is part of the hash


def test_a_symlinked_submission_is_rejected(tmp_path):
    real = write_folder(tmp_path / "elsewhere", reference_files())
    subs = tmp_path / "subs"
    subs.mkdir()
    (subs / "sneaky").symlink_to(real, target_is_directory=True)
    (it,) = unpack_all(subs, tmp_path / "work", FILES)
    assert it.student == "sneaky" and [v.id for v in it.verdicts] == [BAD_ARCHIVE]


def test_fifo_in_a_student_folder_is_skipped(tmp_path):
    student = write_folder(tmp_path / "f", reference_files())
    os.mkfifo(student / "pipe")
    it = intake("f", student, tmp_path / "work", FILES)
    assert it.ok and _files(it.folder) == ["phong.frag", "phong.vert"]
    assert any("not a regular file" in n for n in it.notes)


def test_zip_whose_only_entry_is_a_folder(tmp_path):
    archive = write_zip(tmp_path / "nested.zip", [(f"My Lab 3/{n}", t) for n, t in reference_files().items()])
    it = intake("nested", archive, tmp_path / "work", FILES)
    assert it.ok and it.folder == tmp_path / "work" / "My_Lab_3"
    assert (it.folder / "phong.frag").read_text() == reference_files()["phong.frag"]


@pytest.mark.parametrize("outer", ["folder", "zip"])
def test_one_zip_inside_a_folder_or_a_zip_is_unpacked(tmp_path, outer):
    inner = write_zip(tmp_path / "inner" / "submission.zip", list(reference_files().items()))
    if outer == "folder":
        source = tmp_path / "subs" / "parcel"
        source.mkdir(parents=True)
        (source / "submission.zip").write_bytes(inner.read_bytes())
    else:
        source = write_zip(tmp_path / "subs" / "parcel.zip", [("parcel/submission.zip", inner.read_bytes())])
    it = intake("parcel", source, tmp_path / "work", FILES)
    assert it.ok, it.verdicts
    assert (it.folder / "phong.vert").is_file() and (it.folder / "phong.frag").is_file()
    assert any("unpacked the zip" in n for n in it.notes)


def test_only_one_level_of_nesting(tmp_path):
    inner = write_zip(tmp_path / "a.zip", list(reference_files().items()))
    middle = write_zip(tmp_path / "b.zip", [("a.zip", inner.read_bytes())])
    outer = write_zip(tmp_path / "c.zip", [("b.zip", middle.read_bytes())])
    it = intake("c", outer, tmp_path / "work", FILES)
    assert it.ok and not (it.folder / "phong.frag").exists()  # graded as missing files, not unpacked forever


def test_huge_file_is_rejected_without_writing_it(tmp_path):
    archive = huge_zip(tmp_path / "hugo.zip", mb=50)
    assert archive.stat().st_size < 1024 * 1024
    t0 = time.monotonic()
    it = intake("hugo", archive, tmp_path / "work", FILES)
    assert time.monotonic() - t0 < 5
    assert [v.id for v in it.verdicts] == [BAD_ARCHIVE]
    assert "zeros.bin" in it.verdicts[0].message and "MB" in it.verdicts[0].message
    assert sum(p.stat().st_size for p in (tmp_path / "work").rglob("*") if p.is_file()) == 0


def test_header_that_lies_about_the_size_is_caught(tmp_path):
    import struct

    archive = tmp_path / "liar.zip"
    with zipfile.ZipFile(archive, "w", zipfile.ZIP_DEFLATED) as zf:
        for name, text in reference_files().items():
            zf.writestr(name, text)
        zf.writestr("zeros.bin", bytes(3 * 1024**2))
    data = bytearray(archive.read_bytes())
    with zipfile.ZipFile(archive) as zf:
        info = zf.getinfo("zeros.bin")
    local = info.header_offset
    central = data.index(b"PK\x01\x02")
    while data[central + 46:central + 46 + 9] != b"zeros.bin":
        central = data.index(b"PK\x01\x02", central + 4)
    struct.pack_into("<I", data, local + 22, 1000)  # "1000 bytes uncompressed"
    struct.pack_into("<I", data, central + 24, 1000)
    archive.write_bytes(bytes(data))
    with zipfile.ZipFile(archive) as zf:
        assert zf.getinfo("zeros.bin").file_size == 1000
    it = intake("liar", archive, tmp_path / "work", FILES, Limits(max_file_bytes=2 * 1024**2))
    assert [v.id for v in it.verdicts] == [BAD_ARCHIVE], it.notes
    assert sum(p.stat().st_size for p in (tmp_path / "work").rglob("*") if p.is_file()) == 0


def test_caps_on_total_size_and_file_count(tmp_path):
    many = write_zip(tmp_path / "many.zip", [(f"f{i:03}.txt", "x") for i in range(201)])
    assert "more than 200 files" in intake("many", many, tmp_path / "w1", FILES).verdicts[0].message
    big = write_zip(tmp_path / "big.zip", [(f"f{i}.bin", bytes(1024**2 + 7)) for i in range(6)])
    assert "5 MB" in intake("big", big, tmp_path / "w2", FILES).verdicts[0].message
    folder = write_folder(tmp_path / "bigdir", {f"f{i}.bin": bytes(1024**2) for i in range(6)})
    assert "5 MB" in intake("bigdir", folder, tmp_path / "w3", FILES).verdicts[0].message


def test_not_a_zip_is_a_verdict(tmp_path):
    bad = tmp_path / "broken.zip"
    bad.write_bytes(b"PK\x03\x04 this is not really a zip")
    it = intake("broken", bad, tmp_path / "work", FILES)
    assert [v.id for v in it.verdicts] == [BAD_ARCHIVE] and "not a readable zip" in it.verdicts[0].message


def _rename_entry(archive: Path, placeholder: bytes, raw: bytes) -> None:
    """Put raw (non-UTF-8) name bytes in the zip, flag 0x800 unset, as old Windows tools write them."""
    assert len(placeholder) == len(raw)
    data = archive.read_bytes()
    assert data.count(placeholder) == 2  # local header and central directory
    archive.write_bytes(data.replace(placeholder, raw))


def test_cp437_and_unflagged_utf8_names_are_decoded_and_sanitised(tmp_path):
    archive = write_zip(tmp_path / "names.zip", [*reference_files().items(), ("cafX.txt", "cp437"),
                                                  ("naXXve.txt", "utf-8 without the flag")])
    _rename_entry(archive, b"cafX.txt", b"caf\x82.txt")  # cp437 0x82 = é
    _rename_entry(archive, b"naXXve.txt", "naïve.txt".encode("utf-8"))
    with zipfile.ZipFile(archive) as zf:
        assert not any(i.flag_bits & 0x800 for i in zf.infolist())
    it = intake("names", archive, tmp_path / "work", FILES)
    assert it.ok
    assert _files(it.folder) == ["cafe.txt", "naive.txt", "phong.frag", "phong.vert"]


def test_non_utf8_names_on_disk(tmp_path):
    subs = tmp_path / "subs"
    student = write_folder(subs / os.fsdecode(b"J\xf6rg M\xfcller"), reference_files())
    (student / os.fsdecode(b"caf\xe9 notes.txt")).write_text("latin-1 name")
    (it,) = unpack_all(subs, tmp_path / "work", FILES)
    assert re.fullmatch(r"Jorg_Muller~[0-9a-f]{8}", it.student) and it.ok
    assert it.name == "J\xf6rg M\xfcller"  # the original name, read as Latin-1
    assert _files(it.folder) == ["cafe_notes.txt", "phong.frag", "phong.vert"]


@pytest.mark.parametrize("raw, expected", [
    ("alice", "alice"), ("s12345.zip", "s12345"), ("j.doe@uni.cz", "j.doe@uni.cz"),
    ("José García.zip", "Jose_Garcia~"), ("Alice", "Alice~"), ("-rf", "rf~"), ("a/b", "a_b~"),
    ("smith, john (12345)", "smith_john_12345~"), ("con.zip", "con~"), ("...zip", "student~"), (".zip", "student~"),
])
def test_student_ids(raw, expected):
    """Plain lower-case names are their own id; every other name is a readable slug, ``~`` and a hash of it."""
    sid = student_id(raw)
    if expected.endswith("~"):
        assert sid.startswith(expected) and re.fullmatch(r"[0-9a-f]{8}", sid[len(expected):]), sid
    else:
        assert sid == expected
    assert safe_component(sid) == sid.replace("~", "_") and len(sid) <= 64


def test_student_ids_without_latin_letters_stay_distinct():
    ids = {student_id(name) for name in ("日本語", "中文", "..", "___")}
    assert len(ids) == 4 and all(i.startswith("student~") for i in ids)


def test_look_alike_names_never_share_or_swap_an_id(tmp_path):
    """José García.zip and Jose Garcia.zip: two ids, each fixed by its own name whoever else is in the class."""
    subs = tmp_path / "subs"
    write_zip(subs / "José García.zip", list(reference_files().items()))
    alone = dict((p.name, sid) for sid, p in discover(subs))
    look_alikes = ["Jose Garcia.zip", "Jose_Garcia.zip", "jose garcia.zip", "José García", "JOSÉ GARCÍA.zip",
                   unicodedata.normalize("NFD", "José García.zip")]
    for name in look_alikes:
        if name.endswith(".zip"):
            write_zip(subs / name, [("phong.frag", name)])
        else:
            write_folder(subs / name, {"phong.frag": name})
    ids = dict((p.name, sid) for sid, p in discover(subs))
    assert len(set(ids.values())) == len(ids) == 1 + len(look_alikes)
    assert ids["José García.zip"] == alone["José García.zip"], "a newcomer does not move anyone's id"
    assert len({i.lower() for i in ids.values()}) == len(ids), "distinct on a case-insensitive disk too"
    intakes = unpack_all(subs, tmp_path / "work", FILES)
    for it in intakes:  # each id holds its own student's files
        if it.name != "José García.zip":
            assert (it.folder / "phong.frag").read_text() == it.name


def test_a_folder_and_a_zip_of_one_name_get_two_fixed_ids(tmp_path):
    subs = tmp_path / "subs"
    write_folder(subs / "alice", reference_files())
    write_zip(subs / "alice.zip", list(reference_files().items()))
    (a, folder), (b, archive) = discover(subs)
    assert (a, folder.name) == ("alice", "alice") and archive.name == "alice.zip"
    assert re.fullmatch(r"alice~[0-9a-f]{24}", b)
    assert find_student(discover(subs), "alice.zip") == [(b, archive)]


def test_odd_names_are_taken_or_reported_never_dropped_silently(tmp_path):
    subs = tmp_path / "subs"
    write_zip(subs / "...zip", list(reference_files().items()))
    write_zip(subs / ".zip", list(reference_files().items()))
    (subs / "bob.rar").write_bytes(b"Rar!\x1a\x07\x00")
    (subs / "notes.txt").write_text("the teacher's")
    write_folder(subs / ".hidden", {"x": "y"})
    (subs / "._alice.zip").write_bytes(b"AppleDouble")
    ignored: list = []
    entries = discover(subs, ignored=ignored)
    assert sorted(p.name for _, p in entries) == ["...zip", ".zip", "bob.rar"]
    assert sorted(name for name, _ in ignored) == ["._alice.zip", ".hidden", "notes.txt"]
    intakes = {it.name: it for it in unpack_all(subs, tmp_path / "work", FILES)}
    assert intakes["...zip"].ok and intakes[".zip"].ok
    assert intakes["bob.rar"].verdicts[0].id == BAD_ARCHIVE and "not a zip" in intakes["bob.rar"].verdicts[0].message


@pytest.mark.parametrize("raw", ["..", ".", "", "\u0301.\u0301.", "/"])
def test_safe_component_is_never_a_path_step(raw):
    assert safe_component(raw) not in ("", ".", "..") and "/" not in safe_component(raw)


def test_discover_sorts_skips_junk_and_keeps_ids_unique(tmp_path):
    subs = tmp_path / "subs"
    write_folder(subs / "alice", reference_files())
    write_zip(subs / "alice.zip", list(reference_files().items()))
    write_folder(subs / "__MACOSX", {"x": "y"})
    (subs / ".DS_Store").write_text("junk")
    (subs / "grades.xlsx").write_text("not a submission")
    assert [(sid[:6], p.name) for sid, p in discover(subs)] == [("alice", "alice"), ("alice~", "alice.zip")]


def test_hash_follows_the_lab_files_only(tmp_path):
    folder = write_folder(tmp_path / "s", {**reference_files(), "README.md": "v1"})
    before = intake("s", folder, tmp_path / "w", FILES).files_sha256
    (folder / "README.md").write_text("v2")
    assert intake("s", folder, tmp_path / "w", FILES).files_sha256 == before
    (folder / "phong.frag").write_text("// changed")
    assert intake("s", folder, tmp_path / "w", FILES).files_sha256 != before


def test_intake_empties_the_destination_first(tmp_path):
    dest = tmp_path / "work"
    write_folder(dest, {"stale.frag": "from last time"})
    it = intake("s", write_folder(tmp_path / "s", reference_files()), dest, FILES)
    assert _files(it.folder) == ["phong.frag", "phong.vert"]


def test_the_output_folder_inside_submissions_is_not_a_student(tmp_path):
    subs = tmp_path / "subs"
    write_folder(subs / "alice", reference_files())
    (subs / "graded").mkdir()
    assert [sid for sid, _ in discover(subs, skip=[subs / "graded"])] == ["alice"]


# -- damaged zips: each is the student's own verdict, never an exception ----------------


def test_flipped_deflate_bytes_are_a_verdict(tmp_path):
    archive = flipped_deflate_zip(tmp_path / "subs" / "flip.zip", reference_files())
    with zipfile.ZipFile(archive) as zf, pytest.raises(Exception) as raw:
        zf.read("phong.frag")  # what the old intake let through
    assert type(raw.value).__module__ in ("zlib", "zipfile")
    it = intake("flip", archive, tmp_path / "work" / "flip", FILES)
    (verdict,) = it.verdicts
    assert verdict.id == BAD_ARCHIVE and not it.ok and it.folder is None
    assert verdict.message.startswith("flip.zip") and "phong.frag" in verdict.message
    assert str(tmp_path) not in verdict.message
    assert list((tmp_path / "work" / "flip").iterdir()) == []


def test_unknown_version_needed_is_a_verdict(tmp_path):
    archive = version_needed_zip(tmp_path / "ver.zip", reference_files())
    with pytest.raises(NotImplementedError):
        zipfile.ZipFile(archive)
    it = intake("ver", archive, tmp_path / "work", FILES)
    (verdict,) = it.verdicts
    assert verdict.id == BAD_ARCHIVE and "9.9" in verdict.message and "cannot read" in verdict.message


def test_bad_crc_is_a_verdict(tmp_path):
    archive = write_zip(tmp_path / "crc.zip", [(n, t) for n, t in reference_files().items()])
    data = bytearray(archive.read_bytes())
    with zipfile.ZipFile(archive) as zf:
        info = zf.getinfo("phong.frag")
    struct.pack_into("<I", data, info.header_offset + 14, info.CRC ^ 1)  # local header's CRC
    central = data.index(b"PK\x01\x02")
    while data[central + 46:central + 56] != b"phong.frag":
        central = data.index(b"PK\x01\x02", central + 4)
    struct.pack_into("<I", data, central + 16, info.CRC ^ 1)
    archive.write_bytes(bytes(data))
    it = intake("crc", archive, tmp_path / "work", FILES)
    assert [v.id for v in it.verdicts] == [BAD_ARCHIVE] and "CRC" in it.verdicts[0].message


def test_a_failure_of_the_grading_machine_is_not_the_students(tmp_path):
    """A write the machine refuses (here a real file-size limit, as a full disk would) is grader-failed, retried."""
    import subprocess
    import sys
    import textwrap

    archive = write_zip(tmp_path / "ok.zip", list(reference_files().items()))
    code = textwrap.dedent(f"""
        import json, resource, signal
        from grader.classroom.unpack import intake
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)  # EFBIG instead of being killed
        resource.setrlimit(resource.RLIMIT_FSIZE, (1000, 1000))
        it = intake("ok", {str(archive)!r}, {str(tmp_path / "work")!r}, ("phong.vert", "phong.frag"))
        print(json.dumps([[v.id, v.message] for v in it.verdicts]))
    """)
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert proc.returncode == 0, proc.stderr
    ((vid, message),) = json.loads(proc.stdout)
    assert vid == "grader-failed" and "File too large" in message and "not the submission" in message
    assert str(tmp_path) not in message


# -- two entries, one file: ambiguous ------------------------------------------------------


def _zip_with_duplicates(path: Path, entries) -> Path:
    """A zip holding the same name twice (zipfile warns, but writes it, as some tools do)."""
    import warnings

    path.parent.mkdir(parents=True, exist_ok=True)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        with zipfile.ZipFile(path, "w", zipfile.ZIP_DEFLATED) as zf:
            for name, data in entries:
                zf.writestr(name, data)
    return path


@pytest.mark.parametrize("second", ["phong.frag", "phong .frag", "phong\u00a0.frag", "phöng.frag"])
def test_two_entries_for_one_file_are_ambiguous(tmp_path, second):
    ref = reference_files()
    archive = _zip_with_duplicates(tmp_path / "twice.zip", [*ref.items(), (second, "void main() {}")])
    with zipfile.ZipFile(archive) as zf:
        assert len(zf.infolist()) == 3
    it = intake("twice", archive, tmp_path / "work", FILES)
    if safe_component(second) != "phong.frag":
        assert it.ok  # a different file once made safe: nothing to choose between
        return
    (verdict,) = it.verdicts
    assert verdict.id == BAD_ARCHIVE and "ambiguous" in verdict.message and "phong.frag" in verdict.message
    assert str(tmp_path) not in verdict.message


def test_the_same_file_twice_is_not_ambiguous(tmp_path):
    ref = reference_files()
    archive = _zip_with_duplicates(tmp_path / "twice.zip", [*ref.items(), ("phong.frag", ref["phong.frag"])])
    it = intake("twice", archive, tmp_path / "work", FILES)
    assert it.ok and any("the same file" in n for n in it.notes)


def test_names_that_clash_once_made_safe_in_a_folder_are_ambiguous(tmp_path):
    student = write_folder(tmp_path / "subs" / "s", reference_files())
    (student / "phong?frag").write_text("other")  # not a lab file: made safe as phong_frag, no clash
    (student / "phong.frag ").write_text("void main() {}")  # trailing space: made safe as phong.frag
    it = intake("s", student, tmp_path / "work", FILES)
    assert [v.id for v in it.verdicts] == [BAD_ARCHIVE] and "ambiguous" in it.verdicts[0].message


@pytest.mark.parametrize("layout, ambiguous", [
    ({"v1/": "a", "v2/": "b"}, True),          # two versions side by side
    ({"v1/": "a", "v2/": "a"}, False),         # the same files twice: nothing to choose
    ({"": "a", "old/": "b"}, False),           # the top folder wins over a sub-folder
    ({"x/v1/": "a", "x/v2/": "b"}, True),      # one folder down
    ({"Lab/": "a", "lab/": "b"}, True),        # differing only by case
])
def test_lab_files_in_two_folders(tmp_path, layout, ambiguous):
    ref = reference_files()
    entries = []
    for folder, tag in layout.items():
        entries += [(folder + n, t + f"// {tag}\n") for n, t in ref.items()]
    it = intake("v", write_zip(tmp_path / "v.zip", entries), tmp_path / "work", FILES)
    if ambiguous:
        (verdict,) = it.verdicts
        assert verdict.id == BAD_ARCHIVE and "ambiguous" in verdict.message
        assert "v1/" in verdict.message or "Lab/" in verdict.message
    else:
        assert it.ok, it.verdicts


def test_server_paths_are_taken_out_of_every_sentence_but_words_stay(tmp_path, monkeypatch):
    from grader.classroom.unpack import without_server_paths
    from grader.model.result import CheckResult, SubmissionResult, Verdict

    folder = tmp_path / "work" / "sub"
    result = SubmissionResult(
        lab="l", max_score=1,
        checks=[CheckResult(id="c", title="c", passed=False, max_score=1, message=f"read {folder}/phong.frag; subtract")],
        errors=[Verdict("missing-file", f"{folder}: missing phong.frag", file=str(folder / "phong.frag"))],
        skipped=[f"unpack: found in {folder}"])
    (tmp_path / "work").mkdir()
    monkeypatch.chdir(tmp_path / "work")  # so that the relative "sub" names the same folder
    clean = without_server_paths(result, [folder, Path("sub")])  # a relative path never matches inside words
    assert clean.errors[0].message == "the submission: missing phong.frag" and clean.errors[0].file == "phong.frag"
    assert clean.checks[0].message == "read phong.frag; subtract" and clean.skipped == ("unpack: found in the submission",)
    assert without_server_paths(clean, [folder]) is clean  # nothing to take out: the same value


def _encrypted_zip(path: Path) -> Path:
    """A zip whose entries are flagged encrypted (general-purpose bit 0), in the local and central headers."""
    data = bytearray(write_zip(path, list(reference_files().items())).read_bytes())
    for signature, flags_at in ((b"PK\x03\x04", 6), (b"PK\x01\x02", 8)):
        at = data.find(signature)
        while at >= 0:
            data[at + flags_at] |= 0x01
            at = data.find(signature, at + 4)
    path.write_bytes(bytes(data))
    return path


ZIP_AGAIN = "The upload could not be read, so nothing in it was graded: make the zip again with a standard zip tool"
REJECTED_UPLOADS = {  # how the upload is made -> what the student is told to do
    "damaged": (lambda p: flipped_deflate_zip(p / "up.zip", reference_files()), ZIP_AGAIN),
    "not-a-zip-inside": (lambda p: (p / "up.zip").write_bytes(b"PK\x03\x04 not really") and p / "up.zip", ZIP_AGAIN),
    "zip-version": (lambda p: version_needed_zip(p / "up.zip", reference_files()), ZIP_AGAIN),
    "traversal": (lambda p: write_zip(p / "up.zip", [("../evil.txt", "x"), *reference_files().items()]), ZIP_AGAIN),
    "encrypted": (lambda p: _encrypted_zip(p / "up.zip"), "make the zip again without a password"),
    "too-large": (lambda p: huge_zip(p / "up.zip", mb=8),
                  "upload a zip of only the lab's files (phong.vert, phong.frag), made with a standard zip tool"),
    "ambiguous": (lambda p: _zip_with_duplicates(p / "up.zip", [*reference_files().items(), ("phong.frag", "//")]),
                  "keep one copy of each of the lab's files (phong.vert, phong.frag) and upload the zip again"),
    "rar": (lambda p: (p / "up.rar").write_bytes(b"Rar!\x1a\x07\x00") and p / "up.rar",
            "put the lab's files (phong.vert, phong.frag) in a zip with a standard zip tool"),
}


@pytest.mark.parametrize("kind", sorted(REJECTED_UPLOADS))
def test_a_rejected_upload_says_what_is_wrong_and_what_to_do_without_server_paths(tmp_path, kind):
    make, todo = REJECTED_UPLOADS[kind]
    subs = tmp_path / "srv" / "course-uploads"
    subs.mkdir(parents=True)
    upload = make(subs)
    it = intake("s", upload, tmp_path / "srv" / "work" / "s", FILES)
    (verdict,) = it.verdicts
    assert verdict.id == BAD_ARCHIVE, verdict
    said = verdict.message
    assert said.startswith(upload.name + " ") or said.startswith(upload.name + ":"), said
    assert todo in said, said
    assert "Compress" in said or kind == "ambiguous", "how to make a standard zip is said"
    assert str(tmp_path) not in said and "/srv" not in said and "course-uploads" not in said and "work" not in said
    assert said.count(". ") >= 1 and said.index(todo) > len(upload.name), "what is wrong comes first"


def test_a_folder_submission_is_told_to_upload_its_files_again_not_to_zip(tmp_path):
    subs = tmp_path / "subs"
    write_folder(subs / "alice" / "v1", reference_files())
    write_folder(subs / "alice" / "v2", {**reference_files(), "phong.frag": "// another"})
    it = intake("alice", subs / "alice", tmp_path / "work" / "alice", FILES)
    (verdict,) = it.verdicts
    assert verdict.id == BAD_ARCHIVE and "ambiguous" in verdict.message
    assert "keep one copy of each of the lab's files (phong.vert, phong.frag)" in verdict.message
