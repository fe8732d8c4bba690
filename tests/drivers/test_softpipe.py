"""A second driver grades as llvmpipe does: a few submissions graded on Mesa's softpipe.

softpipe is slow (about 1 s a check), so a passing example, a named mistake and an
undefined input stand for the whole comparison, which scripts/driver_compare.py runs
on every example and corpus case (docs/oracles.md, "Across drivers").
"""
from __future__ import annotations

import importlib.util
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from grader.io.labs import find_lab
from grader.model.request import GradingRequest

ROOT = Path(__file__).resolve().parents[2]
CASES = [("lighting-terms", ROOT / "examples" / "submissions" / "phong-correct"),
         ("lighting-terms", ROOT / "tests" / "submissions" / "corpus" / "phong-reflect-by-hand"),
         ("lighting-terms", ROOT / "tests" / "submissions" / "corpus" / "renamed-varying")]

_spec = importlib.util.spec_from_file_location("driver_compare", ROOT / "scripts" / "driver_compare.py")
driver_compare = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(driver_compare)

SOFTPIPE_GRADES = """
import json, sys
from pathlib import Path
sys.path.insert(0, sys.argv[1])
from grader.grading.session import GradingSession
from grader.io.labs import find_lab
from grader.model.request import GradingRequest
from driver_compare import signature
session = GradingSession(disk_cache=False, repair_budget=0)  # the evidence, as the fixture's session names it
out = {"renderer": session.renderer, "cases": [signature(session.grade(GradingRequest.of(find_lab(lab)), Path(folder)))
                                               for lab, folder in json.loads(sys.argv[2])]}
print(json.dumps(out))
"""


@pytest.mark.slow
def test_softpipe_gives_the_verdicts_and_causes_llvmpipe_gives(grading):
    env = {**os.environ, "GALLIUM_DRIVER": "softpipe", "LIBGL_ALWAYS_SOFTWARE": "1"}
    run = subprocess.run([sys.executable, "-c", SOFTPIPE_GRADES, str(ROOT / "scripts"),
                          json.dumps([(lab, str(folder)) for lab, folder in CASES])],
                         capture_output=True, text=True, env=env, cwd=ROOT, timeout=600)
    assert run.returncode == 0, run.stderr
    soft = json.loads(run.stdout)
    assert soft["renderer"].startswith("softpipe"), soft["renderer"]
    assert "llvmpipe" in grading.renderer
    here = [driver_compare.signature(grading.grade(GradingRequest.of(find_lab(lab)), folder)) for lab, folder in CASES]
    assert soft["cases"] == here
    passed, reflect, undefined = here  # what the three stand for, so that the comparison is not vacuous
    assert all(c["passed"] for c in passed["checks"].values())
    assert reflect["checks"]["specular"]["named"][:1] == ["specular-phong-reflect"]
    # Undefined colours: every check fails on the finding alone, none on the driver's picture.
    assert all(not c["passed"] and c["findings"] == ["unwritten-input"] for c in undefined["checks"].values())
