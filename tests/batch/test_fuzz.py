"""A fuzzer of class exports: seeded random byte and field mutations of a good submission zip.

Every mutation must end as that student's own verdict (or be graded, when it
still holds the files), never as an exception, a grader failure or a file
outside the student's folder; and a class full of them is graded whole,
nothing lost or duplicated. The count is fixed and the seeds too, so a failure
is reproduced by running the same test; zipfuzz.mutate says what each did.
"""
from __future__ import annotations

import json
import os
import random
import sqlite3
from pathlib import Path

import pytest

from grader.classroom.unpack import BAD_ARCHIVE, decode_name, intake

from .classgen import _zip_bytes, reference_files, write_folder, write_zip
from .conftest import batch_args, run_glgrade
from .zipfuzz import mutations, random_name, write_mutations

FILES = ("phong.vert", "phong.frag")
SEEDS = (9, 17, 2026)  # 9 once found five exceptions (zlib.error, NotImplementedError) in its 40
PER_SEED = 40
FULL_NO_HIDDEN = 13.0  # lighting-terms without its hidden check


def _good_zip() -> bytes:
    return _zip_bytes(list(reference_files().items()))


def _tree(root: Path) -> set[str]:
    return {str(p.relative_to(root)) for p in root.rglob("*")}


@pytest.mark.parametrize("seed, nested", [(seed, False) for seed in SEEDS] + [(SEEDS[0], True)])
def test_every_mutation_is_the_students_verdict_never_an_exception(tmp_path, seed, nested):
    """``nested``: each mutated zip is the one zip inside the student's folder (unpacked as a second step)."""
    subs, work = tmp_path / "subs", tmp_path / "work"
    cases = write_mutations(subs, _good_zip(), seed, PER_SEED)
    if nested:
        for name in cases:
            folder = subs / f"{name}.folder"
            folder.mkdir()
            (subs / name).rename(folder / "submission.zip")
    outside = _tree(tmp_path)
    for name, mutation in cases.items():
        dest = work / name
        source = subs / f"{name}.folder" if nested else subs / name
        it = intake(name, source, dest, FILES)  # raises nothing, whatever the bytes
        why = f"{name} ({mutation.name})"
        if it.ok:
            for p in dest.rglob("*"):
                assert not p.is_symlink() and p.resolve().is_relative_to(dest.resolve()), why
        else:
            (verdict,) = it.verdicts
            assert verdict.id == BAD_ARCHIVE, (why, verdict)  # the student's fault, not the grader's
            assert verdict.message.startswith(source.name) and str(tmp_path) not in verdict.message, (why, verdict)
            if nested:
                assert "submission.zip" in verdict.message, (why, verdict)
            assert list(dest.iterdir()) == [], why
    assert _tree(tmp_path) - outside <= {str(p.relative_to(tmp_path)) for p in work.rglob("*")} | {"work"}


def test_the_mutations_are_many_kinds_and_reproducible():
    first, again = mutations(_good_zip(), 9, PER_SEED), mutations(_good_zip(), 9, PER_SEED)
    assert first == again
    kinds = {m.name.split(":")[0] for m in first}
    assert len(kinds) >= 7, kinds
    assert len({m.data for m in first}) == PER_SEED



@pytest.mark.slow
def test_a_class_of_mutated_zips_is_graded_whole_and_reruns_change_nothing(tmp_path):
    subs, out = tmp_path / "subs", tmp_path / "out"
    cases = write_mutations(subs, _good_zip(), SEEDS[0], PER_SEED)
    rng, taken = random.Random(SEEDS[0]), set()
    for old in sorted(cases)[::2]:  # half the class with names of random bytes (non-UTF-8, escapes, spaces)
        new = random_name(rng, taken)
        os.rename(subs / old, os.path.join(os.fsencode(subs), new))
        cases[decode_name(new)] = cases.pop(old)
    write_folder(subs / "alice", reference_files())
    write_zip(subs / "bob.zip", list(reference_files().items()))
    first = run_glgrade(*batch_args(subs, out, "--no-images", "--no-hidden"), check=False)
    assert first.returncode == 0, first.stdout[-3000:] + first.stderr[-3000:]
    assert "Traceback" not in first.stderr
    db = sqlite3.connect(f"file:{out / 'results.sqlite'}?mode=ro", uri=True)
    rows = db.execute("SELECT name, attempt, status, score, result_json FROM submissions ORDER BY name").fetchall()
    by_name = {r[0]: r for r in rows}
    assert len(rows) == len(by_name) == PER_SEED + 2, "every student exactly once"
    assert set(by_name) == set(cases) | {"alice", "bob.zip"}
    assert by_name["alice"][3] == FULL_NO_HIDDEN and by_name["bob.zip"][3] == FULL_NO_HIDDEN
    for name, (_, attempt, status, score, result_json) in by_name.items():
        verdicts = {e["id"] for e in json.loads(result_json)["errors"]}
        assert attempt == 1 and status == "done", name
        assert verdicts <= {BAD_ARCHIVE, "missing-file", "compile-error"}, (name, cases.get(name), verdicts)
        assert verdicts or score == FULL_NO_HIDDEN, (name, cases.get(name), score)
    assert any(r[4] and BAD_ARCHIVE in r[4] for r in rows) and sum(r[3] == FULL_NO_HIDDEN for r in rows) > 2
    db.close()
    again = run_glgrade(*batch_args(subs, out, "--no-images", "--no-hidden"), check=False)
    assert again.returncode == 0
    db = sqlite3.connect(f"file:{out / 'results.sqlite'}?mode=ro", uri=True)
    assert db.execute("SELECT name, attempt, status, score, result_json FROM submissions ORDER BY name").fetchall() == rows
    db.close()
    assert not any(os.path.islink(p) for p in (out / "work").rglob("*"))
    ids = [sid for (sid,) in sqlite3.connect(out / "results.sqlite").execute("SELECT student FROM submissions")]
    assert len({i.lower() for i in ids}) == len(ids) and all(i.isprintable() and "/" not in i for i in ids)
