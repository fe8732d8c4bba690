"""The few phrases every report uses, so that all sinks say the same thing.

A check's *figures* are its error measurements, written in 8-bit levels
("max 12.0/255") because the tolerances are set in those units; its
*diagnosis* is one plain sentence naming the known mistake it looks like.
"""
from __future__ import annotations

import math
import re
from dataclasses import replace
from typing import Any, Iterable, Optional

from ..model.findings import Finding
from ..model.message import say, sayn
from ..model.result import CheckResult, SubmissionResult, Verdict
from ..model.verdicts import Fault, Phase, VerdictKind
from .i18n import N_, _, current, ngettext, said_change, said_note, said_of

COMPILE_ERRORS = (VerdictKind.COMPILE_ERROR, VerdictKind.LINK_ERROR)
# verdicts the pipeline adds for a failed check: reported with that check, not on their own
CHECK_VERDICTS = tuple(k for k in VerdictKind if k.phase is Phase.CHECK)


def finite(x: float) -> float:
    """A number for formats that cannot carry NaN or Inf (points, seconds): 0 instead."""
    return float(x) if math.isfinite(x) else 0.0


# A result's numbers are Python numbers, NaN for "not measured" and infinities
# included, wherever it came from (the model's codec reads "inf" and null back
# as floats), so these formatters take numbers and need not guess.


def number(x: float, digits: int = 2) -> str:
    """A score or count without trailing zeros: 3, 2.5, 0.25; "n/a" for NaN, "inf" for infinity."""
    if math.isnan(x):
        return "n/a"
    if math.isinf(x):
        return "inf" if x > 0 else "-inf"
    text = f"{x:.{digits}f}"
    if "." in text:
        text = text.rstrip("0").rstrip(".")
    return current().number("0" if text == "-0" else text)


def points(score: float, max_score: float) -> str:
    return f"{number(score)}/{number(max_score)}"


def status(passed: bool) -> str:
    return _("PASS") if passed else _("FAIL")


def seconds(t: float) -> str:
    if not math.isfinite(t):
        return "n/a"
    return f"{t * 1000:.0f} ms" if t < 1.0 else current().number(f"{t:.2f} s")


def level(x: float) -> str:
    """An error in display units (0..1) as 8-bit levels."""
    if not math.isfinite(x):
        return number(x)
    return current().number(f"{x * 255:.1f}/255")


def _percent(x: float) -> str:
    """A share as a percentage; a share that is not zero never reads "0%" (a failing check's
    one bad pixel in 20,000 is 0.005%, not nothing)."""
    if not math.isfinite(x):
        return number(x)
    if 0 < abs(x) * 100 < 0.01:
        return current().number(f"{x * 100:.1g}%")
    return current().number(f"{x * 100:.2f}%".replace(".00%", "%"))


def _count(x: float) -> str:
    return number(x, 0)


# metric key -> (short label, long label, formatter), in the order reports show them
METRICS = {
    "max_error": ("max", N_("Largest error"), level),
    "mean_error": ("mean", N_("Mean error"), level),
    "bad_fraction": ("bad", N_("Pixels over threshold"), _percent),
    "coverage_mismatch": ("coverage off", N_("Coverage mismatch"), _percent),
    "compared_pixels": ("compared", N_("Compared pixels"), _count),
    "dont_care_pixels": ("don't-care", N_("Don't-care pixels"), _count),
    "severity": ("severity", N_("Severity (1 = at the limit)"), number),
}
FIGURES = ("max_error", "mean_error", "bad_fraction", "coverage_mismatch")


# The figures a lighting check is held to, each with the metric of its limit (grading/lighting.py
# records "<key>_limit" for a check that failed on lighting), in the order a report says them.
LIMITED = {"bad_fraction": N_("the share of pixels over the per-pixel threshold"), "mean_error": N_("the mean error"),
           "max_error": N_("the largest error")}


def limits_failed(check: CheckResult) -> list[str]:
    """The figures of ``check`` over their limits (keys of LIMITED); [] when it records none."""
    m = check.metrics
    return [k for k in LIMITED if f"{k}_limit" in m and k in m and m[k] > m[f"{k}_limit"]]


def limit_note(check: CheckResult) -> str:
    """For a failing check whose share of bad pixels is within its limit, so that its "Bad"
    column reads as if it passed: which limit it failed ("" otherwise)."""
    failed = limits_failed(check)
    if check.passed or not failed or "bad_fraction" in failed:
        return ""
    m = check.metrics
    parts = [_("{what} ({value}, over its limit of {limit})").format(
        what=_(LIMITED[k]), value=metric(m, k), limit=METRICS[k][2](m[f"{k}_limit"])) for k in failed]
    return _("It fails on {limits}; {bad_share} ({bad}) is within its limit.").format(
        limits=_(" and ").join(parts), bad_share=_(LIMITED["bad_fraction"]), bad=metric(m, "bad_fraction"))


def metric(metrics: dict[str, Any], key: str) -> str:
    """One metric formatted for reading, or "" when the check did not measure it."""
    if key not in metrics:
        return ""
    fmt = METRICS[key][2] if key in METRICS else number
    return fmt(metrics[key])


def figures(check: CheckResult) -> str:
    """The error figures in one line: "max 12.0/255, mean 0.8/255, bad 3.2%".

    Coverage is only mentioned when it differs.
    """
    parts = []
    for key in FIGURES:
        if key not in check.metrics:
            continue
        if key == "coverage_mismatch" and check.metrics[key] == 0.0:
            continue
        parts.append(f"{METRICS[key][0]} {metric(check.metrics, key)}")
    return ", ".join(parts)


# How a diagnosis was reached: a mutant's picture ("exact", "resembles"), or behaviour (None:
# probing and fitting, grader/grading/behaviour.py, whose message says what was measured).
CONFIDENCE = {"exact": N_("looks exactly like"), "resembles": N_("resembles"), None: N_("matches")}


def diagnosis_line(d) -> str:
    """One diagnosis as a sentence: "<message> (looks exactly like: <id>)", worded by its confidence."""
    msg = said_of(d).strip()
    if msg and msg[-1] not in ".!?":
        msg += "."
    how = _(CONFIDENCE[d.confidence])
    return f"{msg} ({how}: {d.id})" if msg else f"{how[:1].upper()}{how[1:]}: {d.id}"


def diagnosis_lines(check: CheckResult) -> list[str]:
    """A line per diagnosis, for the outputs that print the check's message above them: a
    mistake whose sentence the message already says is named by its id only, so that no
    student reads the same sentence twice."""
    lines = []
    for d in check.diagnoses:
        said = said_of(d).strip().rstrip(".")
        if said and said in said_of(check):
            lines.append(_("Mistake named above: {mistake} ({how})").format(mistake=d.id, how=_(CONFIDENCE[d.confidence])))
        else:
            lines.append(_("Looks like: {diagnosis}").format(diagnosis=diagnosis_line(d)))
    return lines


# Findings that, on a failing check, are said before any mistake: they explain the picture.
# (Geometry, NaN and nothing drawn are not among them: the check's own message says those
# with their hint and likely cause.)
LEADING_FINDINGS = ("unwritten-output", "unwritten-input", "unprovided-uniform", "black", "constant")


def leading_finding(check: CheckResult):
    """The image-level finding a failing check leads with, or None."""
    if check.passed:
        return None
    return next((f for f in check.findings if f.kind in LEADING_FINDINGS), None)


def submission_findings(result: SubmissionResult) -> list:
    """The submission-wide findings (an input never written, the alpha), and else the first
    check's leading finding when every failing check leads with the same kind: the one
    cause a student should read before the checks."""
    found = list(result.findings)
    if found:
        return found
    leads = [leading_finding(c) for c in result.checks if not c.passed]
    if len(leads) > 1 and all(f is not None for f in leads) and len({f.kind for f in leads}) == 1 \
            and leads[0].kind in ("black", "constant"):
        kind = leads[0].kind
        what = (say("black where the reference is lit") if kind == "black"
                else say("one flat colour where the reference's shading varies"))
        return [Finding(kind, say("Every failing check's image ({n} checks) is {what}: whatever the scene and the "
                                  "term, your shader's output does not follow the lighting.", n=len(leads), what=what),
                        {"checks": len(leads)})]
    if len(leads) == 1 and leads[0] is not None:
        return [leads[0]]
    return []


def findings_heading(result: SubmissionResult) -> str:
    if all(c.passed for c in result.checks) and not result.errors:
        return _("Every check passes; one thing is still wrong")
    return _("What is wrong, first")


def repair_line(check: CheckResult) -> str:
    """A verified repair in one short line, for a table's cell: where, and what kind of change."""
    r = check.repairs[0]
    n = len(r.fixes)
    return ngettext("{where}: {change} (a verified fix: {n} check pass with it)",
                    "{where}: {change} (a verified fix: {n} checks pass with it)", n).format(
        where=f"{r.file}:{r.line}", change=said_change(r), n=n)


def diagnosis(check: CheckResult, result: SubmissionResult | None = None) -> str:
    """The one plain sentence a report shows for a check.

    An image-level finding that explains the picture first (black, one flat
    colour, an input never written), else the first (closest) diagnosis, else
    the check's own message.  Given ``result``, a finding the report already
    shows for the whole submission is referred to, not repeated on every row.
    """
    text = _diagnosis(check, result)
    # The check's own message says its limits where they decided; a finding or a mistake's
    # sentence does not, and a "Bad" of 0% beside FAIL would leave the student guessing.
    note = limit_note(check) if text != said_of(check).strip() else ""
    return f"{text} {note}" if text and note else text or note


def _diagnosis(check: CheckResult, result: SubmissionResult | None) -> str:
    if check.repairs:  # a verified edit of the student's code: the proof comes first
        return said_of(check).strip()
    lead = leading_finding(check)
    if lead is not None and result is not None and lead in submission_findings(result):
        shown = submission_findings(result)
        rest = next((f for f in check.findings if f not in shown and f.kind in LEADING_FINDINGS), None)
        return _("Caused by the problem above.") + (f" {said_of(rest).strip()}" if rest else "")
    if lead is not None:
        return said_of(lead).strip()
    if check.diagnoses:
        return diagnosis_line(check.diagnoses[0])
    return said_of(check).strip()


def diagnosis_and_figures(check: CheckResult) -> str:
    """The diagnosis sentence and the figures in one line, for places with room for one line only."""
    return " — ".join(p for p in (diagnosis(check), figures(check)) if p)


def error_line(v: Verdict) -> str:
    """A verdict in one line; compile errors as "file:line (stage): message"."""
    if v.file:
        where = v.file + (f":{v.line}" if v.line is not None else "")
        stage = f" ({v.stage})" if v.stage else ""
        return f"{where}{stage}: {said_of(v)}"
    if v.stage:
        return f"{v.id} ({v.stage}): {said_of(v)}"
    return f"{v.id}: {said_of(v)}"


def error_block(v: Verdict, indent: str = "    ") -> str:
    """``error_line`` and, for a compile error, the source lines it points at, numbered."""
    lines = [error_line(v)]
    width = max((len(str(n)) for n, _ in v.source), default=0)
    lines += [f"{indent}{n:>{width}} | {text}" for n, text in v.source]
    return "\n".join(lines)


def compile_errors(result: SubmissionResult) -> list[Verdict]:
    return [v for v in result.errors if v.id in COMPILE_ERRORS]


def other_errors(result: SubmissionResult) -> list[Verdict]:
    """The verdicts that are not compile errors and that no failed check already reports."""
    any_failed = any(not c.passed for c in result.checks)
    return [
        v for v in result.errors
        if v.id not in COMPILE_ERRORS and not (v.id in CHECK_VERDICTS and any_failed)
    ]


def not_graded_by(result: SubmissionResult) -> Optional[Verdict]:
    """The verdict that is not the student's fault (the grader's, the lab's) and so leaves the
    submission ungraded: its points are not a mark. None when every verdict is the student's."""
    return next((v for v in result.errors if v.fault is not Fault.STUDENT), None)


def not_graded_words(verdict: Verdict) -> str:
    """ "not graded: the grader failed, not a mistake of yours" for the header and the summary."""
    return _("not graded: {why}, not a mistake of yours").format(why=_(verdict.id.title))


def not_graded(check: CheckResult, result: SubmissionResult) -> bool:
    """A check that failed only because something stopped grading (it measured nothing)."""
    return not check.passed and not check.metrics and bool(result.errors)


def unmarked(check: CheckResult, result: SubmissionResult) -> bool:
    """A check left unmeasured by a verdict not the student's: its 0 points are no mark, and the
    sinks say "not graded" instead of a failure."""
    return not_graded(check, result) and not_graded_by(result) is not None


def shown_checks(result: SubmissionResult, show_hidden: bool) -> list[CheckResult]:
    return [c for c in result.checks if show_hidden or not c.hidden]


def hidden_summary(checks: Iterable[CheckResult]) -> str:
    """ "2 hidden checks: 1 passed, 3/4 points." or "" when there are none."""
    hidden = [c for c in checks if c.hidden]
    if not hidden:
        return ""
    n_pass = sum(c.passed for c in hidden)
    got = sum(c.score for c in hidden)
    out_of = sum(c.max_score for c in hidden)
    return ngettext("{n} hidden check: {passed} passed, {points} points.",
                    "{n} hidden checks: {passed} passed, {points} points.", len(hidden)).format(
        n=len(hidden), passed=n_pass, points=points(got, out_of))


# -- what a student may read before the hidden checks are released ------------------------

WITHHELD = "the details concern a hidden check and are shown when your instructor releases it"


def _hidden_words(result: SubmissionResult) -> list[str]:
    """The hidden checks' ids, and their scenes where no visible check uses the same scene."""
    visible_scenes = {c.scene for c in result.checks if not c.hidden}
    words = {c.id for c in result.checks if c.hidden}
    words |= {c.scene for c in result.checks if c.hidden and c.scene and c.scene not in visible_scenes}
    return sorted(words, key=len, reverse=True)


def _mentions(text: str, words: Iterable[str]) -> bool:
    return any(re.search(rf"(?<![\w-]){re.escape(w)}(?![\w-])", text) for w in words)


def _seen_in(text: str, checks: list[CheckResult]) -> Optional[tuple[str, list[tuple[CheckResult, str]]]]:
    """A "..., Seen in: a (scene s), b (scene t, ...)" verdict split into its head and (check, entry) parts."""
    head, mark, seen = text.partition("Seen in: ")
    if not mark:
        return None
    starts = []
    for c in checks:
        for m in re.finditer(re.escape(f"{c.id} (scene "), seen):
            if m.start() == 0 or seen[:m.start()].endswith(", "):
                starts.append((m.start(), c))
    starts.sort(key=lambda x: x[0])
    if not starts or starts[0][0] != 0:
        return None
    parts = []
    for i, (at, c) in enumerate(starts):
        end = starts[i + 1][0] if i + 1 < len(starts) else len(seen)
        parts.append((c, seen[at:end].rstrip().removesuffix(",").rstrip(".")))
    return head, parts


# Verdicts that end grading part way: whose checks they stopped says when they happened.
_STOPPING = (VerdictKind.TIMEOUT, VerdictKind.TOO_SLOW, VerdictKind.CRASH)


def public_verdict(v: Verdict, result: SubmissionResult) -> Optional[Verdict]:
    """``v`` as a student may read it while hidden checks are unreleased; None when it is only about them.

    A submission-level verdict ("Seen in: diffuse (scene ...), hidden-sum (scene
    ...)") keeps its visible checks' part only; a sentence naming a hidden check
    or its scene in any other way says that the details are withheld.
    """
    words = _hidden_words(result)
    if words and v.id in _STOPPING and not any(c.message.startswith("not graded") for c in result.checks
                                               if not c.hidden):
        # It stopped no visible check, so it happened while hidden ones ran: even its kind ("Problems:
        # timeout" beside every visible check passed) would say something of them.  Deferred: the
        # hidden checks' own results carry it when they are released.
        return None
    if not words or not _mentions(v.message + " " + (v.file or ""), words):
        return v
    if all(c.passed for c in result.checks if not c.hidden):
        return None  # only about hidden checks, and nothing visible to explain: deferred likewise
    split = _seen_in(v.message, result.checks)
    if split is not None:
        head, parts = split
        shown = [entry for c, entry in parts if not c.hidden]
        if not shown:
            return None
        message = f"{head}Seen in: {', '.join(shown)}"
        if not _mentions(message, words):
            return replace(v, message=message, text=None)
    first = re.split(r";|\. ", v.message, maxsplit=1)[0].strip()
    message = f"{first}; {WITHHELD}" if first and not _mentions(first, words) else WITHHELD.capitalize()
    return replace(v, message=message, text=None, file=None if v.file and _mentions(v.file, words) else v.file)


def public_errors(result: SubmissionResult) -> list[Verdict]:
    """Every verdict as ``public_verdict`` gives it (those only about hidden checks left out)."""
    return [pv for v in result.errors if (pv := public_verdict(v, result)) is not None]


def public_skipped(result: SubmissionResult) -> list[str]:
    """The "not checked" sentences that name no hidden check or scene."""
    words = _hidden_words(result)
    return [s for s in result.skipped if not _mentions(s, words)]


def public_notes(result: SubmissionResult, show_hidden: bool = False) -> list[str]:
    """The "not checked" sentences a report shows (``public_skipped`` unless ``show_hidden``), in
    the report's language."""
    return [said_note(result, s) for s in (result.skipped if show_hidden else public_skipped(result))]


def summary(result: SubmissionResult, *, show_hidden: bool = True) -> str:
    """ "phong: 7.5/10 points, 3 of 4 checks passed." plus what stopped grading.

    Without ``show_hidden`` and with hidden checks, neither the points nor the
    hidden checks' outcomes are given away: only the visible checks are counted.
    """
    checks = shown_checks(result, show_hidden)
    n_hidden = len(result.checks) - len(checks)
    n_pass = sum(c.passed for c in checks)
    if n_hidden:
        text = _("{lab}: {passed} of {checks} visible checks passed").format(
            lab=result.lab, passed=n_pass, checks=len(checks))
        text += ngettext("; {n} hidden check is graded too.", "; {n} hidden checks are graded too.",
                         n_hidden).format(n=n_hidden)
    elif (blocked := not_graded_by(result)) is not None:
        text = f"{result.lab}: {not_graded_words(blocked)}."
    else:
        text = _("{lab}: {points} points").format(lab=result.lab, points=points(result.score, result.max_score))
        text += _(", {passed} of {checks} checks passed.").format(passed=n_pass, checks=len(checks)) if checks else "."
    shown = result if show_hidden else replace(result, errors=public_errors(result))
    problems = sorted({v.id for v in compile_errors(shown) + other_errors(shown)})
    if problems:
        text += " " + _("Problems: {ids}.").format(ids=", ".join(problems))
    # What is judged once for the whole submission (alpha, inputs never written) is said
    # here, where every platform's output begins, since no single check carries it.
    for f in result.findings:
        text += " " + said_of(f).strip()
    return text


def image_caption(name: str) -> str:
    """The caption of an image of CheckResult.images."""
    fixed = {
        "reference": N_("Reference"),
        "student": N_("Your shader"),
        "error": N_("Error"),
        "dont_care": N_("Don't-care pixels"),
        "marked": N_("Your shader, failing pixels marked"),
        "alpha:reference": N_("Reference alpha"),
        "alpha:student": N_("Your alpha"),
    }
    if name in fixed:
        return _(fixed[name])
    if name.startswith("mutant:"):
        return _("Closest known mistake: {mistake}").format(mistake=name.split(":", 1)[1])
    words = {"student": _("your shader"), "reference": _("reference")}
    parts = [words.get(p, p.replace("_", " ").replace("-", " ")) for p in name.split(":")]
    text = " — ".join(parts)
    return text[:1].upper() + text[1:]


def image_order(names: Iterable[str]) -> list[str]:
    """Reference, student (or their ramps), error, don't-care, mutants, then the rest."""
    rank = {"reference": 0, "ramp:reference": 0, "student": 1, "ramp:student": 1, "marked": 2, "error": 2,
            "alpha:reference": 3, "alpha:student": 3, "dont_care": 3}
    names = list(names)
    return sorted(names, key=lambda n: (rank.get(n, 4 if n.startswith("mutant:") else 5), names.index(n)))
