"""``glgrade interface LAB DIR``: what a student's program declares against what the lab's profile expects.

Shown before any grading: for each quantity of the profile, the name and
type the grader uploads and what the program declares (ok, missing, wrong
type, declared but never used), then the program's own uniforms and
attributes the grader never sets.  The sources are read as text; linking,
which says what is used, happens in a child process with a time limit (the
shaders are untrusted: a macro bomb must not hang the teacher's terminal).
"""
from __future__ import annotations

import sys
from dataclasses import replace
from pathlib import Path

import click

from . import options
from .options import grading_options

_STATUS_STYLE = {"ok": "green", "missing": "yellow", "wrong-type": "red", "unused": "yellow", "extra": "magenta"}


def _active_names(profile, sources: list[tuple[str, str, str, str]]):
    """In a spawned child: link each (name, vertex text, fragment text) and return its active names."""
    from ..model.interface import prepare_sources

    if profile.builtin_state:
        from ..gl.compat import create_compat_context

        ctx = create_compat_context()
    else:
        from ..gl.context import create_context

        ctx = create_context()
    out = {}
    for name, vs, fs, _ in sources:
        try:
            vs, fs = prepare_sources((vs, fs), profile.for_program(name))
            program = ctx.program(vertex_shader=vs, fragment_shader=fs)
            out[name] = sorted(program)
            program.release()
        except Exception as exc:  # moderngl raises a bare Error with the driver's log
            out[name] = str(exc).strip().splitlines()[-1] if str(exc).strip() else "does not link"
    return out


def _link_in_child(profile, sources, timeout: float):
    import multiprocessing

    spawn = multiprocessing.get_context("spawn")
    with spawn.Pool(1) as pool:
        job = pool.apply_async(_active_names, (profile, sources))
        try:
            return job.get(timeout)
        except multiprocessing.TimeoutError:
            return {name: f"linking took longer than {timeout:g} s" for name, *_ in sources}
        except Exception as exc:  # no GL here: the report still has the declarations
            return {name: f"could not link here ({exc})" for name, *_ in sources}


def uploaded_as(b) -> str:
    """A binding's type and what the grader makes of it, as the table shows it."""
    from ..model.interface import ATTRIBUTE_DEFAULTS

    extra = []
    if b.encoding:
        extra.append({"point": "a point" + ("; w is not read, fed 1: point lights only" if b.type == "vec4" else ""),
                      "typed": "point, or towards a directional light (light.type says)",
                      "towards": "towards the light", "from": "the way the light shines"}.get(b.encoding, b.encoding))
    if b.values:
        extra.append(", ".join(f"{kind} = {n}" for kind, n in b.values))
    if b.quantity in ATTRIBUTE_DEFAULTS:
        value = b.value if b.value is not None else ATTRIBUTE_DEFAULTS[b.quantity]
        width = {"vec2": 2, "vec3": 3, "vec4": 4}[b.type]
        extra.append(f"{_shown((tuple(value) + (1.0,) * 4)[:width])} at every vertex")
    if b.quantity == "attribute.normal" and b.type == "vec4":
        extra.append("w = 0")
    if b.quantity == "material.texture":
        extra.append("a 1x1 white texture")
    if b.quantity == "light.attenuation":
        extra.append("kc, kl, kq")
    return b.type + (f" ({'; '.join(extra)})" if extra else "")


def _shown(value) -> str:
    """A profile value as the TOML file writes it."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (tuple, list)):
        return "[" + ", ".join(_shown(v) for v in value) + "]"
    return repr(value)


def profile_lines(profile, lab) -> list[str]:
    """What the profile states besides its names: assumptions, constants, prelude, what it cannot withhold."""
    from ..model import course_words as words
    from ..model.spots import INNER_CONE_SHARE

    lines = []
    for quantity, value in profile.assume:
        if quantity == "light.ambient":
            lines.append(f"assumes light.ambient = {value:g} x the light's colour" + (" (no ambient term)" if not value else ""))
        elif quantity == "material.ambient":
            lines.append(words.SAYS_ONE_COLOUR)
        elif quantity in profile.inferred:
            lines.append(f"assumes {quantity} = {_shown(value)} (inferred: the shaders are given camera.position, so the "
                         "view direction comes from it; say assume.local_viewer = false if they use (0, 0, 1))")
        else:
            lines.append(f"assumes {quantity} = {_shown(value)}")
    if not profile.falloff.reference:
        cones = words.FALLOFF_CONES.format(share=INNER_CONE_SHARE) if profile.falloff.inner_cone else ""
        lines.append(words.SAYS_FALLOFF.format(falloff=profile.falloff.name, formula=profile.falloff.formula,
                                               cones=cones))
    for name, value in profile.constants:
        lines.append(f"sets {name} = {_shown(value)} on every draw")
    for stage, text in zip(("vertex", "fragment"), profile.prelude):
        if text:
            shown = text.rstrip("\n").replace("\n", " | ")
            lines.append(f"puts before every {stage} file (as the course's application does): {shown}")
    for name, _ in profile.programs:
        lines.append(f"program {name} reads the names of [programs.{name}]")
    if profile.builtin_state and not getattr(lab, "provides_nmatrix", True):
        lines.append("note: built-in state always has gl_NormalMatrix; this lab withholds the normal matrix, "
                     "which a compatibility context cannot do, so a gl_NormalMatrix student is not caught")
    return lines


@click.command("interface")
@click.argument("lab")
@click.argument("submission", type=click.Path(exists=True, file_okay=False, path_type=Path))
@grading_options(options.interface("compare with this profile instead"),
                 options.timeout(20.0, "limit for linking, seconds"))
def interface_command(lab, submission, options) -> None:
    """Show what SUBMISSION's shaders declare against what LAB's interface profile expects.

    Exit code 0 when nothing would stop a correct program from receiving its
    quantities, 1 when a name has the wrong type or the program reads a
    uniform the grader never sets, 2 on bad usage or when a program's files
    cannot be read (missing, not text): then nothing was examined.
    """
    from rich.console import Console
    from rich.table import Table

    from ..diagnose.interface_report import interface_report
    from ..gl.binding import default_profile
    from ..io.glsl_declarations import read_declarations_after
    from ..io.lab_kinds import KINDS, interface_kinds
    from ..io.labs import resolve_request
    from ..io.shaders import read_student_file
    from ..model.errors import GraderError, SubmissionError

    from .cache import untrusted_cache_note

    untrusted_cache_note(submission)  # a student's folder: a cache among its files is not read
    spec = resolve_request(lab, options).lab
    if not KINDS[spec.kind].interface:
        raise GraderError(f"lab {spec.id} is a {spec.kind} lab; only {interface_kinds()} labs have an interface profile")
    profile = spec.interface or default_profile()
    console = Console(highlight=False)
    console.print(f"[bold]interface {profile.name}[/bold] ({profile.source}): {profile.space} space, "
                  f"room for {profile.max_lights} light(s)"
                  + (", OpenGL built-in state (compatibility profile)" if profile.builtin_state else "")
                  + (", GLSL ES sources accepted" if profile.glsl_es else ""))
    for line in profile_lines(profile, spec):
        console.print(f"  {line}")
    sources, unread = [], False
    for p in spec.programs:
        try:
            sources.append((p.name, read_student_file(submission, p.vertex), read_student_file(submission, p.fragment),
                            f"{p.vertex} + {p.fragment}"))
        except SubmissionError as exc:
            console.print(f"[red]{p.name}: {exc}[/red]")
            unread = True  # an empty folder or binary files used to exit 0, as if all were well
    linked = _link_in_child(profile, sources, options.limits.timeout) if sources else {}
    trouble = False
    for name, vs, fs, files in sources:
        vertex, fragment = spec.program(name).vertex, spec.program(name).fragment
        own = profile.for_program(name)
        if own is not profile:
            console.print(f"  {name}: the names of [programs.{name}]")
        # What the course's application declares before the files counts, said to be the prelude's.
        declared = read_declarations_after(own.prelude[0], vs, vertex, "vertex").merged(
            read_declarations_after(own.prelude[1], fs, fragment, "fragment"))
        active = linked.get(name)
        report = interface_report(own, name, declared, set(active) if isinstance(active, list) else None)
        table = Table(title=f"{name}: {files}", title_justify="left")
        for column in ("quantity", "name", "uploaded as", "declared", "where", "status"):
            table.add_column(column, overflow="fold")
        for r in report.rows:
            style = _STATUS_STYLE.get(r.status, "")
            status = r.status + (" (used)" if r.used else "") + (f" - did you mean {r.hint}?" if r.hint else "")
            b = own.binding(r.quantity) if r.quantity else None
            if r.status == "extra" and (r.declared or "").startswith("sampler"):
                r = replace(r, expected="a 1x1 white texture, a unit of its own")  # gl/samplers.py binds it
            table.add_row(r.quantity or ("constant" if r.status != "extra" else "-"), r.name,
                          uploaded_as(b) if b is not None else (r.expected or "-"), r.declared or "-",
                          r.where.rsplit(":", 1)[0] if "prelude" in r.where else (r.where or "-"),
                          f"[{style}]{status}[/{style}]" if style else status)
        console.print(table)
        if isinstance(active, str):
            console.print(f"  not linked: {active}; 'unused' cannot be told")
        if report.builtins:
            console.print(f"  built-in state read: {', '.join(report.builtins)}")
        for line in report.unread:
            console.print(f"  [yellow]not read: {line}[/yellow]")
        if report.builtins and not profile.builtin_state:
            console.print(f"  [red]reads OpenGL built-in state, which interface {profile.name!r} does not set "
                          "(try --interface gl-compat)[/red]")
            trouble = True
        for r in report.problems:
            console.print(f"  [red]{r.sentence(profile.name)}[/red]")
            trouble = True
    if unread:
        console.print(f"[red]{submission}: not every program of lab {spec.id} could be read, so its interface "
                      "was not examined[/red]")
        sys.exit(2)
    sys.exit(1 if trouble else 0)
