"""``glgrade bench``: the reference's accuracy, grading verdicts and step times against the image size.

Wiring only; the measurements are grader.bench.run_bench and catalogue_sweep,
and docs/benchmarks.md explains the figures and how the default grading
resolution was chosen from them.
"""
from __future__ import annotations

from pathlib import Path

import click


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

    from ..bench import SHADINGS, catalogue_sweep, run_bench, scene_names, summary_table, sweep_table, write_outputs
    from ..diagnose.catalogue import load_catalogue
    from ..io.scenes import scene_path
    from ..model.errors import GraderError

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
    report = run_bench(names, shading_list, size_list, mutant=mutant, progress=progress)
    sweep = catalogue_sweep(size_list, progress=progress) if catalogue else None
    paths = write_outputs(report, out, sweep)
    console.print(summary_table(report))
    if sweep is not None:
        console.print(sweep_table(sweep))
        console.print(f"smallest size with the verdicts of {max(size_list)}: {sweep.choose()}")
    console.print(f"{len(report.rows)} rows in {report.wall_s:.1f} s; wrote " + ", ".join(map(str, paths)))
