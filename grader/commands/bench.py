"""``glgrade bench``: the reference's accuracy, grading verdicts and step times against the image size.

Wiring only; the measurements are benchmarks/bench.py's run_bench and
catalogue_sweep, and docs/benchmarks.md explains the figures and how the
default grading resolution was chosen from them.  The bench is a developer
tool: it lives in the source checkout (benchmarks/), not in the package that
students install, and is loaded only when this command runs.
"""
from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

import click

BENCH_MODULE = "glgrade_benchmarks_bench"


def load_bench():
    """benchmarks/bench.py as a module, from the source checkout this package runs from."""
    if BENCH_MODULE in sys.modules:
        return sys.modules[BENCH_MODULE]
    from ..model.errors import GraderError

    path = Path(__file__).resolve().parents[2] / "benchmarks" / "bench.py"
    if not path.is_file():
        raise GraderError("glgrade bench is a developer tool: run it from a source checkout of glgrade "
                          "(it needs benchmarks/bench.py, which an installed package does not carry)")
    spec = importlib.util.spec_from_file_location(BENCH_MODULE, path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[BENCH_MODULE] = module  # before running it: its dataclasses look their module up
    try:
        spec.loader.exec_module(module)
    except BaseException:
        del sys.modules[BENCH_MODULE]
        raise
    return module


def _sizes(text: str) -> tuple[int, ...]:
    try:
        sizes = tuple(int(x) for x in text.split(",") if x.strip())
    except ValueError:
        raise click.BadParameter(f"expected comma-separated integers, got {text!r}") from None
    if not sizes or min(sizes) < 8:
        raise click.BadParameter("sizes must be integers >= 8")
    return sizes


@click.command("bench")
@click.option("--sizes", default="64,128,256,512,1024", show_default=True,
              help="image widths to render at, comma-separated")
@click.option("--scenes", default="top", show_default=True,
              help="comma-separated scene names, or a set: top (scenes/), extreme (scenes/extreme/), all")
@click.option("--shadings", default="phong,gouraud,flat", show_default=True)
@click.option("--mutant", default="half-vector-not-normalized", show_default=True,
              help="catalogue mistake that makes the faulty submission")
@click.option("--catalogue/--no-catalogue", default=False, show_default=True,
              help="also grade every lighting lab's correct submissions and catalogue mutants at each size, "
                   "and report the smallest size whose verdicts equal the largest size's")
@click.option("--out", "out", type=click.Path(file_okay=False, path_type=Path), default=Path("bench-out"),
              show_default=True, help="folder for bench.json, bench.txt, error-vs-time.png (and catalogue.json)")
@click.option("-q", "--quiet", is_flag=True, help="no progress lines")
def bench_command(sizes, scenes, shadings, mutant, catalogue, out, quiet) -> None:
    """Reference error against the float64 oracle, verdicts and step times, per scene, shading and size."""
    from rich.console import Console

    from ..diagnose.catalogue import load_catalogue
    from ..io.scenes import scene_path
    from ..model.errors import GraderError

    bench = load_bench()
    SHADINGS, scene_names = bench.SHADINGS, bench.scene_names
    size_list = _sizes(sizes)
    shading_list = tuple(s.strip() for s in shadings.split(",") if s.strip())
    unknown = [s for s in shading_list if s not in SHADINGS]
    if unknown:
        raise click.BadParameter(f"unknown shading {', '.join(unknown)}; expected {', '.join(SHADINGS)}")
    if mutant not in load_catalogue():
        raise GraderError(f"--mutant {mutant}: not in the catalogue")
    names = scene_names(scenes)
    for name in names:
        scene_path(name)  # a misspelt scene fails here, with the closest name
    import sys

    console = Console() if sys.stdout.isatty() else Console(width=170)  # a log file gets whole tables
    progress = None if quiet else click.echo
    report = bench.run_bench(names, shading_list, size_list, mutant=mutant, progress=progress)
    sweep = bench.catalogue_sweep(size_list, progress=progress) if catalogue else None
    paths = bench.write_outputs(report, out, sweep)
    console.print(bench.summary_table(report))
    if sweep is not None:
        console.print(bench.sweep_table(sweep))
        console.print(f"smallest size with the verdicts of {max(size_list)}: {sweep.choose()}")
    console.print(f"{len(report.rows)} rows in {report.wall_s:.1f} s; wrote " + ", ".join(map(str, paths)))
