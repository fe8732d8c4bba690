"""The colour-science values glgrade ships (reference_shaders/colour/expected-values.npz) are
colour-science's, and the colour lab grades without colour-science, scipy or matplotlib."""
from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np

from grader.colour import expected
from grader.colour.shipped import compute_table

ROOT = Path(__file__).resolve().parents[2]


def test_every_shipped_value_is_what_colour_science_computes_now():
    # Fails after colour-science, a grid or a picture changes: scripts/colour_values.py writes the table again.
    table = compute_table()
    with np.load(expected.shipped_path()) as shipped:
        assert sorted(shipped.files) == sorted(table)
        for name, values in table.items():
            assert np.array_equal(shipped[name], values, equal_nan=True), name
    assert len(table) >= len(expected.FROM_COLOUR_SCIENCE) + 3  # every function's grid, the diagram


def test_a_value_outside_the_table_is_computed_where_colour_science_is_installed():
    odd = np.array([[0.123, 0.456, 0.789]], dtype=np.float32)
    assert expected.input_key("luminance", odd) not in expected.shipped_table().files
    assert np.allclose(expected.value("luminance", odd), [[0.299 * 0.123 + 0.587 * 0.456 + 0.114 * 0.789]])


# A plain `pip install glgrade` has none of these: the grading below must not import them.
LEAN_GRADES = """
import json, sys, tempfile
from pathlib import Path
for name in ("colour", "scipy", "matplotlib", "pyrender"):
    sys.modules[name] = None  # `import colour` raises ImportError, as where it is not installed
from grader.grading.session import GradingSession
from grader.io.labs import find_lab
from grader.model.request import GradingRequest
from grader.colour import expected
with tempfile.TemporaryDirectory() as pictures:
    request = GradingRequest.of(find_lab("colour-models"), include_hidden=True, seed=3, images=True,
                                artifacts=Path(pictures))
    result = GradingSession(disk_cache=False).grade(request, Path(sys.argv[1]))
    drawn = sorted(p.name for p in Path(pictures).rglob("*.png"))
print(json.dumps({c.id: [c.passed, [d.id for d in c.diagnoses]] for c in result.checks}))
print(json.dumps(drawn))
try:
    expected.value("luminance", [[0.123, 0.456, 0.789]])
except Exception as exc:
    print("outside:", exc)
"""


def test_the_colour_lab_grades_without_colour_science(tmp_path):
    import json

    # Rec. 709's luma weights where the lab asks for Rec. 601's: the luminance check fails and is
    # named, every other function passes; with every check's pictures (passed ones too).
    faulty = tmp_path / "faulty"
    faulty.mkdir()
    text = (ROOT / "reference_shaders" / "colour" / "colour.glsl").read_text()
    assert "vec3(0.299, 0.587, 0.114)" in text
    (faulty / "colour.glsl").write_text(text.replace("vec3(0.299, 0.587, 0.114)", "vec3(0.2126, 0.7152, 0.0722)"))
    run = subprocess.run([sys.executable, "-c", LEAN_GRADES, str(faulty)], capture_output=True,
                         text=True, cwd=ROOT, timeout=300, env={**os.environ, "GLGRADE_CACHE_DIR": "off"})
    assert run.returncode == 0, run.stderr
    checks_line, drawn_line, outside = run.stdout.splitlines()
    checks = json.loads(checks_line)
    failed = {cid: named for cid, (passed, named) in checks.items() if not passed}
    assert list(failed) == ["luminance"] and failed["luminance"], checks
    assert len(checks) >= 9 and any("xyz" in name for name in json.loads(drawn_line))  # the XYZ checks' pictures
    assert outside.startswith("outside: ") and "pip install 'glgrade[test]'" in outside
    assert "Traceback" not in run.stderr and "falling back" not in run.stderr
