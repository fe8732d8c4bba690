"""The sinks' registry (grader/report/sinks.py): each built-in sink once, each module with its
kind's entry points, and a new sink as one file plus one registration: this file is the toy
sink's module, registered below, and `glgrade check` and the platform path use it unchanged."""
from __future__ import annotations

import json
from pathlib import Path

import pytest
from click.testing import CliRunner

from grader.report import sinks as registry
from grader.report.sinks import Sink, register, sinks
from grader.model.request import GradingOptions, WorkerLimits

ROOT = Path(__file__).resolve().parents[2]
ENTRY_POINTS = {"terminal": ("write_result",), "environment": ("write_result",), "file": ("write_result",),
                "platform": ("platform_results", "platform_failed", "write_results"), "class": ("write_class",)}


def test_each_built_in_sink_is_registered_once_with_its_entry_points():
    names = [s.name for s in sinks()]
    assert names == ["terminal", "json", "html", "junit", "github", "csv", "gradescope", "prairielearn"]
    for s in sinks():
        module = s.load()
        missing = [f for f in ENTRY_POINTS[s.kind] if not callable(getattr(module, f, None))]
        assert not missing, f"{s.module} lacks {missing} for a {s.kind} sink"
    with pytest.raises(ValueError, match="registered already"):
        register(Sink("json", "file", "another JSON", "grader.report.html"))
    with pytest.raises(ValueError, match="unknown kind"):
        Sink("x", "printer", "", "grader.report.html")


# -- the toy sinks: this module is their module ------------------------------------------


def write_result(result, path, *, show_hidden):
    """A file sink: one line, the lab and the score."""
    Path(path).write_text(f"{result.lab} {result.score:g}/{result.max_score:g} hidden={show_hidden}\n")


def platform_results(result):
    return {"points": result.score}


def platform_failed(message, max_score, elapsed_s):
    return {"points": 0, "broken": message, "of": max_score}


def write_results(d, path):
    Path(path).write_text(json.dumps(d))


@pytest.fixture
def toy_sinks():
    added = [register(Sink("toy", "file", "write the toy line", __name__)),
             register(Sink("toy-platform", "platform", "the toy platform's file", __name__))]
    yield added
    for s in added:
        del registry.SINKS[s.name]


def test_a_registered_file_sink_is_an_option_of_check_and_written(toy_sinks, tmp_path):
    from grader.cli import main

    runner = CliRunner()
    assert "--toy FILE" in runner.invoke(main, ["check", "--help"]).output
    out = tmp_path / "toy.txt"
    run = runner.invoke(main, ["check", "lighting-terms", str(ROOT / "examples" / "submissions" / "phong-correct"),
                               "--toy", str(out)])
    assert run.exit_code == 0, run.output
    assert out.read_text() == "lighting-terms 13/13 hidden=False\n"


def test_a_registered_platform_sink_gets_the_grader_failed_result(toy_sinks, tmp_path):
    from grader.classroom.platforms import grade_for_platform

    told = []
    d = grade_for_platform("toy-platform", lab="no-such-lab", submission=tmp_path, results=tmp_path / "r.json",
                           tell_instructor=told.append,
                           options=GradingOptions(include_hidden=True, limits=WorkerLimits(timeout=120.0)))
    assert d == json.loads((tmp_path / "r.json").read_text())
    assert d["points"] == 0 and "no-such-lab" in d["broken"] and told and told[0].startswith("glgrade: ")
