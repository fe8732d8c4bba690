"""The terminal report (rich): a header, compile errors, one table row per check, what was skipped.

Text from the submission (compile logs, file names) goes through ``rich.text.Text``,
never through markup, so brackets in a driver's log print as they are.
"""
from __future__ import annotations

from typing import Iterable, Optional

from rich.console import Console
from rich.table import Table
from rich.text import Text

from ..model.lab import LabSpec
from ..model.result import SubmissionResult
from . import wording


def _status(passed: bool) -> Text:
    return Text(wording.status(passed), style="bold green" if passed else "bold red")


def _header(result: SubmissionResult) -> Text:
    head = Text()
    head.append(result.lab, style="bold")
    head.append("  ")
    head.append(f"{wording.points(result.score, result.max_score)} points", style="bold")
    head.append("  ")
    head.append_text(_status(result.passed))
    details = [f"renderer: {result.renderer or 'unknown'}", f"total {wording.seconds(result.time_s)}"]
    if result.grader_version:
        details.append(f"glgrade {result.grader_version}")
    if result.seed is not None:
        details.append(f"seed {result.seed}")
    head.append("\n" + ", ".join(details), style="dim")
    return head


# Below this terminal width the diagnosis column would be squeezed to nothing,
# so the sentences are printed under the table instead.
WIDE_TERMINAL = 110


def check_table(result: SubmissionResult, show_hidden: bool = False, with_diagnosis: bool = True) -> Table:
    table = Table(show_lines=False, header_style="bold", expand=False)
    table.add_column("Check", no_wrap=True)
    table.add_column("Status", no_wrap=True)
    table.add_column("Points", justify="right", no_wrap=True)
    table.add_column("Max", justify="right", no_wrap=True)
    table.add_column("Mean", justify="right", no_wrap=True)
    table.add_column("Bad", justify="right", no_wrap=True)
    table.add_column("Time", justify="right", no_wrap=True)
    if with_diagnosis:
        table.add_column("Diagnosis", ratio=1, overflow="fold")
    for c in wording.shown_checks(result, show_hidden):
        name = Text(c.id)
        if c.hidden:
            name.append(" (hidden)", style="dim")
        cells = [
            name,
            _status(c.passed),
            wording.points(c.score, c.max_score),
            wording.metric(c.metrics, "max_error"),
            wording.metric(c.metrics, "mean_error"),
            wording.metric(c.metrics, "bad_fraction"),
            wording.seconds(c.time_s),
        ]
        if with_diagnosis:
            cells.append(Text("" if c.passed else wording.diagnosis(c, result)))
        table.add_row(*cells)
    return table


def print_result(result: SubmissionResult, console: Optional[Console] = None, show_hidden: bool = False) -> None:
    """Print ``result``; hidden checks only as a count unless ``show_hidden``."""
    console = console or Console()
    console.print(_header(result))
    # The one cause that explains the checks below, before them.
    for f in wording.submission_findings(result):
        console.print(Text(f.message, style="bold yellow"), soft_wrap=True)
    compile_errors = wording.compile_errors(result)
    if compile_errors:
        console.print(Text("Compile errors", style="bold red"))
        for v in compile_errors:
            console.print(Text("  " + wording.error_line(v), style="red"), soft_wrap=True)
    for v in wording.other_errors(result):
        console.print(Text(wording.error_line(v), style="bold red"), soft_wrap=True)
    if result.checks:
        shown = wording.shown_checks(result, show_hidden)
        if shown:
            wide = console.width >= WIDE_TERMINAL
            console.print(check_table(result, show_hidden, with_diagnosis=wide))
            if not wide:
                for c in shown:
                    if not c.passed and wording.diagnosis(c, result):
                        console.print(Text.assemble((f"{c.id}: ", "bold"), wording.diagnosis(c, result)), soft_wrap=False)
        if not show_hidden and len(shown) < len(result.checks):
            console.print(Text(wording.hidden_summary(result.checks) + " Their details are not shown.", style="dim"))
    if result.skipped:
        console.print(Text("Not checked:", style="dim"))
        for sentence in result.skipped:
            console.print(Text(f"  - {sentence}", style="dim"), soft_wrap=True)


def print_labs(labs: Iterable[LabSpec], console: Optional[Console] = None) -> None:
    """The table of ``glgrade labs``."""
    console = console or Console()
    table = Table(header_style="bold")
    table.add_column("Lab", no_wrap=True)
    table.add_column("Title")
    table.add_column("Kind", no_wrap=True)
    table.add_column("Files")
    table.add_column("Checks", justify="right", no_wrap=True)
    table.add_column("Points", justify="right", no_wrap=True)
    for lab in labs:
        n_hidden = sum(c.hidden for c in lab.checks)
        checks = str(len(lab.checks)) + (f" ({n_hidden} hidden)" if n_hidden else "")
        table.add_row(
            Text(lab.id, style="bold"),
            Text(lab.title),
            lab.kind,
            Text(", ".join(lab.files)),
            checks,
            wording.number(lab.max_score),
        )
    console.print(table)
