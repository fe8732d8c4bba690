"""The terminal report (rich): a header, compile errors, one table row per check, what was skipped.

Text from the submission (compile logs, file names) goes through ``rich.text.Text``,
never through markup, so brackets in a driver's log print as they are.

Tables fit the console (80 columns in a pipe): sentences wrap at spaces, lists
put one item per line, and identifiers too long for their column are broken
after a hyphen (``_hyphenated``), so nothing is cut off with an ellipsis.
"""
from __future__ import annotations

import re
from typing import Iterable, Optional, Sequence

from rich.console import Console
from rich.table import Table
from rich.text import Text

from ..model.lab import LabSpec
from ..model.result import SubmissionResult
from ..model.text import printable_tree
from . import wording
from .i18n import _, said_of, speaking


def _status(passed: bool) -> Text:
    return Text(wording.status(passed), style="bold green" if passed else "bold red")


def _header(result: SubmissionResult) -> Text:
    head = Text()
    head.append(result.lab, style="bold")
    head.append("  ")
    blocked = wording.not_graded_by(result)
    if blocked is not None:  # 0 points would read as a mark the student earned
        head.append(wording.not_graded_words(blocked), style="bold yellow")
    else:
        head.append(_("{points} points").format(points=wording.points(result.score, result.max_score)), style="bold")
        head.append("  ")
        head.append_text(_status(result.passed))
    details = [_("renderer: {renderer}").format(renderer=result.renderer or _("unknown")),
               _("total {time}").format(time=wording.seconds(result.time_s))]
    if result.grader_version:
        details.append(f"glgrade {result.grader_version}")
    if result.seed is not None:
        details.append(_("seed {seed}").format(seed=result.seed))
    head.append("\n" + ", ".join(details), style="dim")
    return head


# Below this terminal width the diagnosis column would be squeezed to nothing,
# so the sentences are printed under the table instead.
WIDE_TERMINAL = 110


def _hyphenated(word: str, width: int) -> str:
    """``word`` broken after its hyphens (or ``/ . _``) into lines of at most ``width``.

    A narrow column then wraps an identifier at its parts instead of cutting it; a
    part longer than ``width`` stays whole and rich folds it.
    """
    if width <= 0 or len(word) <= width:
        return word
    lines, line = [], ""
    for part in filter(None, re.findall(r"[^-_./]*[-_./]?", word)):
        if line and len(line) + len(part) > width:
            lines.append(line)
            line = ""
        line += part
    lines.append(line)
    return "\n".join(lines)


def _first_column_budget(console_width: int, other_columns: Sequence[Sequence[str]]) -> int:
    """Room left for the first column of a boxed table once the others have their natural width
    (each column is padded by one space a side and separated by one line)."""
    used = 1 + sum(max(map(len, col)) + 3 for col in other_columns)
    return console_width - used - 3


def check_table(result: SubmissionResult, show_hidden: bool = False, with_diagnosis: bool = True,
                width: Optional[int] = None) -> Table:
    table = Table(show_lines=False, header_style="bold", expand=False)
    headers = (_("Status"), _("Points"), _("Max"), _("Mean"), _("Bad"), _("Time"))
    table.add_column(_("Check"), overflow="fold")
    table.add_column(headers[0], no_wrap=True)
    for header in headers[1:]:
        table.add_column(header, justify="right", no_wrap=True)
    if with_diagnosis:
        table.add_column(_("Diagnosis"), ratio=1, overflow="fold")
    rows = []
    for c in wording.shown_checks(result, show_hidden):
        ungraded = wording.unmarked(c, result)
        rows.append((c, ungraded, [
            _("not graded") if ungraded else wording.status(c.passed),
            "-" if ungraded else wording.points(c.score, c.max_score),
            wording.metric(c.metrics, "max_error"),
            wording.metric(c.metrics, "mean_error"),
            wording.metric(c.metrics, "bad_fraction"),
            wording.seconds(c.time_s),
        ]))
    budget = 0
    if width and not with_diagnosis and rows:
        budget = _first_column_budget(width, [[h, *(r[2][i] for r in rows)] for i, h in enumerate(headers)])
    for c, ungraded, numbers in rows:
        name = Text(_hyphenated(c.id, budget))
        if c.hidden:
            name.append(" " + _("(hidden)"), style="dim")
        status = Text(numbers[0], style="bold yellow") if ungraded else _status(c.passed)
        cells = [name, status, *numbers[1:]]
        if with_diagnosis:
            cells.append(Text("" if c.passed else wording.repair_line(c) if c.repairs
                              else wording.diagnosis(c, result)))
        table.add_row(*cells)
    return table


def print_result(result: SubmissionResult, console: Optional[Console] = None, show_hidden: bool = False,
                 lang: Optional[str] = None) -> None:
    """Print ``result``; hidden checks only as a count unless ``show_hidden``; in ``lang``
    (i18n.py; None: the language already spoken, English by default).

    Rich passes ESC sequences through, and a result's text may come from a
    submission (a shader's ``#error``, a file name): all of it is escaped first."""
    if lang is not None:
        with speaking(lang):
            return print_result(result, console, show_hidden)
    console = console or Console()
    result = SubmissionResult.from_dict(printable_tree(result.to_dict()))
    console.print(_header(result))
    # The one cause that explains the checks below, before them.
    for f in wording.submission_findings(result):
        console.print(Text(said_of(f), style="bold yellow"), soft_wrap=True)
    compile_errors = wording.compile_errors(result)
    if compile_errors:
        console.print(Text(_("Compile errors"), style="bold red"))
        for v in compile_errors:
            head, *code = wording.error_block(v).split("\n")
            console.print(Text("  " + head, style="red"), soft_wrap=True)
            for line in code:  # the student's code as it is, never re-wrapped
                console.print(Text("  " + line), soft_wrap=True)
    for v in wording.other_errors(result):
        console.print(Text(wording.error_line(v), style="bold red"), soft_wrap=True)
    if result.checks:
        shown = wording.shown_checks(result, show_hidden)
        if shown:
            wide = console.width >= WIDE_TERMINAL
            console.print(check_table(result, show_hidden, with_diagnosis=wide, width=console.width))
            if not wide:
                # Checks with one cause (the same verified repair, the same sentence) are listed together.
                said: dict[str, list[str]] = {}
                for c in shown:
                    if not c.passed and wording.diagnosis(c, result):
                        said.setdefault(wording.diagnosis(c, result), []).append(c.id)
                for text, ids in said.items():
                    console.print(Text.assemble((f"{', '.join(ids)}: ", "bold"), text), soft_wrap=False)
        if not show_hidden and len(shown) < len(result.checks):
            console.print(Text(wording.hidden_summary(result.checks) + " " + _("Their details are not shown."),
                               style="dim"))
    if result.skipped:
        console.print(Text(_("Not checked:"), style="dim"))
        for sentence in wording.public_notes(result, show_hidden=True):
            console.print(Text(f"  - {sentence}", style="dim"), soft_wrap=True)


def print_labs(labs: Iterable[LabSpec], console: Optional[Console] = None,
               origin: Optional[dict[str, str]] = None) -> None:
    """The table of ``glgrade labs``: per lab its id, kind (and origin) and title, one file a line.

    ``origin`` maps a lab id to where it comes from ("course", "built-in") when a
    course is in use.
    """
    console = console or Console()
    labs = list(labs)
    table = Table(header_style="bold")
    table.add_column("Lab", overflow="fold", ratio=1)
    table.add_column("Files", overflow="fold")
    table.add_column("Checks", justify="right", no_wrap=True)
    table.add_column("Points", justify="right", no_wrap=True)
    for lab in labs:
        n_hidden = sum(c.hidden for c in lab.checks)
        about = ", ".join(x for x in (lab.kind, (origin or {}).get(lab.id)) if x)
        cell = Text(lab.id, style="bold")
        cell.append(f" ({about})\n", style="dim")
        cell.append(lab.title)
        checks = Text(str(len(lab.checks)))
        if n_hidden:
            checks.append(f"\n{n_hidden} hidden", style="dim")
        table.add_row(cell, Text("\n".join(lab.files)), checks, wording.number(lab.max_score))
    console.print(table)


def first_sentence(text: str) -> str:
    words = " ".join(text.split())
    end = words.find(". ")
    return words if end < 0 else words[:end + 1]


def print_scenes(scenes, console: Optional[Console] = None) -> None:
    """The table of ``glgrade scenes``: name, objects, lights (one a line) and the
    description's first sentence, wrapped."""
    console = console or Console()
    table = Table(header_style="bold")
    table.add_column("Scene", overflow="fold")
    table.add_column("Objects", justify="right", no_wrap=True)
    table.add_column("Lights", no_wrap=True)
    table.add_column("Description", ratio=1, overflow="fold", min_width=20)
    for s in scenes:
        lights = "\n".join(light.kind for light in s.lighting.lights) or "none"
        name = _hyphenated(s.name, max(12, console.width // 4))
        table.add_row(Text(name, style="bold"), str(len(s.objects)), lights, Text(first_sentence(s.description)))
    console.print(table)


def write_result(result: SubmissionResult, path=None, *, show_hidden: bool = False) -> None:
    """The terminal sink (report/sinks.py): the report on stdout."""
    print_result(result, show_hidden=show_hidden)
