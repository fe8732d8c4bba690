"""GitHub Actions: workflow-command annotations and a Markdown job summary.

Annotations put compile errors on the shader line in the pull request's diff;
the summary is appended to the file ``$GITHUB_STEP_SUMMARY`` names.
"""
from __future__ import annotations

import os
import sys
from typing import Mapping, Optional, TextIO

from ..model.result import SubmissionResult
from ..model.text import printable_tree
from . import wording
from .i18n import _, said_of


def _data(s: str) -> str:
    """Escape a workflow command's message (as @actions/core's escapeData)."""
    return s.replace("%", "%25").replace("\r", "%0D").replace("\n", "%0A")


def _prop(s: str) -> str:
    """Escape a workflow command's property value (as @actions/core's escapeProperty)."""
    return _data(s).replace(":", "%3A").replace(",", "%2C")


def _command(kind: str, message: str, **props) -> str:
    given = ",".join(f"{k}={_prop(str(v))}" for k, v in props.items() if v is not None)
    return f"::{kind}{' ' + given if given else ''}::{_data(message)}"


def annotations(result: SubmissionResult, *, show_hidden: bool = False) -> list[str]:
    """One ``::error`` per compile error or other verdict, one ``::warning`` per failed check.

    Checks that were not graded because of an error already annotated get no warning of their own.
    """
    lines = []
    for v in wording.compile_errors(result):
        stage = f" ({v.stage})" if v.stage else ""
        if v.file:
            lines.append(_command("error", said_of(v), file=v.file, line=v.line, title=_("compile error") + stage))
        else:
            lines.append(_command("error", wording.error_line(v), title=_("compile error") + stage))
    for v in wording.other_errors(result):
        lines.append(_command("error", said_of(v), file=v.file, line=v.line, title=v.id))
    at_line = set()  # one annotation per verified repair, at its line, naming every check it fixes
    for c in wording.shown_checks(result, show_hidden):
        if not c.passed and c.repairs:
            r = c.repairs[0]
            if (r.file, r.line, r.change) not in at_line:
                at_line.add((r.file, r.line, r.change))
                lines.append(_command("warning", said_of(c), file=r.file, line=r.line, col=r.column,
                                      title=_("{checks}: verified fix").format(checks=", ".join(r.fixes))))
        elif not c.passed and not (lines and wording.not_graded(c, result)):
            lines.append(_command("warning", wording.diagnosis_and_figures(c), title=c.id))
    return lines


def _cell(s: str) -> str:
    return s.replace("|", "\\|").replace("\n", " ")


def markdown_summary(result: SubmissionResult, *, show_hidden: bool = False) -> str:
    """A heading with the score, compile errors in a code block, a table of the checks."""
    mark = "✅" if result.passed else "❌"
    points = _("{points} points").format(points=wording.points(result.score, result.max_score))
    out = [f"## {mark} glgrade `{result.lab}`: {points}", ""]
    compile_errors = wording.compile_errors(result)
    if compile_errors:
        out += ["**" + _("The shaders did not compile:") + "**", "", "```text"]
        out += [wording.error_line(v).replace("```", "'''") for v in compile_errors]
        out += ["```", ""]
    for v in wording.other_errors(result):
        out.append(f"- **{v.id}**: {_cell(said_of(v))}")
    if wording.other_errors(result):
        out.append("")
    checks = wording.shown_checks(result, show_hidden)
    if checks:
        heads = (_("Check"), _("Status"), _("Points"), _("Max"), _("Mean"), _("Bad"), _("Diagnosis"))
        out += ["| " + " | ".join(heads) + " |", "|---|---|---:|---:|---:|---:|---|"]
        for c in checks:
            status = "✅ " + _("PASS") if c.passed else "❌ " + _("FAIL")
            out.append(
                f"| `{_cell(c.id)}` | {status} | {wording.points(c.score, c.max_score)} "
                f"| {wording.metric(c.metrics, 'max_error')} | {wording.metric(c.metrics, 'mean_error')} "
                f"| {wording.metric(c.metrics, 'bad_fraction')} | {_cell('' if c.passed else wording.diagnosis(c))} |"
            )
        out.append("")
    if len(checks) < len(result.checks):
        out += [f"_{wording.hidden_summary(result.checks)} " + _("Their details are not shown.") + "_", ""]
    if result.skipped:
        out += ["<details><summary>" + _("Not checked") + "</summary>", ""]
        out += [f"- {_cell(s)}" for s in wording.public_notes(result, show_hidden=True)]
        out += ["", "</details>", ""]
    details = [_("renderer: {renderer}").format(renderer=_cell(result.renderer or _("unknown"))),
               _("total {time}").format(time=wording.seconds(result.time_s))]
    out.append(f"<sub>{', '.join(details)}</sub>")
    return "\n".join(out) + "\n"


def emit_github(
    result: SubmissionResult,
    env: Optional[Mapping[str, str]] = None,
    stream: Optional[TextIO] = None,
    *,
    show_hidden: bool = False,
) -> None:
    """Print the annotations when running in GitHub Actions; append the summary when it has a file.

    ``env`` defaults to ``os.environ`` and ``stream`` to ``sys.stdout``, read when called.
    """
    env = os.environ if env is None else env
    stream = sys.stdout if stream is None else stream
    if env.get("GITHUB_ACTIONS") == "true":
        shown = SubmissionResult.from_dict(printable_tree(result.to_dict()))  # the log is a terminal
        for line in annotations(shown, show_hidden=show_hidden):
            print(line, file=stream)
    summary_path = env.get("GITHUB_STEP_SUMMARY")
    if summary_path:
        with open(summary_path, "a", encoding="utf-8") as f:
            f.write(markdown_summary(result, show_hidden=show_hidden))


def write_result(result: SubmissionResult, path=None, *, show_hidden: bool = False) -> None:
    """The GitHub sink (report/sinks.py): annotations and summary when GitHub Actions' variables ask."""
    emit_github(result, show_hidden=show_hidden)
