"""A self-contained HTML report: inline CSS, images as PNG data URIs, nothing fetched.

One page per submission: a summary with a score bar, compile errors, an overview
table, then one card per check with its figures, diagnoses and images side by side.
"""
from __future__ import annotations

import html
import math
from pathlib import Path
from typing import Optional

from ..io.images import png_data_uri
from ..model.result import CheckResult, SubmissionResult
from ..model.text import one_line
from . import wording
from .i18n import _, current, said_change, said_of, speaking

CSS = """
:root {
  --ink: #1d2330; --muted: #5d6677; --line: #dde1e8; --paper: #ffffff; --page: #f3f5f8;
  --pass: #17803d; --pass-bg: #e4f5ea; --fail: #b42318; --fail-bg: #fdecea; --accent: #2f5fd0;
}
* { box-sizing: border-box; }
body { margin: 0; background: var(--page); color: var(--ink);
  font: 15px/1.5 system-ui, -apple-system, "Segoe UI", Roboto, "Helvetica Neue", Arial, sans-serif; }
main { max-width: 1180px; margin: 0 auto; padding: 28px 24px 48px; }
h1 { font-size: 26px; margin: 0; }
h2 { font-size: 18px; margin: 0 0 12px; }
h3 { font-size: 17px; margin: 0; }
code, pre { font-family: ui-monospace, "SFMono-Regular", Menlo, Consolas, "DejaVu Sans Mono", monospace; font-size: 13px; }
code { background: #eef1f5; border-radius: 4px; padding: 1px 5px; }
section, .card, .summary { background: var(--paper); border: 1px solid var(--line); border-radius: 10px;
  padding: 20px 22px; margin: 0 0 18px; }
.summary { display: grid; grid-template-columns: 1fr auto; gap: 8px 24px; align-items: end; }
.summary .lab { color: var(--muted); margin: 4px 0 0; }
.score { text-align: right; white-space: nowrap; }
.score .num { font-size: 40px; font-weight: 700; line-height: 1; }
.score .max { color: var(--muted); font-size: 18px; margin-left: 4px; }
.bar { grid-column: 1 / -1; height: 12px; background: #e6e9ef; border-radius: 6px; overflow: hidden; margin-top: 10px; }
.bar > div { height: 100%; background: var(--pass); border-radius: 6px; }
.bar.partial > div { background: #d08a0b; }
.bar.low > div { background: var(--fail); }
.meta { grid-column: 1 / -1; color: var(--muted); font-size: 13px; margin: 4px 0 0; display: flex; flex-wrap: wrap; gap: 4px 20px; }
.meta b { color: var(--ink); font-weight: 600; }
.badge { display: inline-block; font-weight: 700; font-size: 12px; letter-spacing: .06em; padding: 3px 9px;
  border-radius: 999px; vertical-align: middle; }
.badge.pass { color: var(--pass); background: var(--pass-bg); border: 1px solid #b5e2c4; }
.badge.fail { color: var(--fail); background: var(--fail-bg); border: 1px solid #f5c2bd; }
.badge.hidden { color: var(--muted); background: #eef1f5; border: 1px solid var(--line); }
.badge.ungraded { color: #7a5b00; background: #fff6d6; border: 1px solid #ecd98a; white-space: nowrap; }
.score .ungraded { font-size: 16px; font-weight: 700; color: #7a5b00; max-width: 22em; text-align: right; }
.findings { border-color: #f3d9a4; background: #fffbf2; }
.findings h2 { color: #8a5a00; }
.findings ul { margin: 0; padding-left: 20px; }
.findings li { margin: 4px 0; }
.findings .kind { color: var(--muted); font-size: 12px; margin-left: 6px; }
.errors { border-color: #f5c2bd; background: #fffafa; }
.errors h2 { color: var(--fail); }
.errors pre { background: #1f2430; color: #f4f6fa; border-radius: 8px; padding: 14px 16px; margin: 0 0 10px;
  overflow-x: auto; white-space: pre-wrap; word-break: break-word; }
.errors pre .where { color: #ffb4a8; font-weight: 600; }
.errors ul { margin: 0; padding-left: 20px; }
table { border-collapse: collapse; width: 100%; }
th, td { text-align: left; padding: 7px 10px; border-bottom: 1px solid var(--line); vertical-align: top; }
th { font-size: 12px; text-transform: uppercase; letter-spacing: .05em; color: var(--muted); font-weight: 600; }
td.num, th.num { text-align: right; white-space: nowrap; font-variant-numeric: tabular-nums; }
.overview a { color: var(--accent); text-decoration: none; font-weight: 600; }
.overview td:first-child { white-space: nowrap; font-weight: 600; }
.scroll { overflow-x: auto; }
.overview td.diag { min-width: 240px; }
.overview tr:last-child td { border-bottom: 0; }
.card { border-left: 5px solid var(--pass); }
.card.fail { border-left-color: var(--fail); }
.card-head { display: flex; flex-wrap: wrap; align-items: center; gap: 8px 12px; margin-bottom: 6px; }
.card-head .pts { font-weight: 700; margin-left: auto; font-variant-numeric: tabular-nums; }
.card-head .time { color: var(--muted); font-size: 13px; }
.context { color: var(--muted); font-size: 13px; margin: 0 0 8px; }
.message { margin: 6px 0; }
.diagnoses { list-style: none; padding: 0; margin: 10px 0; }
.diagnoses li { background: #fff7e6; border: 1px solid #f3d9a4; border-radius: 8px; padding: 8px 12px; margin-bottom: 6px; }
.diagnoses li.first { font-weight: 600; }
.repair { background: #eef6ff; border: 1px solid #b9d4f3; border-radius: 8px; padding: 8px 12px; margin: 10px 0; }
.repair pre { margin: 6px 0; overflow-x: auto; }
.repair pre span { display: block; }
.repair pre span.at { background: #ffe08a; font-weight: 600; }
.body { display: grid; grid-template-columns: minmax(220px, 300px) 1fr; gap: 20px; align-items: start; margin-top: 12px; }
.figures td, .figures th { padding: 5px 8px; font-size: 13px; }
.figures th { text-transform: none; letter-spacing: 0; font-size: 13px; color: var(--muted); font-weight: 500; }
.images { display: grid; grid-template-columns: repeat(auto-fill, minmax(170px, 1fr)); gap: 14px; }
figure { margin: 0; max-width: 320px; }
figure img { display: block; width: 100%; height: auto; image-rendering: pixelated; border-radius: 6px;
  border: 1px solid var(--line); background: #808080; }
figcaption { font-size: 13px; color: var(--muted); margin-top: 5px; line-height: 1.35; }
figcaption b { color: var(--ink); font-weight: 600; display: block; }
.missing { display: flex; align-items: center; justify-content: center; aspect-ratio: 1; border: 1px dashed var(--line);
  border-radius: 6px; color: var(--muted); font-size: 13px; }
.note, .skipped li { color: var(--muted); }
footer { color: var(--muted); font-size: 12px; text-align: center; margin-top: 24px; }
@media (max-width: 760px) { .body { grid-template-columns: 1fr; } .summary { grid-template-columns: 1fr; } .score { text-align: left; } }
@media print { body { background: #fff; } section, .card, .summary { break-inside: avoid; } }
"""

e = html.escape


def _badge(passed: bool) -> str:
    kind = "pass" if passed else "fail"
    return f'<span class="badge {kind}">{wording.status(passed)}</span>'


def _ungraded_badge() -> str:
    """For what the grader or the lab left ungraded: 0 points there would read as a mark."""
    return '<span class="badge ungraded">' + e(_("not graded")) + "</span>"


def _anchor(check: CheckResult) -> str:
    return "check-" + "".join(ch if ch.isalnum() or ch in "-_" else "-" for ch in check.id)


def _summary(result: SubmissionResult, title: str) -> str:
    fraction = result.score / result.max_score if result.max_score else 0.0
    fraction = min(max(fraction if math.isfinite(fraction) else 0.0, 0.0), 1.0)
    bar_kind = "" if fraction >= 0.999 else ("partial" if fraction >= 0.5 else "low")
    n_pass = sum(c.passed for c in result.checks)
    meta = [(_("Checks passed"), _("{passed} of {checks}").format(passed=n_pass, checks=len(result.checks)))
            ] if result.checks else []
    meta += [
        (_("Renderer"), result.renderer or _("unknown")),
        (_("Total time"), wording.seconds(result.time_s)),
    ]
    if result.grader_version:
        meta.append(("glgrade", result.grader_version))
    if result.seed is not None:
        meta.append((_("Seed"), str(result.seed)))
    meta_html = "".join(f"<span>{e(k)}: <b>{e(v)}</b></span>" for k, v in meta)
    # (the words outside the f-strings: Babel's extractor does not look inside them)
    lab_word = e(_("Lab"))
    out_of = e(_("{points} points").format(points=wording.number(result.max_score)))
    share = e(_("{share} of the points").format(share=f"{fraction:.0%}"))
    blocked = wording.not_graded_by(result)
    if blocked is not None:  # no mark: say whose limit stopped it instead of 0 points
        badge, score, bar = _ungraded_badge(), f'<span class="ungraded">{e(wording.not_graded_words(blocked))}</span>', ""
    else:
        badge = _badge(result.passed)
        score = (f'<span class="num">{e(wording.number(result.score))}</span>'
                 f'<span class="max">/ {out_of}</span>')
        bar = (f'<div class="bar {bar_kind}" role="img" aria-label="{share}">'
               f'<div style="width: {fraction * 100:.1f}%"></div></div>')
    return (
        '<header class="summary">'
        f'<div><h1>{e(title)} {badge}</h1><p class="lab">{lab_word} <code>{e(result.lab)}</code></p></div>'
        f'<div class="score">{score}</div>'
        f'{bar}'
        f'<p class="meta">{meta_html}</p>'
        "</header>"
    )


def _errors(result: SubmissionResult) -> str:
    compile_errors = wording.compile_errors(result)
    others = wording.other_errors(result)
    if not compile_errors and not others:
        return ""
    parts = ['<section class="errors">']
    if compile_errors:
        parts.append("<h2>" + e(_("Your shaders did not compile")) + "</h2><pre>")
        lines = []
        for v in compile_errors:
            line = wording.error_line(v)
            where, sep, rest = line.partition(": ")
            lines.append(f'<span class="where">{e(where)}</span>{e(sep)}{e(rest)}' if sep else e(line))
            lines.extend(e(code) for code in wording.error_block(v).split("\n")[1:])  # the lines it points at
        parts.append("\n".join(lines) + "</pre>")
    if others:
        parts.append("<h2>" + e(_("Other problems") if compile_errors else _("Problems")) + "</h2><ul>")
        parts.extend(f"<li>{e(wording.error_line(v))}</li>" for v in others)
        parts.append("</ul>")
    parts.append("</section>")
    return "".join(parts)


def _findings(result: SubmissionResult) -> str:
    """What is wrong with the submission as a whole, first: it explains what the checks show."""
    found = wording.submission_findings(result)
    if not found:
        return ""
    items = "".join(f'<li>{e(said_of(f))}<span class="kind">({e(f.kind)})</span></li>' for f in found)
    return f'<section class="findings"><h2>{e(wording.findings_heading(result))}</h2><ul>{items}</ul></section>'


def _overview(checks: list[CheckResult], with_card: set[str], result: SubmissionResult) -> str:
    rows = []
    for c in checks:
        hidden = ' <span class="badge hidden">' + e(_("hidden")) + "</span>" if c.hidden else ""
        diag = "" if c.passed else wording.repair_line(c) if c.repairs else wording.diagnosis(c, result)
        name = f'<a href="#{_anchor(c)}">{e(c.id)}</a>' if c.id in with_card else e(c.id)
        ungraded = wording.unmarked(c, result)
        rows.append(
            f"<tr><td>{name}{hidden}</td><td>{_ungraded_badge() if ungraded else _badge(c.passed)}</td>"
            f'<td class="num">{"-" if ungraded else e(wording.points(c.score, c.max_score))}</td>'
            f'<td class="num">{e(wording.metric(c.metrics, "max_error"))}</td>'
            f'<td class="num">{e(wording.metric(c.metrics, "mean_error"))}</td>'
            f'<td class="num">{e(wording.metric(c.metrics, "bad_fraction"))}</td>'
            f'<td class="diag">{e(diag)}</td></tr>'
        )
    return (
        '<section class="overview"><h2>' + e(_("Checks")) + '</h2><div class="scroll"><table><thead><tr>'
        + "".join(f'<th{cls}>{e(word)}</th>' for cls, word in (
            ("", _("Check")), ("", _("Status")), (' class="num"', _("Points")), (' class="num"', _("Max error")),
            (' class="num"', _("Mean error")), (' class="num"', _("Bad pixels")), ("", _("Diagnosis"))))
        + "</tr></thead>"
        f'<tbody>{"".join(rows)}</tbody></table></div></section>'
    )


def _figures(check: CheckResult) -> str:
    rows = []
    for key, (_short, label, _format) in wording.METRICS.items():
        if key in check.metrics:
            rows.append(f'<tr><th>{e(_(label))}</th><td class="num">{e(wording.metric(check.metrics, key))}</td></tr>')
    run_time = e(_("Run time"))
    rows.append(f'<tr><th>{run_time}</th><td class="num">{e(wording.seconds(check.time_s))}</td></tr>')
    return '<table class="figures">' + "".join(rows) + "</table>"


def _caption(name: str, check: CheckResult) -> str:
    text = f"<b>{e(wording.image_caption(name))}</b>"
    if name == "error" and "max_error" not in check.metrics and "coverage_mismatch" in check.metrics:
        text += e(_("white: covered in one picture only (the geometry differs)"))  # a geometry failure
    elif name == "error":
        scale = check.metrics.get("heatmap_max")
        top = _("yellow: {level} or more").format(level=wording.level(scale)) if scale else _("bright: large error")
        text += e(_("heatmap, black: no error, {top}; grey: not compared").format(top=top))
    elif name == "dont_care":
        text += e(_("magenta: left out of the comparison"))
    elif name == "marked":
        text += e(_("cyan squares: the pixels over the threshold"))
    elif name.startswith("alpha:"):
        text += e(_("white: alpha 1 or more, black: alpha 0; blue: nothing drawn"))
    return text


def _image(name: str, path: str, check: CheckResult) -> str:
    try:
        src = png_data_uri(path=path)
        body = f'<img src="{src}" alt="{e(wording.image_caption(name))}">'
    except OSError:
        body = '<div class="missing">' + e(_("image not available")) + "</div>"
    return f"<figure>{body}<figcaption>{_caption(name, check)}</figcaption></figure>"


def _card(check: CheckResult) -> str:
    kind = "pass" if check.passed else "fail"
    hidden = '<span class="badge hidden">' + e(_("hidden")) + "</span>" if check.hidden else ""
    context = []
    if check.scene:
        context.append(e(_("scene")) + f" <code>{e(check.scene)}</code>")
    if check.term:
        context.append(e(_("term")) + f" <code>{e(check.term)}</code>")
    points = e(_("{points} points").format(points=wording.points(check.score, check.max_score)))
    diagnoses = "".join(
        f'<li class="{"first" if i == 0 else ""}">{e(wording.diagnosis_line(d))}</li>'
        for i, d in enumerate(check.diagnoses)
    )
    images = "".join(_image(n, check.images[n], check) for n in wording.image_order(check.images))
    repairs = "".join(_repair(r) for r in check.repairs)
    return (
        f'<article class="card {kind}" id="{_anchor(check)}">'
        f'<div class="card-head"><h3>{e(check.title or check.id)}</h3>'
        f"<code>{e(check.id)}</code>{_badge(check.passed)}{hidden}"
        f'<span class="pts">{points}</span>'
        f'<span class="time">{e(wording.seconds(check.time_s))}</span></div>'
        + (f'<p class="context">{" · ".join(context)}</p>' if context else "")
        + (f'<p class="message">{e(said_of(check))}</p>' if check.message else "")
        + (f'<ul class="diagnoses">{diagnoses}</ul>' if diagnoses else "")
        + repairs
        + f'<div class="body">{_figures(check)}<div class="images">{images}</div></div>'
        "</article>"
    )


def _repair(r) -> str:
    """The student's code around a verified repair, its line highlighted (and the edit, where shown)."""
    width = max((len(str(n)) for n, _t in r.excerpt), default=1)
    rows = []
    for n, text in r.excerpt:
        mark = ' class="at"' if n == r.line else ""
        rows.append(f'<span{mark}>{e(str(n).rjust(width))} | {e(text)}</span>')
    edit = ""
    if r.after is not None:
        edit = '<p class="edit">' + _("change {before} to {after}").format(
            before=f"<code>{e(r.before)}</code>", after=f"<code>{e(r.after)}</code>") + "</p>"
    verified = e(_("(verified: the edit makes {checks} pass)").format(checks=", ".join(r.fixes)))
    return (f'<div class="repair"><p><b>{e(r.file)}:{r.line}</b> {e(said_change(r))} {verified}'
            f'</p><pre>{"".join(rows)}</pre>{edit}</div>')


def render_html(result: SubmissionResult, *, title: Optional[str] = None, show_hidden: bool = True,
                lang: Optional[str] = None) -> str:
    """The whole page as one string, in ``lang`` (i18n.py; None: the language already spoken)."""
    if lang is not None:
        with speaking(lang):
            return render_html(result, title=title, show_hidden=show_hidden)
    # a title may carry a submission's name
    title = one_line(title or _("glgrade report: {lab}").format(lab=result.lab))
    checks = wording.shown_checks(result, show_hidden)
    parts = [
        "<!DOCTYPE html>",
        f'<html lang="{e(current().code)}"><head><meta charset="utf-8">',
        '<meta name="viewport" content="width=device-width, initial-scale=1">',
        f"<title>{e(title)}</title><style>{CSS}</style></head><body><main>",
        _summary(result, title),
        _findings(result),
        _errors(result),
    ]
    # checks that measured nothing (not graded: the shaders did not compile, ...) only get their table row
    graded = [c for c in checks if not wording.not_graded(c, result)]
    if checks:
        parts.append(_overview(checks, {c.id for c in graded}, result))
        parts.extend(_card(c) for c in graded)
    if len(checks) < len(result.checks):
        parts.append('<p class="note">' + e(wording.hidden_summary(result.checks) + " " + _("Their details are not shown."))
                     + "</p>")
    if result.skipped:
        parts.append('<section class="skipped"><h2>' + e(_("Not checked")) + "</h2><ul>")
        parts.extend(f"<li>{e(s)}</li>" for s in wording.public_notes(result, show_hidden=True))
        parts.append("</ul></section>")
    version = f" {result.grader_version}" if result.grader_version else ""
    parts.append("<footer>" + e(_("Made by glgrade{version}.").format(version=version)) + "</footer></main></body></html>")
    return "\n".join(p for p in parts if p)


def write_html(result: SubmissionResult, path: str | Path, **options) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(render_html(result, **options), encoding="utf-8")
    return path


def write_result(result: SubmissionResult, path: str | Path, *, show_hidden: bool = True) -> None:
    """The HTML sink (report/sinks.py)."""
    write_html(result, path, show_hidden=show_hidden)
