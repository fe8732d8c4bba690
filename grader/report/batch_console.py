"""A class batch on the terminal: a progress bar, one line per student, and the summary table.

``BatchConsole`` is the reporter of classroom.batch.run_batch's progress
(its ``BatchProgress`` events); ``print_summary`` renders the summary it returns.
"""
from __future__ import annotations

from collections import Counter
from typing import Optional

from rich.console import Console
from rich.progress import (BarColumn, MofNCompleteColumn, Progress, ProgressColumn, TextColumn, TimeElapsedColumn,
                           TimeRemainingColumn)
from rich.table import Table
from rich.text import Text

from ..model.result import SubmissionResult


class _RateColumn(ProgressColumn):
    def render(self, task) -> Text:
        speed = task.finished_speed or task.speed
        return Text("" if speed is None else f"{speed:.2f}/s", style="progress.data.speed")


def result_line(student: str, result: SubmissionResult, name: str = "") -> Text:
    """ "PASS alice  5/5" or "FAIL bob (Bob Smith.zip)  2/5  compile-error": the submission's
    own name when it differs from the student id."""
    line = Text()
    line.append("PASS " if result.passed else "FAIL ", style="green" if result.passed else "red")
    line.append(student, style="bold")
    if name and name not in (student, student + ".zip"):
        shown = name if name.isprintable() else repr(name)[1:-1]  # no terminal escapes from a file name
        line.append(f" ({shown})")
    line.append(f"  {result.score:g}/{result.max_score:g}")
    ids = sorted({v.id for v in result.errors})
    if ids:
        line.append("  " + ", ".join(ids), style="yellow")
    return line


class BatchConsole:
    """Renders a batch's progress: one line per graded student, and a bar when ``bar``."""

    def __init__(self, console: Optional[Console] = None, *, bar: bool = True):
        self.console = console or Console(highlight=False)
        self.bar = bar
        self._progress: Optional[Progress] = None
        self._task = None

    def start(self, lab: str, total: int) -> None:
        columns = [TextColumn("[bold]{task.description}"), BarColumn(), MofNCompleteColumn(), _RateColumn(),
                   TimeElapsedColumn(), TextColumn("ETA"), TimeRemainingColumn()]
        self._progress = Progress(*columns, console=self.console, disable=not self.bar)
        self._progress.start()
        self._task = self._progress.add_task(f"grading {lab}", total=total)

    def graded(self, student: str, result: SubmissionResult, name: str = "") -> None:
        self._progress.console.print(result_line(student, result, name))
        self._progress.advance(self._task)

    def note(self, text: str) -> None:
        console = self._progress.console if self._progress is not None else self.console
        console.print(Text(text, style="yellow"))

    def stop(self) -> None:
        if self._progress is not None:
            self._progress.stop()
            self._progress = None


def print_summary(summary, console: Optional[Console] = None) -> None:
    """The table of a classroom.batch.BatchSummary: counts, scores, verdicts, time, seed, exports."""
    console = console or Console(highlight=False)
    rows = summary.latest
    table = Table(title=f"glgrade batch: {summary.lab}", show_header=False, title_justify="left")
    table.add_column("what", style="bold")
    table.add_column("value", justify="right")
    table.add_row("submissions", str(summary.students))
    table.add_row("graded now", str(summary.graded))
    table.add_row("unchanged (kept)", str(summary.unchanged))
    if rows:
        scores = [r.score for r in rows]
        max_score = max(r.max_score for r in rows)
        table.add_row("students in the database", str(len(rows)))
        table.add_row("passed every check", str(sum(r.passed for r in rows)))
        table.add_row("mean score", f"{sum(scores) / len(scores):.2f} / {max_score:g}")
        verdicts = Counter(v for r in rows for v in set(r.verdict_ids))
        for vid, n in verdicts.most_common():
            table.add_row(f"  {vid}", str(n))
    if summary.failed:
        table.add_row(Text("grader failed (graded again next run)", style="red"), str(summary.failed))
    if summary.lab_errors:
        table.add_row(Text("lab errors (the lab's fault: graded again once it is fixed)", style="red"),
                      str(summary.lab_errors))
    if summary.graded:
        table.add_row("grading time", f"{summary.grading_s:.1f} s ({summary.rate:.2f} submissions/s)")
    table.add_row("seed", str(summary.seed))
    console.print(table)
    for name, path in summary.exports.items():
        console.print(Text(f"{name}: {path}", style="dim"))
