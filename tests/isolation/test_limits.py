"""Limits, seeds and sizes the grader cannot honour are refused before grading, and a limit too
tight for the grader itself is never a verdict about the student (issue 24, items 2, 6 and 7)."""
from __future__ import annotations

import json
from pathlib import Path

import pytest
from click.testing import CliRunner

from grader.cli import main
from grader.io.labs import find_lab
from grader.isolation.sandbox import grade_in_child
from grader.model.verdicts import Fault, VerdictKind, fault_of
from grader.model.request import GradingOptions, GradingRequest, WorkerLimits

ROOT = Path(__file__).resolve().parents[2]
CORRECT = ROOT / "examples" / "submissions" / "phong-correct"


def _run(*args):
    return CliRunner().invoke(main, [str(a) for a in args], catch_exceptions=False)


@pytest.mark.parametrize("args, says", [
    (("check", "lighting-terms", CORRECT, "--timeout", "nan"), "nan is not a time limit"),
    (("check", "lighting-terms", CORRECT, "--timeout", "inf"), "inf is not a time limit"),
    (("check", "lighting-terms", CORRECT, "--timeout", "0"), "0 is not a time limit"),
    (("check", "lighting-terms", CORRECT, "--timeout", "-1"), "-1 is not a time limit"),
    (("check", "lighting-terms", CORRECT, "--hidden", "--seed", "-5"), "-5 is outside 0 to 2**63 - 1"),
    (("check", "lighting-terms", CORRECT, "--hidden", "--seed", str(2**70)), "is outside 0 to 2**63 - 1"),
    (("batch", "lighting-terms", CORRECT.parent, "--out", "OUT", "--seed", "-5"), "-5 is outside"),
    (("batch", "lighting-terms", CORRECT.parent, "--out", "OUT", "--memory", "600"),
     "600 MB is too little for the grader itself"),
    (("batch", "lighting-terms", CORRECT.parent, "--out", "OUT", "--memory", "1"), "1 MB is too little"),
    (("gradescope", "lighting-terms", "--submission", CORRECT, "--results", "OUT/r.json", "--memory", "300"),
     "300 MB is too little"),
    (("prairielearn", "lighting-terms", "--student", CORRECT, "--results", "OUT/r.json", "--timeout", "nan"),
     "nan is not a time limit"),
    (("interface", "lighting-terms", CORRECT, "--timeout", "inf"), "inf is not a time limit"),
    (("render", "sphere-point", "-o", "OUT/r.txt"), "written as .png (8-bit) or .exr (float32), not .txt"),
    (("render", "sphere-point", "-o", "OUT/r.png", "--size", "100000"), "100000 is not in the range 1<=x<=4096"),
    (("render", "sphere-point", "-o", "OUT/r.png", "--size", "-3"), "-3 is not in the range"),
])
def test_an_option_the_grader_cannot_honour_is_a_usage_error_before_anything_runs(tmp_path, args, says):
    args = [str(a).replace("OUT", str(tmp_path)) for a in args]
    got = _run(*args)
    assert got.exit_code == 2, got.output
    assert says in got.output and "Error: Invalid value" in got.output
    assert not any(tmp_path.iterdir())  # nothing graded, drawn or written


def test_the_limit_the_command_line_accepts_is_the_need_measured_on_this_machine(tmp_path, monkeypatch):
    """No fixed floor: a worker with no limit grades the built-in reference from a cold cache,
    its peak address space (VmPeak) plus the margin is the least --memory accepted, and the
    figure is kept, signed with the install's secret, so it is measured once per machine."""
    import click

    from grader.commands.options import MEMORY
    from grader.io import cache_files
    from grader.isolation import need

    monkeypatch.setenv("GLGRADE_STATE_DIR", str(tmp_path / "state"))
    monkeypatch.setattr(cache_files, "_secret", {})
    monkeypatch.setattr(cache_files, "_verdicts", {})
    measured = []

    def measure(environ=None):
        measured.append(need.measure_peak_mb(environ))
        return measured[-1]

    first = need.grader_need(measure=measure)
    assert len(measured) == 1 and first.peak_mb == measured[0]
    assert first.peak_mb is not None and 300 < first.peak_mb < 64 * 1024  # a real process's address space
    assert first.mb == need.need_from_peak(first.peak_mb) >= first.peak_mb * (1 + need.MARGIN)
    again = need.grader_need(measure=measure)
    assert again.mb == first.mb and len(measured) == 1 and "kept in" in again.how  # read back, not measured
    (kept,) = (tmp_path / "state").glob(f"*{need.SUFFIX}")
    assert kept.stat().st_mode & 0o077 == 0
    # A figure someone else wrote (without the install's secret) is not believed.
    honest = kept.read_bytes()
    kept.write_bytes(cache_files.seal(kept.name, b'{"format": "%s", "key": "%s", "peak_mb": 1}'
                                      % (need.FORMAT.encode(), kept.stem.encode()), b"x" * 32))
    assert need._stored(tmp_path / "state", kept.name, kept.stem) is None
    kept.write_bytes(honest)

    assert MEMORY.convert(str(first.mb), None, None) == first.mb and MEMORY.convert("0", None, None) == 0
    with pytest.raises(click.BadParameter) as info:
        MEMORY.convert(str(first.mb - 1), None, None)
    assert f"needs {first.mb} MB here" in str(info.value) and "too little for the grader itself" in str(info.value)


@pytest.mark.parametrize("memory, timeout, cache", [("need", 0.1, "warm"), (0, 2.0, "off"), ("twice", 60.0, "warm"),
                                                    ("need", 60.0, "off")])
def test_a_correct_submission_is_never_the_students_fault_under_any_limit_the_grader_accepts(memory, timeout, cache,
                                                                                             tmp_path, monkeypatch):
    """The correct example under limits the command line accepts (the measured need, twice it, none;
    the shortest timeout, a tight one, a generous one) and with the cache warm or off: full marks,
    or a verdict that is the grader's (a timeout the reference meets too), never the student's."""
    from grader.isolation.need import grader_need

    if cache == "off":
        monkeypatch.setenv("GLGRADE_CACHE_DIR", "off")
    mb = {"need": grader_need().mb, "twice": 2 * grader_need().mb, 0: 0}[memory]
    result = grade_in_child(GradingRequest.of(find_lab("lighting-terms"), include_hidden=True,
                                              limits=WorkerLimits(memory_mb=mb, timeout=timeout)), CORRECT)
    if not result.errors:
        assert result.score == result.max_score
    assert all(fault_of(v.id.value) is not Fault.STUDENT for v in result.errors), [(v.id, v.message) for v in result.errors]
    if timeout >= 60:  # room enough: nothing stops a correct submission
        assert result.score == result.max_score and not result.errors


@pytest.mark.parametrize("seed", [-3, 2**70])
def test_a_platform_seed_that_is_not_one_is_the_graders_error_in_the_results_file(tmp_path, seed):
    from grader.classroom.platforms import grade_for_platform

    told = []
    d = grade_for_platform("gradescope", lab="lighting-terms", submission=CORRECT, results=tmp_path / "gs.json",
                           tell_instructor=told.append,
                           options=GradingOptions(seed=seed, include_hidden=True, limits=WorkerLimits(timeout=120.0)))
    assert d["extra_data"]["grader_failed"] and "GLGRADE_SEED" in d["tests"][0]["output"]
    assert json.loads((tmp_path / "gs.json").read_text()) == d
    p = grade_for_platform("prairielearn", lab="lighting-terms", submission=CORRECT, results=tmp_path / "pl.json",
                           tell_instructor=told.append,
                           options=GradingOptions(seed=seed, include_hidden=True, limits=WorkerLimits(timeout=120.0)))
    assert p["gradable"] is False and any("GLGRADE_SEED" in e for e in p["format_errors"])


def test_a_memory_limit_too_tight_for_the_grader_is_its_failure_not_the_students(tmp_path, monkeypatch):
    """700 MB (the command line refuses it; the library takes any): the grader itself runs out
    of memory, dies or hangs before or while drawing.  A correct submission used to get `crash
    ... on both attempts ... this submission's doing`; the lab's reference fails the same way."""
    result = grade_in_child(GradingRequest.of(find_lab("lighting-terms"), include_hidden=True, limits=WorkerLimits(memory_mb=700, timeout=20)),
                            CORRECT)
    if not result.errors:  # this machine grades within 700 MB after all: nothing to attribute
        assert result.score == result.max_score
        return
    (verdict,) = result.errors
    assert verdict.id == VerdictKind.GRADER_FAILED and fault_of(verdict.id.value) is Fault.GRADER
    assert "the lab's own reference solution fails in the same way" in verdict.message
    assert "memory 700 MB" in verdict.message


def test_a_worker_short_of_memory_fails_at_once_instead_of_hanging(tmp_path, monkeypatch):
    """OpenBLAS spun when --memory refused its threads: a cold worker under 768 MB hung until the
    timeout (twice: the student's attempt, then the reference's); now each attempt fails fast."""
    import time

    monkeypatch.setenv("GLGRADE_CACHE_DIR", str(tmp_path / "cold-cache"))  # trimesh and SciPy are imported
    t0 = time.monotonic()
    result = grade_in_child(GradingRequest.of(find_lab("lighting-terms"), include_hidden=True, limits=WorkerLimits(memory_mb=768, timeout=30)),
                            CORRECT)
    took = time.monotonic() - t0
    if not result.errors:  # this machine grades within 768 MB: nothing to wait for
        return
    assert [v.id for v in result.errors] == [VerdictKind.GRADER_FAILED]
    assert took < 30, f"{took:.0f} s: a worker waited for its time limit"


def test_a_worker_that_cannot_start_under_its_memory_limit_blames_the_limit_not_egl():
    """--memory 200 or 300 (refused by the command line; a library caller may pass it) said to install EGL."""
    from grader.isolation.sandbox import WorkerProcess
    from grader.model.errors import GLUnavailableError, GraderError

    worker = WorkerProcess(memory_mb=200)
    try:
        with pytest.raises(GraderError) as info:
            worker.start()
    finally:
        worker.close()
    assert not isinstance(info.value, GLUnavailableError)
    assert "cannot start under a memory limit of 200 MB" in str(info.value) and "raise --memory" in str(info.value)
    assert "apt-get" not in str(info.value)


def test_a_batch_under_a_limit_too_low_for_the_grader_grades_nobody(tmp_path):
    """`batch --memory 400/600/768` stored every student, correct ones included, as crash or timeout."""
    from grader.classroom.batch import run_batch
    from grader.model.errors import GraderError

    subs = tmp_path / "subs"
    (subs / "alice").mkdir(parents=True)
    for f in ("phong.vert", "phong.frag"):
        (subs / "alice" / f).write_text((CORRECT / f).read_text())
    with pytest.raises(GraderError) as info:
        run_batch(GradingRequest.of(find_lab("lighting-terms"), images=False, include_hidden=True, limits=WorkerLimits(memory_mb=400, timeout=20)),
                  subs, tmp_path / "out")
    said = str(info.value)
    assert said.startswith("--memory 400 MB is too little for the grader itself") and "nothing was graded" in said
    from grader.classroom.store import Store

    with Store(tmp_path / "out" / "results.sqlite") as store:
        assert store.latest_all("lighting-terms") == []


def test_a_reference_that_grades_close_to_the_timeout_leaves_the_limit_too_close_to_blame_anyone():
    from grader.isolation.sandbox import CLOSE_TO_LIMIT, ReferenceRun
    from grader.model.result import Verdict
    from grader.model.verdicts import VerdictKind

    well_within = ReferenceRun.of(None, 0.4)  # a timeout is the submission's
    assert well_within.failure is None and not well_within.too_close(2.0)
    slow = ReferenceRun.of(None, 1.3)  # graded, but in over half the limit
    assert slow.failure is None and slow.too_close(2.0) and slow.took == 1.3
    assert not ReferenceRun.of(None, CLOSE_TO_LIMIT * 2.0).too_close(2.0)
    timed_out = ReferenceRun.of(Verdict(VerdictKind.TIMEOUT, "slow"), 2.1)
    assert timed_out.failure == "timeout" and not timed_out.too_close(2.0)
    crashed = ReferenceRun.of(Verdict(VerdictKind.CRASH, "died"), 0.1)
    assert crashed.failure == "crash" and not crashed.too_close(2.0)
    assert ReferenceRun("cannot start").failure == "cannot start" and not ReferenceRun().too_close(2.0)
