"""JUnit XML, as GitLab's and GitHub's test-report tools read it.

One ``<testsuite>`` per lab, one ``<testcase>`` per check (classname = lab id,
name = check id); a failed check carries ``<failure>`` with its diagnosis and
figures; compile errors become one extra testcase "compile" with ``<error>``,
and every other verdict (timeout, crash, ...) a testcase of its own name.  A check that a
verdict not the student's (the grading machine's limit, the lab's error) left unmeasured is
``<skipped>``, saying so: no failure is counted against the student for it.
"""
from __future__ import annotations

import math
import re
import xml.etree.ElementTree as ET
from pathlib import Path
from typing import Optional

from ..model.result import CheckResult, SubmissionResult
from ..model.verdicts import VerdictKind
from . import wording
from .i18n import _, said_of

# characters XML 1.0 forbids (driver logs sometimes carry them)
_NOT_XML = re.compile("[\x00-\x08\x0b\x0c\x0e-\x1f\ufffe\uffff]")


def _text(s: str) -> str:
    return _NOT_XML.sub("\ufffd", s)


def _time(t: float) -> str:
    try:
        t = float(t)
    except (TypeError, ValueError):
        return "0.000"
    return f"{t:.3f}" if math.isfinite(t) and t >= 0 else "0.000"


def _check_details(c: CheckResult) -> str:
    lines = [f"{c.title or c.id}: " + _("{points} points").format(points=wording.points(c.score, c.max_score))]
    if c.message:
        lines.append(said_of(c))
    fig = wording.figures(c)
    if fig:
        lines.append(_("Figures: {figures}").format(figures=fig))
    lines.extend(_("Looks like: {diagnosis}").format(diagnosis=wording.diagnosis_line(d)) for d in c.diagnoses)
    for r in c.repairs:
        lines.append(_("At {where}: {line}").format(where=f"{r.file}:{r.line}:{r.column}", line=r.source_line))
    return "\n".join(lines)


def _testcase(suite: ET.Element, classname: str, name: str, time_s: float) -> ET.Element:
    return ET.SubElement(suite, "testcase", classname=classname, name=name, time=_time(time_s))


def junit_tree(
    result: SubmissionResult, *, suite_name: Optional[str] = None, show_hidden: bool = False
) -> ET.ElementTree:
    checks = wording.shown_checks(result, show_hidden)
    root = ET.Element("testsuites", name="glgrade")
    suite = ET.SubElement(root, "testsuite", name=suite_name or result.lab)
    props = ET.SubElement(suite, "properties")
    for key, value in (
        ("score", wording.number(result.score)),
        ("max_score", wording.number(result.max_score)),
        ("renderer", result.renderer),
        ("grader_version", result.grader_version),
        ("seed", "" if result.seed is None else str(result.seed)),
    ):
        ET.SubElement(props, "property", name=key, value=_text(value))

    failures = errors = skipped = 0
    for c in checks:
        case = _testcase(suite, result.lab, c.id, c.time_s)
        if wording.unmarked(c, result):
            # Measured nothing, by the grading machine's or the lab's fault: no failure of the
            # student's (the verdict that stopped it is its own <error> below).
            skipped += 1
            ET.SubElement(case, "skipped", message=_text(wording.diagnosis(c, result)))
        elif not c.passed:
            failures += 1
            kind = c.diagnoses[0].id if c.diagnoses else "mismatch"
            message = wording.diagnosis_and_figures(c)
            failure = ET.SubElement(case, "failure", message=_text(message), type=kind)
            failure.text = _text(_check_details(c))
            if c.repairs:  # where a verified edit makes it pass: CI viewers link file and line
                case.set("file", c.repairs[0].file)
                case.set("line", str(c.repairs[0].line))
    compile_errors = wording.compile_errors(result)
    if compile_errors:
        errors += 1
        case = _testcase(suite, result.lab, "compile", 0.0)
        lines = [wording.error_block(v) for v in compile_errors]
        ET.SubElement(case, "error", message=_text(lines[0]), type=VerdictKind.COMPILE_ERROR).text = _text("\n".join(lines))
    for v in wording.other_errors(result):
        errors += 1
        case = _testcase(suite, result.lab, v.id, 0.0)
        ET.SubElement(case, "error", message=_text(said_of(v)), type=v.id).text = _text(wording.error_line(v))
    if result.skipped:
        ET.SubElement(suite, "system-out").text = _text(
            _("Not checked:") + "\n" + "\n".join(f"- {s}" for s in wording.public_notes(result, show_hidden=True)))

    tests = len(checks) + errors
    for element in (root, suite):
        element.set("tests", str(tests))
        element.set("failures", str(failures))
        element.set("errors", str(errors))
        element.set("skipped", str(skipped))
        element.set("time", _time(result.time_s))
    tree = ET.ElementTree(root)
    ET.indent(tree)
    return tree


def write_junit(
    result: SubmissionResult, path: str | Path, *, suite_name: Optional[str] = None, show_hidden: bool = False
) -> Path:
    """Write the report; hidden checks are left out unless ``show_hidden``."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tree = junit_tree(result, suite_name=suite_name, show_hidden=show_hidden)
    tree.write(path, encoding="utf-8", xml_declaration=True)
    return path


def write_result(result: SubmissionResult, path: str | Path, *, show_hidden: bool = False) -> None:
    """The JUnit sink (report/sinks.py)."""
    write_junit(result, path, show_hidden=show_hidden)
