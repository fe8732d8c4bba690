"""``glgrade check --watch``: a real process regrades a temp folder as its shader is rewritten."""
from __future__ import annotations

import os
import queue
import re
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
CORRECT = ROOT / "examples" / "submissions" / "phong-correct"
HEADER = re.compile(r"^lighting-terms\s+(\d+)/(\d+) points\s+(PASS|FAIL)")
DEADLINE_S = 120  # per result, on a loaded 2-core machine; a watch that never regrades fails here

pytestmark = pytest.mark.slow


class Watch:
    """``glgrade check lighting-terms FOLDER --watch`` with its output read line by line."""

    def __init__(self, folder: Path, runs: int, *extra: str):
        self.proc = subprocess.Popen(
            [sys.executable, "-m", "grader.cli", "check", "lighting-terms", str(folder), "--watch",
             "--watch-runs", str(runs), *extra],
            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=ROOT,
            env={**os.environ, "COLUMNS": "200"})
        self.lines: queue.Queue = queue.Queue()
        self.text: list[str] = []
        self.waiting = threading.Event()
        threading.Thread(target=self._pump, args=(self.proc.stdout, self.lines), daemon=True).start()
        threading.Thread(target=self._watching, daemon=True).start()

    @staticmethod
    def _pump(stream, q) -> None:
        for line in stream:
            q.put(line.rstrip("\n"))
        q.put(None)

    def _watching(self) -> None:
        for line in self.proc.stderr:
            if line.startswith("-- watching"):
                self.waiting.set()

    def next_result(self) -> tuple[str, list[str]]:
        """The next report's header status and every line of that report."""
        deadline = time.monotonic() + DEADLINE_S
        report: list[str] = []
        status = None
        while time.monotonic() < deadline:
            try:
                line = self.lines.get(timeout=0.2)
            except queue.Empty:
                if status and self.lines.empty() and (self.waiting.is_set() or self.proc.poll() is not None):
                    return status, report
                continue
            if line is None:
                break
            self.text.append(line)
            m = HEADER.match(line)
            if m and status:
                raise AssertionError(f"two reports without a wait between them: {self.text}")
            if m:
                status = m.group(3)
            if status:
                report.append(line)
        if status:
            return status, report
        raise AssertionError(f"no report within {DEADLINE_S} s: {self.text}")

    def saved(self, folder: Path, name: str, text: str) -> None:
        """Write ``name`` as an editor does (a new file renamed into place) once the watch waits."""
        assert self.waiting.wait(DEADLINE_S), "the watch never said it was waiting"
        self.waiting.clear()
        tmp = folder / f".{name}.new"
        tmp.write_text(text)
        os.replace(tmp, folder / name)

    def finish(self) -> int:
        try:
            return self.proc.wait(timeout=DEADLINE_S)
        finally:
            if self.proc.poll() is None:
                self.proc.kill()
                self.proc.wait()


@pytest.fixture
def folder(tmp_path):
    for f in CORRECT.iterdir():
        (tmp_path / f.name).write_bytes(f.read_bytes())
    return tmp_path


def test_watch_regrades_on_save_and_shows_a_compile_error_at_once(folder):
    frag = (folder / "phong.frag").read_text()
    w = Watch(folder, 3)
    try:
        status, report = w.next_result()
        assert status == "PASS"
        w.saved(folder, "phong.frag", frag + "\nthis is not glsl(\n")
        status, report = w.next_result()
        assert status == "FAIL"
        assert any("phong.frag changed: graded again" in line for line in w.text)
        text = "\n".join(report)
        assert "Compile errors" in text and "phong.frag:" in text
        assert "not graded: the shaders did not compile" in text
        w.saved(folder, "phong.frag", frag)
        status, report = w.next_result()
        assert status == "PASS"  # the same warm worker, the same report as the first
    finally:
        code = w.finish()
    assert code == 0  # the last grade passed, and --watch-runs stopped it


# A fragment shader that runs far longer than the --timeout below: llvmpipe ends each
# loop after 65535 iterations, so the loops are nested to multiply them.  It loops only
# on the left edge of the picture, away from the pace sample (grading/pace.py, which
# would call it too-slow at once), so that it is the time limit that stops it.
SLOW_FRAGMENT = """#version 330 core
out vec4 fragColor;
uniform float spin;
void main() {
    float x = 0.0;
    for (int i = 0; i < 60000 && gl_FragCoord.x < 12.0; ++i)
        for (int j = 0; j < 60000; ++j)
            x += sin(x + float(i * j) + spin);
    fragColor = vec4(x, x, x, 1.0);
}
"""


def test_a_shader_that_hangs_times_out_and_the_next_save_is_graded_by_a_new_worker(folder):
    frag = (folder / "phong.frag").read_text()
    (folder / "phong.frag").write_text(SLOW_FRAGMENT)
    # 6 s: a fresh worker grades the correct shaders in about 2.5 s on a quiet machine, 3.5 s on
    # the loaded two-core one; the slow shader needs hours.
    w = Watch(folder, 2, "--timeout", "6")
    try:
        status, report = w.next_result()
        assert status == "FAIL"
        assert "longer than 6 s" in "\n".join(report)
        w.saved(folder, "phong.frag", frag)
        status, report = w.next_result()
        assert status == "PASS"
    finally:
        code = w.finish()
    assert code == 0
