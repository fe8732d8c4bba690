"""glgrade bench: its measurements on a small case, its outputs, and the resolution rule."""
from __future__ import annotations

import json
import subprocess
import sys

import pytest
from click.testing import CliRunner

from grader.cli import main
from grader.commands.bench import load_bench

bench = load_bench()  # benchmarks/bench.py: a developer tool, not in the package
BenchReport, SweepResult, run_bench, scene_names, write_outputs = (
    bench.BenchReport, bench.SweepResult, bench.run_bench, bench.scene_names, bench.write_outputs)


def test_scene_sets():
    top, extreme = scene_names("top"), scene_names("extreme")
    assert "sphere-directional" in top and all(n.startswith("extreme/") for n in extreme)
    assert scene_names("all") == top + extreme
    assert scene_names("sphere-point, extreme") == ["sphere-point"] + extreme


def test_bench_measures_error_verdicts_and_steps(ctx, tmp_path):
    report = run_bench(["sphere-directional", "extreme/light-on-surface"], ("phong", "flat"), (48,), ctx=ctx)
    assert len(report.rows) == 4
    for row in report.rows:
        assert row.size == 48 and 0 < row.compared <= row.covered
        assert row.ref_error < 1e-4
        assert row.correct == "pass" and row.faulty == "lighting"
        assert row.diagnosis == "half-vector-not-normalized"
        assert {"context", "compile", "render", "readback", "compare", "diagnose"} <= set(row.times)
        assert all(v >= 0.0 for v in row.times.values())
    paths = write_outputs(report, tmp_path)
    assert {p.name for p in paths} == {"bench.json", "bench.txt", "error-vs-time.png"}
    data = json.loads((tmp_path / "bench.json").read_text())
    assert len(data["rows"]) == 4 and "check_s" in data["rows"][0]
    assert (tmp_path / "error-vs-time.png").read_bytes()[:4] == b"\x89PNG"
    again = BenchReport.from_dict(data)
    assert again.rows[0].times == report.rows[0].times and again.sizes == (48,)
    assert "glgrade bench" in (tmp_path / "bench.txt").read_text()


def test_the_resolution_rule_picks_the_smallest_size_agreeing_with_the_largest():
    v = {64: {"a": [True, "", 0.1], "b": [False, "m", 3.0]}, 128: {"a": [True, "", 0.2], "b": [True, "", 0.5]},
         256: {"a": [True, "", 0.0], "b": [True, "x", 0.9]}, 512: {"a": [True, "", 0.0], "b": [True, "", 0.3]}}
    sweep = SweepResult((64, 128, 256, 512), v, {s: 1.0 for s in v})
    assert sweep.disagreements(64) == ["b"] and sweep.disagreements(256) == []
    assert sweep.disagreements(256, diagnoses=True) == ["b"]
    assert sweep.choose() == 128
    assert sweep.margins(256) == {"passing_max": 0.9, "failing_min": float("inf")}
    assert json.loads(json.dumps(sweep.to_dict()))["chosen"] == 128
    assert SweepResult.from_dict(json.loads(json.dumps(sweep.to_dict()))).choose() == 128


def test_cli_bench_writes_its_outputs(tmp_path):
    # in a child process: a second GL context in this one would become current under the suite's
    out = tmp_path / "out"
    result = subprocess.run([sys.executable, "-m", "grader.cli", "bench", "--sizes", "32", "--scenes",
                             "sphere-directional", "--shadings", "phong", "-q", "--out", str(out)],
                            capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stdout + result.stderr
    assert "1 rows" in result.stdout
    assert (out / "bench.json").is_file() and (out / "error-vs-time.png").is_file()


@pytest.mark.parametrize("args,why", [(["--sizes", "x"], "comma-separated integers"),
                                      (["--shadings", "toon"], "unknown shading"),
                                      (["--scenes", "sphere-pont"], "did you mean")])
def test_cli_bench_rejects_bad_options(args, why, tmp_path):
    result = CliRunner().invoke(main, ["bench", "-q", "--out", str(tmp_path), *args])
    assert result.exit_code != 0 and why in result.output
