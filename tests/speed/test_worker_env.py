"""The grading worker's environment (sandbox.WORKER_ENV) changes how fast shaders compile, not what they draw."""
from __future__ import annotations

import os
import re
import subprocess
import sys

import numpy as np
import pytest

from grader.isolation.sandbox import WORKER_ENV



# Every check of every lighting lab: its reference render, and the render of a faulty
# program (a catalogue mutant), concatenated as float32 bytes.
RENDER_ALL = """
import sys
import numpy as np
from grader.grading.session import GradingSession
from grader.io.labs import list_labs

session = GradingSession()
parts = []
for lab in list_labs():
    if lab.kind == "colour":
        continue
    for check in lab.checks:
        state = session.scene_state(check.scene, check.vary, 1)
        reference = lab.program(check.program).reference
        parts.append(session.reference_render(state, reference, check.term).colour.ravel())
        for mutant in lab.mutants[:1]:
            if session.catalogue[mutant].applies_to(reference):
                parts.append(session.mutant_render(state, mutant, reference, check.term).colour.ravel())
sys.stdout.buffer.write(np.concatenate(parts).astype(np.float32).tobytes())
"""


def _renders(env: dict) -> np.ndarray:
    proc = subprocess.run([sys.executable, "-c", RENDER_ALL], capture_output=True, env=env, timeout=300)
    assert proc.returncode == 0, proc.stderr.decode()
    return np.frombuffer(proc.stdout, dtype=np.float32)


@pytest.mark.slow
def test_the_worker_environment_draws_bit_identical_pictures():
    # Both drawn here and now: nothing from glgrade's disk cache, which a run before may have filled.
    plain = {**{k: v for k, v in os.environ.items() if k not in WORKER_ENV}, "GLGRADE_CACHE_DIR": "off"}
    with_env = {**plain, **WORKER_ENV}
    a, b = _renders(plain), _renders(with_env)
    assert a.size > 100_000 and a.size == b.size
    np.testing.assert_array_equal(a.view(np.uint32), b.view(np.uint32))  # bits, NaNs included



PRINT_RENDERER = "from grader.gl.context import create_context, renderer_info; print(renderer_info(create_context()).renderer)"


def test_mesa_knows_every_setting_of_the_worker_environment():
    # Mesa ignores a GALLIVM_PERF name it does not know, and says nothing: the worker set
    # "no_opt" (Mesa's name is "nopt") for two sessions, and it did nothing while the test above
    # passed.  Given "help", Mesa lists the names it knows on stderr.
    env = {**os.environ, **WORKER_ENV, "GALLIVM_PERF": "help", "GLGRADE_CACHE_DIR": "off"}
    proc = subprocess.run([sys.executable, "-c", PRINT_RENDERER], capture_output=True, text=True, env=env, timeout=120)
    assert proc.returncode == 0, proc.stderr
    if "llvmpipe" not in proc.stdout:
        pytest.skip(f"the settings are llvmpipe's; the renderer is {proc.stdout.strip()}")
    known = set(re.findall(r"^\|\s*(\w+) \[0x[0-9a-f]+\]", proc.stderr, re.M))
    assert "nopt" in known, proc.stderr  # Mesa printed its list, and it is the list we read
    assert set(WORKER_ENV["GALLIVM_PERF"].split(",")) <= known
    # llvmpipe names its vector width in the renderer string: "llvmpipe (LLVM 15.0.6, 128 bits)".
    assert f"{WORKER_ENV['LP_NATIVE_VECTOR_WIDTH']} bits" in proc.stdout


def test_the_workers_environment_leaves_llvmpipe_threads_to_the_caller(monkeypatch):
    from grader.isolation import executor

    monkeypatch.delenv("LP_NUM_THREADS", raising=False)
    assert "LP_NUM_THREADS" not in executor.worker_env(2)  # llvmpipe's default measured best
    monkeypatch.setenv("LP_NUM_THREADS", "3")  # the caller's own setting reaches the workers
    assert executor.worker_env(2)["LP_NUM_THREADS"] == "3"
