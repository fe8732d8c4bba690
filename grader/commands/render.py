"""``glgrade render``: one scene drawn with the reference shaders (or a folder's) to an image file."""
from __future__ import annotations

import sys
from pathlib import Path
from typing import Optional

import click


def render_main(*, scene: str, shading: str = "phong", term: str = "full", size: Optional[int] = None,
                shaders: Optional[Path] = None, output: Path):
    """Draw ``scene`` with ``shading`` (the reference's, or ``shaders``/<shading>.vert/.frag), ``term``
    isolated, and write ``output``; returns the scene and the render.

    A PNG's alpha is the coverage (the background transparent, whatever the shader
    wrote in alpha); an EXR keeps every channel as drawn, out-of-range values too.
    ``shaders`` that do not compile, link or match the interface raise ProgramBuildError
    with the student's verdicts, as ``check`` reports them.
    """
    from ..gl.context import create_context
    from ..gl.contract import Contract, build_checked_program
    from ..gl.program import build_program
    from ..gl.render import SceneRenderer
    from ..io.images import write_image
    from ..io.scenes import load_scene_by_name
    from ..io.shaders import reference_sources, student_sources
    from ..model.terms import isolate_term

    s = load_scene_by_name(scene)
    if size:
        s = s.with_size(size, size)
    ctx = create_context()
    program = build_program(ctx, *reference_sources(shading), program=shading)
    if shaders:
        program = build_checked_program(ctx, *student_sources(shaders, f"{shading}.vert", f"{shading}.frag"),
                                        Contract.from_programs([program]), program=shading)
    image = SceneRenderer(ctx, s).render(program, materials=[o.material for o in isolate_term(s, term).objects])
    colour = image.colour.copy()
    if Path(output).suffix.lower() == ".png":
        colour[..., 3] = image.coverage.astype("f4")
    write_image(output, colour)
    return s, image


# Several float32 targets of SIZE x SIZE are drawn and read back: 4096 takes about 1 GB, and
# OpenGL implementations guarantee no more than 8192 for a render target (llvmpipe: 16384).
MAX_SIZE = 4096
IMAGE_SUFFIXES = (".png", ".exr")


def _image_file(path: Path) -> Path:
    if path.suffix.lower() not in IMAGE_SUFFIXES:
        found = f"not {path.suffix}" if path.suffix else "its name has no suffix"
        raise click.BadParameter(f"{path}: the image is written as .png (8-bit) or .exr (float32), {found}",
                                 param_hint="'-o' / '--output'")
    return path


@click.command("render")
@click.argument("scene")
@click.option("--shading", type=click.Choice(["phong", "gouraud", "flat"]), default="phong", show_default=True)
@click.option("--term", type=click.Choice(["full", "ambient", "diffuse", "specular", "emission"]), default="full",
              show_default=True)
@click.option("--size", type=click.IntRange(min=1, max=MAX_SIZE), default=None,
              help=f"square image size, 1 to {MAX_SIZE} pixels (default: the scene's)")
@click.option("--shaders", type=click.Path(exists=True, file_okay=False, path_type=Path), default=None,
              help="a folder with <shading>.vert/.frag to render instead of the reference")
@click.option("-o", "--output", type=click.Path(dir_okay=False, path_type=Path), required=True,
              callback=lambda ctx, param, value: _image_file(value),
              help=".png (8-bit) or .exr (float32, keeps out-of-range values)")
def render_command(scene, shading, term, size, shaders, output) -> None:
    """Render SCENE (a name in scenes/ or a .toml path) with the reference shaders.

    With --shaders, a compile, link, interface or file error is printed as the
    student's error (exit 1), not a traceback."""
    from ..gl.program import ProgramBuildError
    from ..report.wording import error_line
    from .cache import untrusted_cache_note

    if shaders is not None:
        untrusted_cache_note(shaders)  # a student's folder: a cache among its files is not read
    try:
        s, image = render_main(scene=scene, shading=shading, term=term, size=size, shaders=shaders, output=output)
    except ProgramBuildError as exc:
        for v in exc.verdicts:
            click.echo(f"glgrade: {error_line(v)}", err=True)
        sys.exit(1)
    click.echo(f"{output}: {s.name}, {shading}, {term}, {s.width}x{s.height}, "
               f"{image.timings['draw'] * 1000:.1f} ms draw")
