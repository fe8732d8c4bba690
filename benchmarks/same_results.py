"""Are a speed change's results the same?  Grades the same submissions with two trees of glgrade
and says whether anything but times differs (issue 25: every cut keeps every result).

    .venv/bin/python benchmarks/same_results.py dump TREE OUT.json     # grade with TREE's glgrade
    .venv/bin/python benchmarks/same_results.py diff A.json B.json      # nothing but times may differ

``dump`` runs a fresh process on TREE's ``grader`` package (a checkout, or ``git archive`` of an
older commit unpacked somewhere) and grades, with this checkout's .venv:

- ``grade``: in one warm GradingSession (hidden checks on, seed 1, ``--repair-budget 0``, the
  pictures of failed checks written), class_command.py's failing class (32 of lighting-terms),
  the five examples of examples/submissions/README.md and tests/submissions/corpus, each against the lab its
  case names; the JSON of each result, and the bytes of each picture (sha256), are kept;
- ``batch``: ``glgrade batch`` of the failing class through TREE's launcher (2 jobs, seed 7,
  ``--repair-budget 0``, default images): every feedback/*.json, grades.csv, each stored
  result_json of results.sqlite, the pictures' sha256 and the class report's text (its plots'
  pixels left out: they are compared as decoded images, by their sizes and sha256 of pixels).

Times (any key holding "time" or ending in "_s", the timings, the wall) are set to 0 before comparing;
the folder paths of the two runs' scratch folders are replaced by one name.  Two runs of the
same tree still differ in 11 places, which ``diff`` lists like any other (so compare a change
against that): the class report's order of failing checks with equal counts (the order the
workers finished them), its render-time plot, and the pictures of the corpus case
black-output-commented (its output is never written: undefined, and so not the same twice).
"""
from __future__ import annotations

import hashlib
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent

CHILD = r"""
import hashlib, json, sys, tomllib
from dataclasses import replace
from pathlib import Path
tree, out, subs, scratch = sys.argv[1:5]
sys.path.insert(0, tree)
import grader
assert Path(grader.__file__).resolve().parent == Path(tree).resolve() / "grader", grader.__file__
from grader.grading.session import GradingSession
from grader.io.labs import find_lab
from grader.model.request import GradingRequest

session = GradingSession()
cases = []
for folder in sorted(Path(subs).iterdir()):
    cases.append((folder.name, "lighting-terms", folder))
for lab, example in [("lighting-terms", "phong-correct"), ("light-sources", "phong-correct"),
                     ("normals", "phong-correct"), ("shading-modes", "shading-modes-correct"),
                     ("colour-models", "colour-models-correct")]:  # examples/submissions/README.md's five
    cases.append(("examples/" + lab + "/" + example, lab, Path(tree, "examples", "submissions", example)))
for meta in sorted(Path(tree, "tests", "submissions", "corpus").glob("*/expected.toml")):
    cases.append(("corpus/" + meta.parent.name, tomllib.loads(meta.read_text())["lab"], meta.parent))
labs = {}
results = {}
for name, lab_id, folder in cases:
    if lab_id not in labs:
        labs[lab_id] = find_lab(lab_id)
    art = Path(scratch, "art", name.replace("/", "_"))
    request = GradingRequest.of(labs[lab_id], include_hidden=True, seed=1, repair_budget=0.0, images=True,
                                artifacts=art, passed_images=False)
    result = session.grade(request, folder)
    d = result.to_dict(images=True)
    pictures = {}
    for c in d["checks"]:
        for k, v in sorted((c.get("images") or {}).items()):
            pictures[c["id"] + "." + k] = hashlib.sha256(Path(v).read_bytes()).hexdigest()
    results[name] = {"result": d, "pictures": pictures}
Path(out).write_text(json.dumps(results, sort_keys=True, indent=1, default=str))
"""


def _zero_times(value, key=""):
    if isinstance(value, dict):
        return {k: (0 if ("time" in k.lower() or k.endswith("_s") or k in ("wall", "started_at", "finished_at")) and
                    isinstance(v, (int, float, str)) else
                    {} if k == "timings" else _zero_times(v, k)) for k, v in value.items()}
    if isinstance(value, list):
        return [_zero_times(v, key) for v in value]
    return value


def _plain(text: str, scratch: str) -> str:
    return text.replace(scratch, "SCRATCH")


def _timeless(html: str) -> str:
    """A page with its times (``242 ms``, ``1.3 s``, ``2.1 s/check``) said as ``T``."""
    return re.sub(r"\b\d+(?:[.,]\d+)?(?:\u202f|\xa0| )?(?:ms|s)\b", "T", html)


def _decoded_images(html: str) -> tuple[str, list]:
    """The class report's text with each embedded PNG replaced by a placeholder, and the PNGs' pixels' digests."""
    import base64
    import io

    import numpy as np

    found = []

    def one(m):
        data = base64.b64decode(m.group(1))
        try:
            from PIL import Image

            arr = np.asarray(Image.open(io.BytesIO(data)))
            found.append([list(arr.shape), hashlib.sha256(arr.tobytes()).hexdigest()])
        except ImportError:
            found.append(hashlib.sha256(data).hexdigest())
        return "data:image/png;base64,PNG"

    return re.sub(r"data:image/png;base64,([A-Za-z0-9+/=]+)", one, html), found


def dump(tree: Path, out: Path, what: str) -> None:
    sys.path.insert(0, str(HERE))
    from class_command import make_class

    scratch = Path(tempfile.mkdtemp(prefix="glgrade-same-"))
    try:
        env = {**os.environ, "GLGRADE_CACHE_DIR": str(scratch / "cache")}
        subs = make_class("failing", scratch / "subs", "same", scratch)
        data = {}
        if what in ("grade", "all"):
            graded = scratch / "graded.json"
            subprocess.run([sys.executable, "-c", CHILD, str(tree), str(graded), str(subs), str(scratch)], check=True,
                           env=env, cwd=scratch)
            data["grade"] = _zero_times(json.loads(_plain(graded.read_text(), str(scratch))))
        if what in ("batch", "all"):
            res = scratch / "res"
            launch = (f"import sys; sys.path.insert(0, {str(tree)!r}); sys.argv[0] = 'glgrade'; "
                      "from grader.launcher import main; main()")
            proc = subprocess.run([sys.executable, "-c", launch, "batch", "lighting-terms", str(subs), "--out", str(res),
                                   "--jobs", "2", "--seed", "7", "--repair-budget", "0", "--no-progress"],
                                  env=env, cwd=scratch, capture_output=True, text=True)
            if proc.returncode not in (0, 1):
                raise SystemExit(proc.stdout[-2000:] + proc.stderr[-2000:])
            import sqlite3

            b = {"feedback": {}, "pictures": {}}
            for f in sorted((res / "feedback").iterdir()):
                text = _plain(f.read_text(), str(scratch))
                b["feedback"][f.name] = _zero_times(json.loads(text)) if f.suffix == ".json" else _timeless(text)
            b["grades.csv"] = (res / "grades.csv").read_text()
            report, plots = _decoded_images(_plain((res / "class-report.html").read_text(), str(scratch)))
            b["class-report"], b["plots"] = _timeless(report), plots
            conn = sqlite3.connect(res / "results.sqlite")
            b["stored"] = {s: _zero_times(json.loads(_plain(j, str(scratch))))
                           for s, j in conn.execute("SELECT student, result_json FROM submissions ORDER BY student")}
            b["checks_table"] = [[*r[:6], _zero_times(json.loads(r[6])), r[7]] for r in conn.execute(
                "SELECT s.student, c.position, c.check_id, c.passed, c.score, c.message, c.metrics_json, c.diagnoses "
                "FROM checks c JOIN submissions s ON s.id = c.submission_id ORDER BY s.student, c.position")]
            for p in sorted((res / "artifacts").rglob("*")):
                if p.is_file():
                    b["pictures"][str(p.relative_to(res))] = hashlib.sha256(p.read_bytes()).hexdigest()
            data["batch"] = b
        out.write_text(json.dumps(data, sort_keys=True, indent=1))
        print(f"{out}: " + ", ".join(f"{k}: {len(v.get('feedback', v))} entries" for k, v in data.items()))
    finally:
        shutil.rmtree(scratch, ignore_errors=True)


def diff(a: Path, b: Path) -> int:
    A, B = json.loads(a.read_text()), json.loads(b.read_text())
    problems = []

    def walk(x, y, where):
        if type(x) is not type(y):
            problems.append(f"{where}: {str(x)[:200]!r} != {str(y)[:200]!r}")
        elif isinstance(x, dict):
            for k in sorted(set(x) | set(y)):
                if k not in x or k not in y:
                    problems.append(f"{where}/{k}: only in {'B' if k not in x else 'A'}")
                else:
                    walk(x[k], y[k], f"{where}/{k}")
        elif isinstance(x, list) and len(x) == len(y):
            for i, (p, q) in enumerate(zip(x, y)):
                walk(p, q, f"{where}[{i}]")
        elif x != y:
            problems.append(f"{where}: {str(x)[:200]!r} != {str(y)[:200]!r}")

    walk(A, B, "")
    for p in problems[:40]:
        print(p)
    where = {}
    for p in problems:
        key = re.sub(r"\[\d+\]", "[]", p.split(": ", 1)[0])
        where[key] = where.get(key, 0) + 1
    for key, n in sorted(where.items()):
        print(f"{n:6} at {key}")
    counts = {k: len(v) if not isinstance(v, dict) or "feedback" not in v else len(v["feedback"]) for k, v in A.items()}
    print(f"{len(problems)} difference(s); compared {counts}")
    return 1 if problems else 0


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    if argv[:1] == ["dump"] and len(argv) in (3, 4):
        dump(Path(argv[1]).resolve(), Path(argv[2]), argv[3] if len(argv) == 4 else "all")
        return 0
    if argv[:1] == ["diff"] and len(argv) == 3:
        return diff(Path(argv[1]), Path(argv[2]))
    print(__doc__)
    return 2


if __name__ == "__main__":
    sys.exit(main())
