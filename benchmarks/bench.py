"""``glgrade bench`` (a developer tool, in the source checkout only): accuracy, verdicts and run time against the grading resolution.

Two measurements (docs/benchmarks.md shows their results):

- ``run_bench``: for each scene, shading mode and size, the reference's error
  against the float64 oracle (largest channel error on covered pixels outside
  the don't-care set), the verdict of a correct and of a faulty submission on
  one full-equation check, and the time of each grading step (context, compile,
  render, readback, compare, diagnose).
- ``catalogue_sweep``: every lighting lab graded at each size with its correct
  submissions and with every mutant of its catalogue turned into student files;
  ``SweepResult.choose()`` is the smallest size whose verdicts equal the
  largest size's, the rule behind ``grading.DEFAULT_RESOLUTION``.

Everything runs on one GL context; nothing here is used by grading itself.
"""
from __future__ import annotations

import json
import tempfile
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Callable, Iterable, Optional

import numpy as np

from grader.compare.masks import CONE_EPS, TERMINATOR_EPS, degenerate_triangles
from grader.compare.metrics import compare_images
from grader.compare.oracle import as_uploaded, shade
from grader.compare.probe_oracle import corner_dont_care, degenerate_by_object, eye_corners, shade_probe
from grader.diagnose.match import rank_mutants
from grader.diagnose.submission import write_reference_submission
from grader.gl.program import build_program
from grader.io.locations import project_root
from grader.io.scenes import list_scenes
from grader.io.shaders import student_sources
from grader.model import matrices
from grader.model.lab import LabSpec, ProgramSpec, Tolerance
from grader.model.request import GradingRequest

SIZES = (64, 128, 256, 512, 1024)
SHADINGS = ("phong", "gouraud", "flat")
STEPS = ("context", "compile", "render", "readback", "compare", "diagnose")
DEFAULT_MUTANT = "half-vector-not-normalized"
PHONG_CORRECT = Path("examples") / "submissions" / "phong-correct"

Progress = Optional[Callable[[str], None]]


def scene_names(spec: Optional[str]) -> list[str]:
    """``None``/"top": the scenes of scenes/; "extreme": scenes/extreme/; "all": both; else a comma list."""
    spec = (spec or "top").strip()
    sets = {"top": lambda: [p.stem for p in list_scenes()],
            "extreme": lambda: [f"extreme/{p.stem}" for p in list_scenes("extreme")]}
    sets["all"] = lambda: sets["top"]() + sets["extreme"]()
    names: list[str] = []
    for part in (p.strip() for p in spec.split(",") if p.strip()):
        names.extend(sets[part]() if part in sets else [part])
    return names


def _unbind(ctx) -> None:
    """Bind the default framebuffer before releasing a renderer: moderngl re-binds the
    framebuffer that was current when it makes the next one, and a deleted name is
    GL_INVALID_OPERATION."""
    ctx.detect_framebuffer(0).use()


# -- the reference against the oracle --------------------------------------------
@dataclass
class ReferenceError:
    max_error: float  # on covered pixels outside don't-care
    covered: int
    compared: int
    dont_care: dict[str, int]


def _degenerate(state) -> list[np.ndarray]:
    return degenerate_by_object(state.renderer.meshes, state.renderer.view_model)


def phong_reference_error(state, reference) -> ReferenceError:
    """phong.frag against the oracle evaluated at what it received (the probe), per pixel."""
    oracle = shade_probe(state.probe, as_uploaded(state.scene), _degenerate(state))
    covered = reference.coverage
    compared = covered & ~oracle.dont_care
    err = np.abs(reference.colour.astype(np.float64) - oracle.colour).max(axis=-1)[compared]
    return ReferenceError(float(err.max()) if err.size else 0.0, int(covered.sum()), int(compared.sum()),
                          oracle.reasons)


def vertex_reference_error(state, reference, flat: bool) -> ReferenceError:
    """gouraud/flat against the oracle lit at every corner, rasterised by the grader's vertex_colour program."""
    scene, renderer = as_uploaded(state.scene), state.renderer
    colours, corner_reasons = [], []
    for obj, soup, vm in zip(scene.objects, renderer.meshes, renderer.view_model):
        P = eye_corners(soup.positions, vm)
        N = soup.normals.astype(np.float64) @ matrices.normal_matrix(vm).T
        s = shade(P, N, scene.lighting, obj.material)
        colours.append(np.nan_to_num(s.colour, nan=0.0, posinf=1.0, neginf=0.0))
        corner_reasons.append({"terminator": s.terminator < TERMINATOR_EPS, "cone-edge": s.cone_edge < CONE_EPS,
                               "undefined": s.undefined, "degenerate": np.repeat(degenerate_triangles(P), 3)})
    image = renderer.render_vertex_colours(colours, flat)
    dont_care, counts = corner_dont_care(state.probe, corner_reasons, flat)
    covered = reference.coverage
    compared = covered & ~dont_care
    err = np.abs(reference.colour.astype(np.float64) - image.colour.astype(np.float64)).max(axis=-1)[compared]
    return ReferenceError(float(err.max()) if err.size else 0.0, int(covered.sum()), int(compared.sum()), counts)


# -- one bench row ---------------------------------------------------------------------
@dataclass
class BenchRow:
    scene: str
    shading: str
    size: int  # image width in pixels (height keeps the scene's aspect)
    covered: int
    compared: int
    ref_error: float  # reference vs float64 oracle, outside don't-care
    dont_care: dict[str, int]
    correct: str  # verdict of the correct submission: pass / lighting / geometry / nan-output
    correct_severity: float
    faulty: str
    faulty_severity: float
    mutant: str
    diagnosis: str  # best diagnosis of the faulty submission ("" if none)
    # step -> seconds: STEPS, plus "reference" (the warm state: reference render, probe, masks) and
    # "diagnose_warm" (ranking with the mutant renders already cached, as in a warm worker)
    times: dict[str, float] = field(default_factory=dict)

    @property
    def check_s(self) -> float:
        """Grading one check of one submission at this size: draw, readback and compare."""
        return self.times["render"] + self.times["readback"] + self.times["compare"]


@dataclass
class BenchReport:
    rows: list[BenchRow]
    context_s: float
    renderer: str
    sizes: tuple[int, ...]
    wall_s: float = 0.0

    @classmethod
    def from_dict(cls, d: dict) -> "BenchReport":
        fields = BenchRow.__dataclass_fields__
        rows = [BenchRow(**{k: v for k, v in r.items() if k in fields}) for r in d["rows"]]
        return cls(rows, d["context_s"], d["renderer"], tuple(d["sizes"]), d.get("wall_s", 0.0))

    def to_dict(self) -> dict:
        return {"renderer": self.renderer, "context_s": self.context_s, "sizes": list(self.sizes),
                "wall_s": self.wall_s, "rows": [asdict(r) | {"check_s": r.check_s} for r in self.rows]}


def _programs_lab(shading: str) -> LabSpec:
    spec = ProgramSpec(shading, f"{shading}.vert", f"{shading}.frag", shading)
    return LabSpec(id=f"bench-{shading}", title="bench", kind="lighting", root=project_root(),
                   files=(spec.vertex, spec.fragment), programs=(spec,))


def submissions(folder: Path, mutant: str) -> dict[str, dict[str, Path]]:
    """Per shading, a correct and a faulty submission folder (the faulty one: ``mutant`` as student files)."""
    out = {}
    for shading in SHADINGS:
        lab = _programs_lab(shading)
        correct = project_root() / PHONG_CORRECT if shading == "phong" else \
            write_reference_submission(lab, folder / f"{shading}-correct")
        out[shading] = {"correct": correct,
                        "faulty": write_reference_submission(lab, folder / f"{shading}-{mutant}", mutant)}
    return out


def _compile(ctx, folder: Path, shading: str):
    t0 = time.perf_counter()
    program = build_program(ctx, *student_sources(folder, f"{shading}.vert", f"{shading}.frag"), program=shading)
    return program, time.perf_counter() - t0


def diagnosis_mutants(shading: str) -> list[str]:
    """What a lab diagnoses with for this shading: the mutant list of the first lab grading it
    (lighting-terms for phong, shading-modes for gouraud and flat), else the whole catalogue."""
    from grader.diagnose.catalogue import load_catalogue
    from grader.io.labs import list_labs

    catalogue = load_catalogue()
    for lab in list_labs():
        if lab.kind == "lighting" and any(p.reference == shading for p in lab.programs):
            return [m for m in lab.mutants if m in catalogue and catalogue[m].applies_to(shading)]
    return [m for m, mu in catalogue.items() if mu.applies_to(shading)]


def bench_row(session, state, shading: str, folders: dict[str, Path], mutant: str,
              tol: Tolerance = Tolerance(), diagnose_with: Optional[list[str]] = None) -> BenchRow:
    """One (scene, shading, size): ``state`` is a SceneState at the size, ``session`` compiles and caches programs."""
    name = state.scene.name
    t0 = time.perf_counter()
    reference = session.reference_render(state, shading, "full")
    masks = state.mask(shading, "full")
    t_reference = time.perf_counter() - t0
    err = phong_reference_error(state, reference) if shading == "phong" else \
        vertex_reference_error(state, reference, shading == "flat")
    times: dict[str, float] = {"reference": t_reference}
    verdicts = {}
    for kind in ("correct", "faulty"):
        program, t_build = _compile(session.ctx, folders[kind], shading)
        try:
            # llvmpipe compiles (JITs) a program at its first draw: that draw, less a
            # second one, is compile time too.
            first = state.renderer.render(program)
            image = state.renderer.render(program)
            t_compile = t_build + max(first.timings["draw"] - image.timings["draw"], 0.0)
            t1 = time.perf_counter()
            cmp = compare_images(image.colour, image.coverage, reference.colour, masks, tol)
            t_compare = time.perf_counter() - t1
            diagnosis = ""
            if kind == "faulty" and cmp.verdict == "lighting":
                ids = diagnose_with if diagnose_with is not None else diagnosis_mutants(shading)
                messages = {m: session.catalogue[m].message for m in ids}
                t2 = time.perf_counter()
                images = {m: session.mutant_render(state, m, shading, "full").colour for m in ids}
                t3 = time.perf_counter()
                found = rank_mutants(image.colour, image.coverage, reference.colour, images, messages, masks, tol,
                                     cmp.severity)
                t4 = time.perf_counter()
                # cold: the mutants rendered for this scene first; warm: they are cached (a warm worker)
                times["diagnose"], times["diagnose_warm"] = t4 - t2, t4 - t3
                diagnosis = found[0].id if found else ""
        finally:
            program.release()
        verdicts[kind] = (cmp.verdict, float(cmp.severity), diagnosis)
        if kind == "correct":
            times.update(compile=t_compile, render=image.timings["draw"], readback=image.timings["readback"],
                         compare=t_compare)
    times.setdefault("diagnose", 0.0)
    times.setdefault("diagnose_warm", 0.0)
    return BenchRow(scene=name, shading=shading, size=state.scene.width, covered=err.covered,
                    compared=err.compared, ref_error=err.max_error, dont_care=err.dont_care,
                    correct=verdicts["correct"][0], correct_severity=verdicts["correct"][1],
                    faulty=verdicts["faulty"][0], faulty_severity=verdicts["faulty"][1], mutant=mutant,
                    diagnosis=verdicts["faulty"][2], times=times)


def run_bench(scenes: Iterable[str], shadings: Iterable[str] = SHADINGS, sizes: Iterable[int] = SIZES,
              mutant: str = DEFAULT_MUTANT, ctx=None, progress: Progress = None) -> BenchReport:
    import warnings

    from grader.gl.context import create_context, renderer_info
    from grader.io.scenes import SceneWarning, load_scene_by_name
    from grader.grading.session import GradingSession, at_resolution
    from grader.grading.scene_state import SceneState

    t_start = time.perf_counter()
    context_s = 0.0
    if ctx is None:
        t0 = time.perf_counter()
        ctx = create_context()
        context_s = time.perf_counter() - t0
    scenes, shadings, sizes = list(scenes), list(shadings), tuple(sizes)
    rows: list[BenchRow] = []
    with tempfile.TemporaryDirectory(prefix="glgrade-bench-") as tmp, warnings.catch_warnings():
        warnings.simplefilter("ignore", SceneWarning)  # extreme scenes warn by design
        folders = submissions(Path(tmp), mutant)
        mutants = {s: diagnosis_mutants(s) for s in shadings}
        for size in sizes:
            # compiles each program once per size; no disk cache: the bench times the computations
            session = GradingSession(ctx, resolution=size, disk_cache=False)
            try:
                for name in scenes:
                    # one scene's state at a time: at 1024 its renders and mutant renders are ~0.5 GB
                    state = SceneState.create(ctx, at_resolution(load_scene_by_name(name), size))
                    try:
                        for shading in shadings:
                            row = bench_row(session, state, shading, folders[shading], mutant,
                                            diagnose_with=mutants[shading])
                            row.scene = name
                            row.times["context"] = context_s
                            rows.append(row)
                            if progress:
                                progress(f"{size:5d} {name:32s} {shading:8s} err {row.ref_error:.1e} "
                                         f"{row.correct}/{row.faulty} {row.check_s * 1000:7.1f} ms")
                    finally:
                        _unbind(ctx)
                        state.release()
            finally:
                _unbind(ctx)
                session.close()
    return BenchReport(rows, context_s, str(renderer_info(ctx)), sizes, time.perf_counter() - t_start)


# -- the catalogue sweep: choosing the grading resolution --------------------------------
@dataclass
class SweepResult:
    sizes: tuple[int, ...]
    # size -> "lab/submission/check" -> [passed, best diagnosis or "", severity]
    verdicts: dict[int, dict[str, list]]
    seconds: dict[int, float]  # grading time of the whole catalogue at that size
    submissions: int = 0

    def disagreements(self, size: int, against: Optional[int] = None, diagnoses: bool = False) -> list[str]:
        ref = self.verdicts[against or max(self.sizes)]
        got = self.verdicts[size]
        i = 2 if diagnoses else 1
        return sorted(k for k in ref if ref[k][:i] != got.get(k, [None, None])[:i])

    def margins(self, size: int) -> dict[str, float]:
        """How close the verdicts at ``size`` are to flipping: the largest severity of a check that
        passes at the largest size, and the smallest of one that fails there (1 = the threshold)."""
        ref, got = self.verdicts[max(self.sizes)], self.verdicts[size]
        sev = lambda k: got[k][2] if len(got.get(k, ())) > 2 else float("nan")  # noqa: E731
        passing = [sev(k) for k in ref if ref[k][0] and k in got]
        failing = [sev(k) for k in ref if not ref[k][0] and k in got]
        return {"passing_max": max(passing, default=0.0), "failing_min": min(failing, default=float("inf"))}

    def choose(self) -> int:
        """The smallest size whose pass/fail verdicts all equal the largest size's."""
        for size in sorted(self.sizes):
            if not self.disagreements(size):
                return size
        return max(self.sizes)

    @classmethod
    def from_dict(cls, d: dict) -> "SweepResult":
        return cls(tuple(d["sizes"]), {int(k): v for k, v in d["verdicts"].items()},
                   {int(k): v for k, v in d["seconds"].items()}, d.get("submissions", 0))

    def to_dict(self) -> dict:
        return {"sizes": list(self.sizes), "chosen": self.choose(), "submissions": self.submissions,
                "seconds": {str(k): v for k, v in self.seconds.items()},
                "disagreements": {str(s): self.disagreements(s) for s in self.sizes},
                "diagnosis_disagreements": {str(s): self.disagreements(s, diagnoses=True) for s in self.sizes},
                "margins": {str(s): self.margins(s) for s in self.sizes},
                "verdicts": {str(k): v for k, v in self.verdicts.items()}}


def catalogue_submissions(folder: Path, labs: Optional[Iterable[str]] = None) -> list[tuple[LabSpec, str, Path]]:
    """(lab, label, folder) for every lighting lab (or those named): its correct submissions and every
    catalogue mutant it lists."""
    from grader.io.labs import list_labs

    out = []
    wanted = set(labs) if labs else None
    for lab in (lab for lab in list_labs() if lab.kind == "lighting" and (wanted is None or lab.id in wanted)):
        base = folder / lab.id
        out.append((lab, "reference", write_reference_submission(lab, base / "reference")))
        example = project_root() / PHONG_CORRECT
        if all((example / f).is_file() for f in lab.files):
            out.append((lab, "phong-correct", example))
        for mutant in lab.mutants:
            out.append((lab, mutant, write_reference_submission(lab, base / mutant, mutant)))
    return out


def catalogue_sweep(sizes: Iterable[int] = SIZES, ctx=None, seed: int = 11, progress: Progress = None,
                    labs: Optional[Iterable[str]] = None) -> SweepResult:
    from grader.gl.context import create_context
    from grader.grading.session import GradingSession

    ctx = ctx or create_context()
    sizes = tuple(sizes)
    verdicts: dict[int, dict[str, list]] = {}
    seconds: dict[int, float] = {}
    with tempfile.TemporaryDirectory(prefix="glgrade-sweep-") as tmp:
        subs = catalogue_submissions(Path(tmp), labs)
        for size in sizes:
            t0 = time.perf_counter()
            got: dict[str, list] = {}
            for lab_id in dict.fromkeys(lab.id for lab, _, _ in subs):
                # a session per lab, so that one lab's scene and mutant renders are freed before the next
                session = GradingSession(ctx, resolution=size, disk_cache=False)
                try:
                    for lab, label, folder in (x for x in subs if x[0].id == lab_id):
                        result = session.grade(GradingRequest.of(lab, include_hidden=True, seed=seed), folder)
                        for c in result.checks:
                            got[f"{lab.id}/{label}/{c.id}"] = [bool(c.passed),
                                                                c.diagnoses[0].id if c.diagnoses else "",
                                                                float(c.metrics.get("severity", 0.0))]
                finally:
                    _unbind(ctx)
                    session.close()
            verdicts[size], seconds[size] = got, time.perf_counter() - t0
            if progress:
                progress(f"catalogue at {size}: {len(subs)} submissions, {len(got)} checks, {seconds[size]:.1f} s")
    return SweepResult(sizes, verdicts, seconds, len(subs))


# -- output ---------------------------------------------------------------------------
def summary_table(report: BenchReport):
    """A rich Table: one row per (size, shading), medians over scenes, and the worst error."""
    from rich.table import Table

    table = Table(title=f"glgrade bench ({report.renderer}; context {report.context_s * 1000:.0f} ms)")
    for col in ("size", "shading", "scenes", "ref err max", "correct pass", "faulty fail", "compile ms",
                "render ms", "readback ms", "compare ms", "diagnose ms", "warm diag ms", "check ms"):
        table.add_column(col, justify="right")
    for size in report.sizes:
        for shading in dict.fromkeys(r.shading for r in report.rows):
            rows = [r for r in report.rows if r.size == size and r.shading == shading]
            if not rows:
                continue
            med = lambda k: float(np.median([r.times[k] for r in rows])) * 1000  # noqa: E731
            table.add_row(str(size), shading, str(len(rows)), f"{max(r.ref_error for r in rows):.1e}",
                          f"{sum(r.correct == 'pass' for r in rows)}/{len(rows)}",
                          f"{sum(r.faulty != 'pass' for r in rows)}/{len(rows)}",
                          f"{med('compile'):.1f}", f"{med('render'):.1f}", f"{med('readback'):.1f}",
                          f"{med('compare'):.1f}", f"{med('diagnose'):.1f}", f"{med('diagnose_warm'):.1f}",
                          f"{float(np.median([r.check_s for r in rows])) * 1000:.1f}")
    return table


def detail_table(report: BenchReport):
    from rich.table import Table

    table = Table(title="per scene")
    for col in ("scene", "shading", "size", "ref err", "compared", "correct", "faulty", "diagnosis",
                "render ms", "readback ms", "compare ms", "diagnose ms"):
        table.add_column(col, justify="right" if col not in ("scene", "shading", "diagnosis") else "left")
    for r in report.rows:
        table.add_row(r.scene, r.shading, str(r.size), f"{r.ref_error:.1e}", f"{r.compared}/{r.covered}",
                      r.correct, r.faulty, r.diagnosis, *(f"{r.times[k] * 1000:.1f}" for k in
                                                           ("render", "readback", "compare", "diagnose")))
    return table


def sweep_table(sweep: SweepResult):
    from rich.table import Table

    top = max(sweep.sizes)
    table = Table(title=f"catalogue sweep: {sweep.submissions} submissions, verdicts against {top}")
    for col in ("size", "checks", "pass/fail differ", "diagnosis differs", "worst passing severity",
                "mildest failing severity", "seconds"):
        table.add_column(col, justify="right")
    for size in sweep.sizes:
        m = sweep.margins(size)
        table.add_row(str(size), str(len(sweep.verdicts[size])), str(len(sweep.disagreements(size))),
                      str(len(sweep.disagreements(size, diagnoses=True))), f"{m['passing_max']:.3g}",
                      f"{m['failing_min']:.3g}", f"{sweep.seconds[size]:.1f}")
    return table


def plot_error_vs_time(report: BenchReport, path: Path, sweep: Optional[SweepResult] = None) -> Path:
    """Reference error against the per-check grading time, one line per shading mode through the sizes;
    with a catalogue sweep, a second panel: verdicts that differ from the largest size's against its time."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    panels = 2 if sweep is not None else 1
    fig, axes = plt.subplots(1, panels, figsize=(7.5 * panels, 5.0), dpi=110, squeeze=False)
    ax = axes[0][0]
    colours = {"phong": "tab:blue", "gouraud": "tab:orange", "flat": "tab:green"}
    floor = 1e-8  # an exact match (0) is drawn at the bottom of the log axis
    for shading in dict.fromkeys(r.shading for r in report.rows):
        rows = [r for r in report.rows if r.shading == shading]
        ax.scatter([r.check_s * 1000 for r in rows], [max(r.ref_error, floor) for r in rows], s=8, alpha=0.25,
                   color=colours.get(shading))
        xs, ys = [], []
        for size in report.sizes:
            sel = [r for r in rows if r.size == size]
            if sel:
                xs.append(float(np.median([r.check_s for r in sel])) * 1000)
                ys.append(max(float(np.median([r.ref_error for r in sel])), floor))
                ax.annotate(str(size), (xs[-1], ys[-1]), textcoords="offset points", xytext=(4, 4), fontsize=8)
        ax.plot(xs, ys, marker="o", color=colours.get(shading), label=f"{shading} (median over scenes)")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("grading one check: draw + readback + compare (ms, log)")
    ax.set_ylabel("reference vs float64 oracle: max error outside don't-care")
    ax.set_title(f"reference error against run time ({len(set(r.scene for r in report.rows))} scenes)")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    if sweep is not None:
        ax = axes[0][1]
        top = max(sweep.sizes)
        xs = [sweep.seconds[s] for s in sweep.sizes]
        for label, diag, style in (("pass/fail", False, "o-"), ("best diagnosis", True, "s--")):
            ys = [len(sweep.disagreements(s, diagnoses=diag)) for s in sweep.sizes]
            ax.plot(xs, ys, style, label=f"checks whose {label} differs from {top}")
            for x, y, s in zip(xs, ys, sweep.sizes):
                ax.annotate(str(s), (x, y), textcoords="offset points", xytext=(4, 4), fontsize=8)
        ax.set_xscale("log")
        ax.set_xlabel(f"grading the whole catalogue ({sweep.submissions} submissions, s, log)")
        ax.set_ylabel(f"checks (of {len(sweep.verdicts[top])}) differing from {top}")
        ax.set_title(f"verdicts against run time: chosen {sweep.choose()}")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
    return path


def write_outputs(report: BenchReport, out: Path, sweep: Optional[SweepResult] = None) -> list[Path]:
    """bench.json, bench.txt (the tables as text), error-vs-time.png (and catalogue.json) in ``out``."""
    import io

    from rich.console import Console

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    record = Console(record=True, width=160, file=io.StringIO())
    record.print(summary_table(report))
    record.print(detail_table(report))
    if sweep is not None:
        record.print(sweep_table(sweep))
    paths = [out / "bench.json", out / "bench.txt", out / "error-vs-time.png"]
    paths[0].write_text(json.dumps(report.to_dict(), indent=1))
    paths[1].write_text(record.export_text())
    plot_error_vs_time(report, paths[2], sweep)
    if sweep is not None:
        paths.append(out / "catalogue.json")
        paths[-1].write_text(json.dumps(sweep.to_dict(), indent=1))
    return paths


__all__ = ["SIZES", "SHADINGS", "STEPS", "BenchRow", "BenchReport", "SweepResult", "run_bench", "catalogue_sweep",
           "scene_names", "write_outputs", "plot_error_vs_time", "summary_table", "sweep_table"]
