"""Do two OpenGL drivers grade alike?  The examples and both diagnosis corpora, graded on each.

    .venv/bin/python scripts/driver_compare.py [--drivers llvmpipe softpipe] [--sets examples corpus repairs]
                                               [--markdown] [--keep DIR]

Each driver grades in a process of its own, the two at once (Mesa's GALLIUM_DRIVER picks
the software rasteriser; ``native`` leaves the environment as it is and grades on EGL's
default device), through the same GradingSession a worker uses, with the disk cache off so
that every reference is rendered on that driver:

- ``examples``: every example of examples/submissions, hidden checks included (seed 3);
- ``corpus``: every case of tests/submissions/corpus, the same way;
- ``repairs``: every case of tests/submissions/repairs (the repair search's corpus) through
  its own course profile, its visible checks (seed 3), as scripts/repair_corpus_table.py
  grades them, with the repair search on.

It then prints:

- every difference in what a student is told per check: passed or not, the image-level
  findings' kinds, the named mistakes in order, the verified repairs (file, line, column,
  operator, the change, the checks each fixes), and the submission's verdicts;
- per scene, reference program and term, how far the two drivers' references are apart:
  the largest absolute difference of R, G, B on pixels both cover (in 1/255), and the
  pixels only one of them covers (docs/oracles.md, "Across drivers").

Exit status 1 when a verdict or a named cause differs.
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import tomllib
from pathlib import Path

import numpy as np
from grader.model.request import GradingRequest

ROOT = Path(__file__).resolve().parents[1]
CORPUS = ROOT / "tests" / "submissions" / "corpus"
REPAIRS = ROOT / "tests" / "submissions" / "repairs"
EXAMPLES = ROOT / "examples" / "submissions"
SETS = ("examples", "corpus", "repairs")


def cases(sets=SETS) -> list[tuple[str, str, str | None, Path, bool]]:
    """(name, lab id, interface profile, folder, hidden checks too) of each set asked for."""
    import re

    out = []
    if "examples" in sets:
        rows = re.findall(r"^\| `([\w-]+)` \| `([\w-]+)/`", (EXAMPLES / "README.md").read_text(), re.M)
        out += [(f"example/{folder}", lab, None, EXAMPLES / folder, True) for lab, folder in rows]
    if "corpus" in sets:
        for folder in sorted(p for p in CORPUS.iterdir() if (p / "expected.toml").is_file()):
            lab = tomllib.loads((folder / "expected.toml").read_text())["lab"]
            out.append((f"corpus/{folder.name}", lab, None, folder, True))
    if "repairs" in sets:
        for folder in sorted(p.parent for p in REPAIRS.glob("*/fault.toml")):
            case = tomllib.loads((folder / "fault.toml").read_text(encoding="utf-8"))
            out.append((f"repairs/{folder.name}", case["lab"], case.get("interface"), folder, False))
    return out


def signature(result) -> dict:
    """What a student is told, without the figures: these must not depend on the driver."""
    return {
        "verdicts": sorted(str(v.id) for v in result.errors),
        "checks": {c.id: {"passed": c.passed,
                          "findings": [f.kind for f in c.findings],
                          "named": [d.id for d in c.diagnoses],
                          "repairs": [[r.file, r.line, r.column, r.operator, r.change, list(r.fixes)]
                                      for r in c.repairs]} for c in result.checks},
    }


def dump(out: Path, sets, reverse: bool = False, skip: int = 0, only=()) -> None:
    """Grade every case on this process's driver; write signatures and references under ``out``."""
    from grader.grading.session import GradingSession
    from grader.io.labs import find_lab
    from grader.io.profiles import load_profile

    # The repair search's budget far above what it needs, so that what it verifies depends on
    # the code and the driver, not on how fast the driver is (it stops at a trial count).
    session = GradingSession(disk_cache=False, repair_budget=600)
    sigs = {"renderer": session.renderer, "cases": {}}
    todo = [c for c in cases(sets) if not only or c[0].split("/", 1)[1] in only]
    for name, lab_id, interface, folder, hidden in (todo[::-1] if reverse else todo)[skip:]:
        lab = find_lab(lab_id)
        if interface:
            lab = lab.with_interface(load_profile(interface), interface)
        sigs["cases"][name] = signature(session.grade(GradingRequest.of(lab, include_hidden=hidden, seed=3), folder))
        # Written after every case, so that a run cut short still compares what both drivers graded.
        (out / "signatures.part").write_text(json.dumps(sigs, indent=1, sort_keys=True))
        (out / "signatures.part").replace(out / "signatures.json")
    arrays = {}
    for state in session._scenes.values():
        for (program, term), image in state.references.items():
            label = f"{state.key[0]}|{'+'.join(map(str, state.key[1])) or '-'}|{program}|{term}"
            arrays[label + "|colour"] = image.colour
            arrays[label + "|coverage"] = image.coverage
            masks = state.masks.get((program, term))
            if masks is not None:  # where a comparison tolerates a step (edges) or ignores the pixel
                arrays[label + "|skip"] = masks.band | masks.dont_care
    np.savez_compressed(out / "references.npz", **arrays)
    (out / "signatures.json").write_text(json.dumps(sigs, indent=1, sort_keys=True))


# A driver as Mesa is told to be it; "softpipe-4.5" is softpipe made to offer OpenGL 4.5 and
# GLSL 4.50 (Mesa's own override), so that a #version 450 shader compiles on it at all.
DRIVER_ENV = {"llvmpipe": {"GALLIUM_DRIVER": "llvmpipe"}, "softpipe": {"GALLIUM_DRIVER": "softpipe"},
              "softpipe-4.5": {"GALLIUM_DRIVER": "softpipe", "MESA_GL_VERSION_OVERRIDE": "4.5",
                               "MESA_GLSL_VERSION_OVERRIDE": "450"}}


def start_driver(driver: str, out: Path, sets, only=()) -> subprocess.Popen:
    env = dict(os.environ)
    if driver != "native":
        env.update(DRIVER_ENV[driver], LIBGL_ALWAYS_SOFTWARE="1")
    out.mkdir(parents=True, exist_ok=True)
    return subprocess.Popen([sys.executable, __file__, "--dump", str(out), "--sets", *sets,
                             *(["--only", *only] if only else [])], env=env)


def compare(a: Path, b: Path, markdown: bool, *more_b: Path) -> int:
    sa, sb = (json.loads((p / "signatures.json").read_text()) for p in (a, b))
    for extra in more_b:  # the same driver's other dumps (a second process from the end): their cases too
        sb["cases"].update(json.loads((extra / "signatures.json").read_text())["cases"])
    print(f"A: {sa['renderer']}\nB: {sb['renderer']}")
    differ = 0
    both = [name for name in sa["cases"] if name in sb["cases"]]
    for name in both:
        ca, cb = sa["cases"][name], sb["cases"][name]
        if ca != cb:
            differ += 1
            print(f"DIFFERS {name}:\n  A {ca}\n  B {cb}")
    n_checks = sum(len(sa["cases"][name]["checks"]) for name in both)
    n_repairs = sum(len(c["repairs"]) for name in both for c in sa["cases"][name]["checks"].values())
    n_named = sum(len(c["named"]) for name in both for c in sa["cases"][name]["checks"].values())
    print(f"{len(both)} submissions graded on both ({len(sa['cases'])} on A, {len(sb['cases'])} on B), {n_checks} "
          f"checks, {n_named} named causes, {n_repairs} verified repairs: {differ} submission(s) told differently")
    if not all((p / "references.npz").is_file() for p in (a, b)):
        print("references: not compared (a run was cut short before it wrote them)")
        return 1 if differ else 0
    ra, rb = np.load(a / "references.npz"), np.load(b / "references.npz")
    rows: dict[tuple[str, str], list[float]] = {}
    for key in sorted(k for k in ra.files if k.endswith("|colour")):
        if key not in rb.files:
            continue
        scene, vary, program, term, _ = key.split("|")
        cov_a, cov_b = ra[key.replace("|colour", "|coverage")], rb[key.replace("|colour", "|coverage")]
        skip_key = key.replace("|colour", "|skip")
        skip = ra[skip_key] if skip_key in ra.files else np.zeros_like(cov_a)
        both = cov_a & cov_b
        diff = np.abs(ra[key][..., :3].astype(np.float64) - rb[key][..., :3]).max(axis=-1)
        diff[~np.isfinite(diff)] = 0.0  # undefined in the equation: don't-care on both
        row = rows.setdefault((scene + ("" if vary == "-" else f" ({vary})"), term), [0.0, 0.0, 0, 0])
        row[0] = max(row[0], float(diff[both].max(initial=0.0)) * 255)
        row[1] = max(row[1], float(diff[both & ~skip].max(initial=0.0)) * 255)
        row[2] = max(row[2], int(np.count_nonzero(cov_a != cov_b)))
        row[3] = max(row[3], int(np.count_nonzero(both)))
    if markdown:
        print("\n| scene | term | max abs RGB difference (1/255) | off edges and don't-care | "
              "pixels covered by one only | pixels compared |")
        print("|---|---|---|---|---|---|")
        for (scene, term), (worst, inner, cov, n) in sorted(rows.items()):
            print(f"| {scene} | {term} | {worst:.3f} | {inner:.3f} | {cov} | {n} |")
    else:
        for (scene, term), (worst, inner, cov, n) in sorted(rows.items()):
            print(f"{scene:40s} {term:12s} max {worst:8.3f}/255 (off edges {inner:6.3f})  "
                  f"coverage differs on {cov:4d} of {n} px")
    overall = max((r[0] for r in rows.values()), default=0.0)
    inner = max((r[1] for r in rows.values()), default=0.0)
    print(f"largest reference difference: {overall:.3f}/255, {inner:.3f}/255 off edges and don't-care, "
          f"over {len(rows)} scene/term pairs")
    return 1 if differ else 0


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--drivers", nargs=2, default=["llvmpipe", "softpipe"], choices=[*DRIVER_ENV, "native"])
    parser.add_argument("--only", nargs="+", default=(), metavar="CASE", help="these cases only (folder names)")
    parser.add_argument("--sets", nargs="+", choices=SETS, default=list(SETS))
    parser.add_argument("--markdown", action="store_true")
    parser.add_argument("--dump", type=Path, help=argparse.SUPPRESS)
    parser.add_argument("--keep", type=Path, help="keep both drivers' dumps in this folder")
    parser.add_argument("--compare", nargs="+", type=Path, metavar="DUMP",
                        help="compare dumps kept earlier (--keep), finished or cut short: A, B, and more "
                             "dumps of B's driver whose cases join B's")
    parser.add_argument("--reverse", action="store_true", help=argparse.SUPPRESS)  # --dump from the last case
    parser.add_argument("--skip", type=int, default=0, help=argparse.SUPPRESS)  # --dump: leave out the first N
    args = parser.parse_args()
    if args.dump:
        sys.path.insert(0, str(ROOT))
        dump(args.dump, args.sets, args.reverse, args.skip, args.only)
        return 0
    if args.compare:
        a, b, *more = args.compare
        return compare(a, b, args.markdown, *more)
    with tempfile.TemporaryDirectory() as tmp:
        base = args.keep or Path(tmp)
        outs = [base / d for d in args.drivers]
        procs = [start_driver(driver, out, args.sets, args.only) for driver, out in zip(args.drivers, outs)]
        if any([p.wait() != 0 for p in procs]):  # both waited for, whichever fails
            raise SystemExit("a driver's grading process failed (its error is above)")
        return compare(*outs, args.markdown)


if __name__ == "__main__":
    sys.exit(main())
