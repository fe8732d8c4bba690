"""What a grade that needs no repair search leaves unimported (issue 25: the cold path).

The search's module pulls in its operators and the GLSL parser (about 0.15 s of a cold
worker's start); a passing submission, or a failing one graded with the search off
(``--repair-budget 0``), must not pay for it."""
import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]

CODE = """
import sys
sys.path.insert(0, sys.argv[1])
from grader.grading.session import GradingSession
from grader.io.labs import find_lab
from grader.model.request import GradingRequest
session = GradingSession(disk_cache=False)
lab = find_lab("lighting-terms")
passing = session.grade(GradingRequest.of(lab), sys.argv[2])
failing = session.grade(GradingRequest.of(lab, repair_budget=0), sys.argv[3])
print(all(c.passed for c in passing.checks), any(not c.passed for c in failing.checks),
      "grader.grading.repair" in sys.modules, "grader.diagnose.repairs" in sys.modules)
"""


def test_no_search_no_search_module():
    passing = ROOT / "examples" / "submissions" / "phong-correct"
    failing = ROOT / "tests" / "submissions" / "repairs" / "a-lt-specular-phong-reflect"
    run = subprocess.run([sys.executable, "-c", CODE, str(ROOT), str(passing), str(failing)],
                         capture_output=True, text=True, timeout=300, env=os.environ.copy())
    assert run.stdout.split() == ["True", "True", "False", "False"], run.stderr[-2000:]


CLI_CODE = """
import sys
sys.path.insert(0, sys.argv[1])
from grader.cli import main
before = sorted(m for m in sys.modules if m.startswith("grader.commands."))
names = main.list_commands(None)
loaded = {n: main.get_command(None, n).name for n in names}
print(before, names == sorted(loaded) and all(n == loaded[n] for n in names), len(names))
"""


def test_the_command_line_imports_a_command_module_only_when_its_command_is_asked_for():
    """`glgrade check`'s parent, beside its worker's start, imports none of grader/commands' command
    modules; every command is still listed and loads under the name it is listed by."""
    run = subprocess.run([sys.executable, "-c", CLI_CODE, str(ROOT)], capture_output=True, text=True, timeout=120,
                         env=os.environ.copy())
    assert run.stdout.split(" True ") == ["['grader.commands.options']", "16\n"], run.stdout + run.stderr[-2000:]
