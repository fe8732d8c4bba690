"""The colour lab's expected values through the disk cache: the same numbers, and no colour-science."""
from __future__ import annotations

import os
import subprocess
import sys

import numpy as np
import pytest

from grader.colour import expected as exp_mod
from grader.io import array_cache


@pytest.fixture
def cache(tmp_path, monkeypatch):
    monkeypatch.setenv("GLGRADE_CACHE_DIR", str(tmp_path / "cache"))
    return tmp_path / "cache" / "colour"


@pytest.mark.parametrize("function", sorted(exp_mod.EXPECTED))
def test_cached_expected_values_are_the_computed_ones(cache, function):
    x = np.random.default_rng(3).random((50, 3)).astype(np.float32)
    computed = np.asarray(exp_mod.EXPECTED[function](x), dtype=np.float64).reshape(len(x), -1)
    first, again = exp_mod.expected(function, x), exp_mod.expected(function, x)  # a miss, then a hit
    np.testing.assert_array_equal(first, computed)
    np.testing.assert_array_equal(again, computed)
    assert len(list(cache.glob(f"*{array_cache.SUFFIX}"))) == 1
    other = exp_mod.expected(function, x[::-1].copy())  # other inputs: another entry, their own values
    np.testing.assert_array_equal(other, computed[::-1])


def test_a_colour_grade_cold_or_warm_imports_no_colour_science(cache, tmp_path):
    # colour-science's values are shipped (docs/colour-lab.md): even the cold grade, with an
    # empty cache, never imports it; the warm one reads colorsys's HLS values from the cache.
    code = ("import sys\n"
            "from pathlib import Path\n"
            "from grader.grading.session import GradingSession\n"
            "from grader.io.labs import find_lab\n"
            "from grader.model.request import GradingRequest\n"
            f"r = GradingSession().grade(GradingRequest.of(find_lab('colour-models')), Path({str(tmp_path / 'sub')!r}))\n"
            "print(r.passed, 'colour' in sys.modules)\n")
    (tmp_path / "sub").mkdir()
    variants = os.path.join(os.path.dirname(__file__), "..", "colour", "correct_variants", "branchless_style.glsl")
    (tmp_path / "sub" / "colour.glsl").write_bytes(open(variants, "rb").read())
    runs = [subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300,
                           env=os.environ.copy()) for _ in range(2)]
    assert [r.stdout.split() for r in runs] == [["True", "False"], ["True", "False"]], runs[1].stderr
