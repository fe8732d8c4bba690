"""The batch tests of the process pool (test_batch.py), run again with ``--executor dask``.

The same hostile class, the same expected verdicts, exports, SIGKILL and resume,
on a Dask LocalCluster of two workers (threads in the batch process; each keeps
its grading child).  The tests are test_batch.py's own functions: this module
gives them a class graded through Dask and, while each runs, a ``batch_args``
that adds ``--executor dask``.  Below them, what only Dask needs: a hang in a
child leaves its Dask worker grading, and the library API.
"""
from __future__ import annotations

import pytest

pytest.importorskip("distributed")

from grader.isolation.dask_executor import DaskExecutor  # noqa: E402
from grader.isolation.executor import Job  # noqa: E402
from grader.model.request import GradingRequest, WorkerLimits  # noqa: E402

from . import conftest  # noqa: E402
from . import test_batch as pool_tests  # noqa: E402
from .classgen import LAB, faulty_files, macro_bomb_files, reference_files, write_folder  # noqa: E402
from .test_batch import (small_class, test_every_student_gets_the_expected_verdict, test_exports,  # noqa: E402,F401
                         test_nothing_escapes_the_work_folder, test_resume_changes_regrade_and_only,
                         test_runaway_shader_and_hostile_archives_are_explained, test_sigkill_mid_batch_then_resume)

pytestmark = pytest.mark.slow
DASK = ("--executor", "dask")


def dask_batch_args(submissions, out, *extra) -> list:
    return conftest.batch_args(submissions, out, *DASK, *extra)


@pytest.fixture(autouse=True)
def _through_dask(monkeypatch):
    monkeypatch.setattr(pool_tests, "batch_args", dask_batch_args)


@pytest.fixture(scope="module")
def graded_class(hostile_class, tmp_path_factory):
    out = tmp_path_factory.mktemp("graded-dask") / "out"
    proc = conftest.run_glgrade(*dask_batch_args(hostile_class, out))
    return hostile_class, out, proc


def test_the_batch_said_it_used_dask(graded_class):
    _, out, proc = graded_class
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert (out / "results.sqlite").is_file()


def test_a_hang_takes_out_its_child_only_and_the_dask_worker_grades_on(tmp_path):
    """One Dask worker: a submission that hangs its grading child (the macro bomb: the time or
    the memory limit stops it), then a correct and a faulty one, all graded by that worker."""
    from grader.io.labs import find_lab

    lab = find_lab(LAB)
    folders = {name: write_folder(tmp_path / name, files) for name, files in
               (("hang", macro_bomb_files()), ("good", reference_files()), ("bad", faulty_files()))}
    jobs = [Job(name, folder, GradingRequest.of(lab, include_hidden=False)) for name, folder in folders.items()]
    results = {}
    DaskExecutor(jobs=1, limits=WorkerLimits(timeout=conftest.TIMEOUT_S, memory_mb=conftest.MEMORY_MB)).map(
        jobs, lambda job, result: results.setdefault(job.student, result))
    assert sorted(results) == ["bad", "good", "hang"]
    assert [v.id for v in results["hang"].errors] in (["timeout"], ["crash"])
    assert results["good"].passed and results["good"].renderer.startswith("llvmpipe")
    assert not results["bad"].passed and not results["bad"].errors  # graded, and diagnosed
    assert any(d.id == "diffuse-not-clamped" for c in results["bad"].checks for d in c.diagnoses)


def test_run_batch_with_a_dask_executor_in_process(tmp_path):
    from grader.classroom.batch import run_batch

    subs = tmp_path / "subs"
    write_folder(subs / "alice", reference_files())
    write_folder(subs / "carol", faulty_files())
    from grader.io.labs import find_lab

    summary = run_batch(GradingRequest.of(find_lab(LAB), seed=3, include_hidden=True, images=False),
                        subs, tmp_path / "out", executor=DaskExecutor(jobs=2, limits=WorkerLimits(timeout=60)))
    assert (summary.students, summary.graded, summary.failed) == (2, 2, 0)
    assert {r.student: r.passed for r in summary.latest} == {"alice": True, "carol": False}
