"""The class report: one self-contained HTML page about every student of a batch.

Four plots (matplotlib, Agg backend, embedded as PNG data URIs): the score
distribution, the pass rate of each check, the most frequent diagnoses, and
each student's image error against the time their shader took to render;
then a table of the students with their score, verdicts and diagnoses.

It reads results only (rows of the batch's database, as ``(student, result)``
pairs, like ``csv_report``); it renders no scene.

Image error of a student = the mean over their checks of the ``mean_error``
metric (display units, shown in 8-bit levels); render time = the sum over
their checks of the ``render_s`` metric.  Students without either (a shader
that did not compile, a rejected archive) are counted under the scatter, not drawn.
"""
from __future__ import annotations

import base64
import html
import io
import math
import unicodedata
from collections import Counter
from pathlib import Path
from dataclasses import dataclass
from typing import Callable, Iterable, Mapping, Optional, Sequence

from ..model.errors import MissingExtraError
from ..model.findings import FINDING_KINDS
from ..model.result import SubmissionResult
from ..model.similarity import SimilarPair, SimilarSide
from ..model.text import one_line
from . import wording
from .i18n import said_of

e = html.escape

CSS = """
:root { --ink: #1d2330; --muted: #5d6677; --line: #dde1e8; --paper: #fff; --page: #f3f5f8;
  --pass: #17803d; --pass-bg: #e4f5ea; --fail: #b42318; --fail-bg: #fdecea; }
* { box-sizing: border-box; }
body { margin: 0; background: var(--page); color: var(--ink);
  font: 15px/1.5 system-ui, -apple-system, "Segoe UI", Roboto, "Helvetica Neue", Arial, sans-serif; }
main { max-width: 1180px; margin: 0 auto; padding: 28px 24px 48px; }
h1 { font-size: 26px; margin: 0 0 4px; } h2 { font-size: 18px; margin: 0 0 12px; }
section, header { background: var(--paper); border: 1px solid var(--line); border-radius: 10px;
  padding: 20px 22px; margin: 0 0 18px; }
.stats { display: flex; flex-wrap: wrap; gap: 6px 28px; color: var(--muted); margin: 8px 0 0; }
.stats b { color: var(--ink); font-size: 20px; display: block; }
.plots { display: grid; grid-template-columns: repeat(auto-fit, minmax(460px, 1fr)); gap: 18px; }
.plots section { margin: 0; }
.plots img { width: 100%; height: auto; display: block; }
.note { color: var(--muted); font-size: 13px; margin: 6px 0 0; }
table { border-collapse: collapse; width: 100%; }
th, td { text-align: left; padding: 6px 10px; border-bottom: 1px solid var(--line); vertical-align: top; font-size: 14px; }
th { font-size: 12px; text-transform: uppercase; letter-spacing: .05em; color: var(--muted); }
td.num, th.num { text-align: right; font-variant-numeric: tabular-nums; white-space: nowrap; }
.badge { display: inline-block; font-weight: 700; font-size: 11px; padding: 2px 8px; border-radius: 999px; }
.badge.pass { color: var(--pass); background: var(--pass-bg); } .badge.fail { color: var(--fail); background: var(--fail-bg); }
.verdict { display: inline-block; font-size: 12px; border-radius: 4px; padding: 0 6px; margin: 0 4px 2px 0;
  background: #fff1e0; border: 1px solid #f3d9a4; }
.scroll { overflow-x: auto; }
footer { color: var(--muted); font-size: 12px; text-align: center; margin-top: 24px; }
.id { color: var(--muted); font-size: 12px; font-family: ui-monospace, monospace; }
ol.causes { margin: 0; padding-left: 22px; } ol.causes li { margin: 0 0 12px; } ol.causes p { margin: 0; }
.who { font-size: 13px; }
#similar details { border-top: 1px solid var(--line); padding: 8px 0; } #similar summary { cursor: pointer; }
.pair { display: grid; grid-template-columns: 1fr 1fr; gap: 14px; margin-top: 8px; }
.pair .side { min-width: 0; } .pair p { margin: 0 0 4px; } .pair .file { color: var(--muted); font-size: 12px; }
.pair pre { font: 12px/1.4 ui-monospace, monospace; background: #f7f8fa; border: 1px solid var(--line);
  border-radius: 6px; padding: 8px; overflow-x: auto; margin: 0 0 8px; max-height: 520px; }
.pair mark { background: #ffe08a; }
"""

PASS_COLOUR, FAIL_COLOUR, BAR_COLOUR = "#17803d", "#b42318", "#2f5fd0"


def import_plotting() -> None:
    """Import what the plots need (matplotlib's figure and Agg canvas: 0.3-0.5 s, most of it
    its font manager).  A batch calls it in a thread of its own while its workers grade, when
    the cores are not quite busy, instead of at the end, before the report; quietly, since
    a missing matplotlib is reported by the report itself."""
    try:
        _import_matplotlib()
    except Exception:
        pass


def _import_matplotlib() -> None:
    """matplotlib's figure and Agg canvas, imported with the property tables of its artists'
    ``set()`` docstrings left out.  matplotlib writes each Artist class's table as the class
    is defined (``matplotlib.artist.kwdoc``, which reads every setter's docstring): a quarter
    of the import's CPU time (0.1 of 0.4 s, paid while the workers grade), for text nothing
    here reads.  kwdoc is put back at once; a matplotlib imported before is left as it is."""
    import sys

    if "matplotlib.figure" in sys.modules:
        return
    import matplotlib.artist as artist

    kwdoc = getattr(artist, "kwdoc", None)  # a matplotlib without it is imported as it is
    if kwdoc is not None:
        artist.kwdoc = lambda _artist: ""
    try:
        import matplotlib.backends.backend_agg  # noqa: F401
        import matplotlib.figure  # noqa: F401
    finally:
        if kwdoc is not None:
            artist.kwdoc = kwdoc


def require_plotting() -> None:
    """Raise MissingExtraError now, before a class is graded, where matplotlib is not installed
    (a student's install leaves it out: it is the ``teacher`` extra's)."""
    import importlib.util

    if importlib.util.find_spec("matplotlib") is None:
        raise MissingExtraError("matplotlib", "teacher", "the class report (its plots)")


def _figure(width: float = 6.4, height: float = 3.6, layout: Optional[str] = "constrained"):
    require_plotting()
    _import_matplotlib()
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=(width, height), dpi=110, layout=layout)
    FigureCanvasAgg(fig)
    return fig


def _data_uri(fig) -> str:
    buf = io.BytesIO()
    fig.savefig(buf, format="png")
    return "data:image/png;base64," + base64.b64encode(buf.getvalue()).decode("ascii")


def _finite(x: Optional[float]) -> Optional[float]:
    """``x`` when it is a finite number; None for a metric a check did not measure (absent or NaN)."""
    return x if x is not None and math.isfinite(x) else None


# -- what the plots show ----------------------------------------------------------


def image_error(result: SubmissionResult) -> Optional[float]:
    """Mean over the checks of ``mean_error`` (display units), None when no check measured it."""
    values = [v for v in (_finite(c.metrics.get("mean_error")) for c in result.checks) if v is not None]
    return sum(values) / len(values) if values else None


def render_time(result: SubmissionResult) -> Optional[float]:
    """Sum over the checks of ``render_s`` (seconds), None when no check rendered."""
    values = [v for v in (_finite(c.metrics.get("render_s")) for c in result.checks) if v is not None]
    return sum(values) if values else None


def diagnosis_counts(results: Iterable[SubmissionResult]) -> Counter:
    """Diagnosis id -> number of students with it on at least one failed check (the closest one)."""
    counts: Counter = Counter()
    for r in results:
        counts.update({c.diagnoses[0].id for c in r.checks if not c.passed and c.diagnoses})
    return counts


def verdict_counts(results: Iterable[SubmissionResult]) -> Counter:
    counts: Counter = Counter()
    for r in results:
        counts.update({v.id for v in r.errors})
    return counts


def check_pass_rates(results: Sequence[SubmissionResult], check_ids: Sequence[str]) -> dict[str, tuple[int, int]]:
    """Check id -> (students who passed it, students who have it)."""
    out = {cid: [0, 0] for cid in check_ids}
    for r in results:
        for c in r.checks:
            if c.id in out:
                out[c.id][1] += 1
                out[c.id][0] += bool(c.passed)
    return {k: (v[0], v[1]) for k, v in out.items()}


@dataclass(frozen=True)
class SharedCause:
    """One cause that several students' failed checks share: a named mistake (its id) or an
    image-level finding (its kind), what it is in words, who has it and on which checks."""
    key: str  # the mistake's id, or "finding:<kind>"
    words: str
    students: tuple[str, ...]
    checks: tuple[tuple[str, int], ...]  # (check id, students failing it with this cause), most first


def _sentence(text: str) -> str:
    return text[:1].upper() + text[1:] + ("" if text.endswith(".") else ".")


def _causes(result: SubmissionResult) -> dict[str, tuple[str, dict[str, None]]]:
    """A student's causes: key -> (words, the failed checks it explains, in the result's order:
    a set's order changed from one run to the next, and with it the report's ties).  Per failed
    check the cause a report leads with: the finding that explains the picture, else the
    closest mistake."""
    out: dict[str, tuple[str, dict[str, None]]] = {}
    for c in result.checks:
        if c.passed:
            continue
        lead = wording.leading_finding(c)
        if lead is not None:
            key, words = f"finding:{lead.kind}", _sentence(FINDING_KINDS[lead.kind])
        elif c.diagnoses:
            key, words = c.diagnoses[0].id, said_of(c.diagnoses[0]).strip()
        else:
            continue
        out.setdefault(key, (words, {}))[1][c.id] = None
    for f in result.findings:  # judged once per submission (the alpha, an input never written)
        out.setdefault(f"finding:{f.kind}", (_sentence(FINDING_KINDS[f.kind]), {}))
    return out


def shared_causes(rows: Sequence[tuple[str, SubmissionResult]], at_least: int = 2) -> list[SharedCause]:
    """The causes at least ``at_least`` students share, most students first, so that a teacher
    explains each once ("14 students: ..."); the words are the ones most students read."""
    words: dict[str, Counter] = {}
    students: dict[str, list[str]] = {}
    checks: dict[str, Counter] = {}
    for student, r in rows:
        for key, (text, ids) in _causes(r).items():
            words.setdefault(key, Counter())[text] += 1
            students.setdefault(key, []).append(student)
            checks.setdefault(key, Counter()).update(list(ids))
    groups = [SharedCause(key, words[key].most_common(1)[0][0], tuple(who), tuple(checks[key].most_common()))
              for key, who in students.items() if len(who) >= at_least]
    return sorted(groups, key=lambda g: (-len(g.students), g.key))


def _shared_causes_html(groups: Sequence[SharedCause], n: int, names: Mapping[str, str],
                        feedback: Optional[str]) -> str:
    items = []
    for g in groups:
        name = g.key.removeprefix("finding:")
        checks = ", ".join(f"{e(cid)} ({k})" for cid, k in g.checks)
        who = ", ".join(_who(s, names, feedback, with_id=False) for s in g.students)
        items.append(f'<li><p><b>{len(g.students)} student{"s" if len(g.students) != 1 else ""}</b>: '
                     f'{e(g.words)} <code>{e(name)}</code></p>'
                     + (f'<p class="note">failing {checks}</p>' if checks else "")
                     + f'<p class="who">{who}</p></li>')
    return ('<section id="shared-causes"><h2>Shared mistakes</h2>'
            f'<p class="note">Causes that at least two of the {n} students share, each said once: the mistake '
            "their pictures look like, or what explains the picture (black, one flat colour, an input never "
            "written), with the checks it fails and who.</p>"
            f'<ol class="causes">{"".join(items)}</ol></section>')


def _marked(text: str, ranges: Sequence[tuple[int, int]]) -> str:
    """``text`` escaped, the shared ``ranges`` (character offsets, possibly overlapping) in <mark>."""
    out, at = [], 0
    for start, end in sorted(ranges):
        start = max(start, at)
        if end <= start:
            continue
        out += [e(text[at:start]), "<mark>", e(text[start:end]), "</mark>"]
        at = end
    out.append(e(text[at:]))
    return "".join(out)


def _side_html(side: SimilarSide, names: Mapping[str, str], feedback: Optional[str]) -> str:
    files = []
    for name, text in side.files:
        ranges = [(r.start, r.end) for r in side.regions if r.file == name]
        files.append(f'<p class="file">{e(name)}</p><pre>{_marked(text, ranges)}</pre>')
    return (f'<div class="side"><p><b>{_who(side.student, names, feedback)}</b>: '
            f"{side.shared:.0%} of its distinctive code is in the other's</p>{''.join(files)}</div>")


def _similar_html(pairs: Sequence[SimilarPair], n: int, names: Mapping[str, str], feedback: Optional[str]) -> str:
    if not pairs:
        body = f'<p class="note">No pair of the {n} students is similar over the thresholds.</p>'
    else:
        items = []
        for p in pairs:
            a, b = p.a, p.b
            items.append(
                f"<details><summary>{_who(a.student, names, None, with_id=False)} and "
                f"{_who(b.student, names, None, with_id=False)}: {a.shared:.0%} and {b.shared:.0%} of their "
                "distinctive code shared"
                f'</summary><div class="pair">{_side_html(a, names, feedback)}{_side_html(b, names, feedback)}'
                "</div></details>")
        body = "".join(items)
    return ('<section id="similar"><h2>Similar submissions</h2>'
            '<p class="note">Pairs whose code is alike once comments, layout, the names the students chose and '
            "the spelling of numbers are set aside. A submission's distinctive code is what is left when the "
            "lab's starter code and what many of the class write alike are taken out; each pair shows the share "
            "of each one's distinctive code that the other has too, and marks it. Similar is all this says: two "
            "students can write the same code from the same lecture; look at both before asking them. The "
            "grades do not change.</p>"
            f"{body}</section>")


# -- plots ------------------------------------------------------------------------


def _score_plot(results: Sequence[SubmissionResult]) -> str:
    fig = _figure()
    ax = fig.add_subplot()
    max_score = max((r.max_score for r in results), default=0.0) or 1.0
    scores = [_finite(r.score) or 0.0 for r in results]
    step = 1.0 if max_score <= 40 else max_score / 20
    n_bins = int(math.floor(max_score / step)) + 1
    edges = [i * step - step / 2 for i in range(n_bins + 1)]
    ax.hist(scores, bins=edges, color=BAR_COLOUR, edgecolor="white")
    ax.set_xlim(-step / 2 - 0.1, max_score + step / 2 + 0.1)
    ax.set_xlabel(f"score (out of {wording.number(max_score)})")
    ax.set_ylabel("students")
    ax.yaxis.get_major_locator().set_params(integer=True)
    if scores:
        mean = sum(scores) / len(scores)
        ax.axvline(mean, color="#333", linestyle="--", linewidth=1)
        ax.annotate(f"mean {wording.number(mean)}", (mean, 1), xycoords=("data", "axes fraction"),
                    xytext=(4, -14), textcoords="offset points", fontsize=9)
    return _data_uri(fig)


def _pass_rate_plot(rates: dict[str, tuple[int, int]], hidden: set[str]) -> str:
    ids = list(rates)
    fig = _figure(height=max(2.4, 0.32 * len(ids) + 1.0))
    ax = fig.add_subplot()
    fractions = [rates[i][0] / rates[i][1] if rates[i][1] else 0.0 for i in ids]
    labels = [f"{i} (hidden)" if i in hidden else i for i in ids]
    y = list(range(len(ids)))[::-1]
    ax.barh(y, fractions, color=[PASS_COLOUR if f >= 0.5 else FAIL_COLOUR for f in fractions])
    ax.set_yticks(y, labels, fontsize=9)
    ax.set_xlim(0, 1.12)
    ax.set_xlabel("students who passed")
    ax.xaxis.set_major_formatter(lambda x, _pos: f"{x:.0%}")
    for yi, i, f in zip(y, ids, fractions):
        ax.text(f + 0.01, yi, f"{rates[i][0]}/{rates[i][1]}", va="center", fontsize=8)
    return _data_uri(fig)


def _diagnosis_plot(counts: Counter, n_students: int, top: int = 12) -> str:
    items = counts.most_common(top)
    fig = _figure(height=max(2.4, 0.32 * len(items) + 1.0))
    ax = fig.add_subplot()
    y = list(range(len(items)))[::-1]
    ax.barh(y, [n for _, n in items], color="#d08a0b")
    ax.set_yticks(y, [k for k, _ in items], fontsize=9)
    ax.set_xlabel(f"students (of {n_students})")
    ax.xaxis.get_major_locator().set_params(integer=True)
    for yi, (_, n) in zip(y, items):
        ax.text(n, yi, f" {n}", va="center", fontsize=8)
    ax.set_xlim(0, max([n for _, n in items], default=1) * 1.15 + 0.5)
    return _data_uri(fig)


ERROR_FLOOR = 0.01  # 8-bit levels: a perfect match is drawn here on the log axis


def _scatter_plot(points: list[tuple[str, float, float, bool]], label_top: int = 6) -> str:
    return _data_uri(scatter_figure(points, label_top))


LABEL_FONT = 8  # points


def _label_offsets(ax, anchors: list[tuple[str, float, float]], dpi: float) -> list[tuple[str, float, float, float, float]]:
    """Each label's (text, x, y, horizontal and vertical offset in points): right of its point,
    or left of it where it would run past the axes; moved up or down a line at a time until
    its box clears every label placed before it; left out when no clear place is within three
    lines either way (an unreadable pile of names helps nobody).  The boxes are estimated from
    the text's length at the font size (no renderer needed), in display units from the axes'
    position and limits as they are set."""
    px = dpi / 72.0
    height = LABEL_FONT * 1.25
    right_edge = ax.get_window_extent().x1  # the axes box: known without a renderer
    placed: list[tuple[float, float, float, float]] = []
    out = []
    for text, x, y in sorted(anchors, key=lambda a: -a[2]):
        dx, dy = ax.transData.transform((x, y))
        width = 0.62 * LABEL_FONT * len(text)
        ox = 4.0 if dx + (4 + width) * px <= right_edge else -4.0 - width
        for step in (0, -1, 1, -2, 2, -3, 3):
            off = 3 + step * height
            box = (dx + ox * px, dy + off * px, dx + (ox + width) * px, dy + (off + height) * px)
            if not any(box[0] < b[2] and b[0] < box[2] and box[1] < b[3] and b[1] < box[3] for b in placed):
                placed.append(box)
                out.append((text, x, y, 4.0 if ox > 0 else -4.0, off))
                break
    return out


def scatter_figure(points: list[tuple[str, float, float, bool]], label_top: int = 6):
    """Render time (x) against mean image error in 8-bit levels (y, log: 0 and 10^9 on one
    plot): the matplotlib Figure, names on the worst and the slowest points."""
    from matplotlib.ticker import NullLocator

    # Margins of its own, not a layout engine's: the names are placed against the axes'
    # position before anything is drawn, which a layout engine would move at the draw.  Its
    # tick labels (decades, seconds) have one width whatever the class.
    fig = _figure(layout=None)
    fig.subplots_adjust(left=0.105, right=0.975, bottom=0.135, top=0.97)
    ax = fig.add_subplot()

    def y(p) -> float:
        return max(p[2] * 255.0, ERROR_FLOOR)

    for passed, colour, name in ((True, PASS_COLOUR, "passed"), (False, FAIL_COLOUR, "failed")):
        sel = [p for p in points if p[3] == passed]
        if sel:
            ax.scatter([p[1] for p in sel], [y(p) for p in sel], s=26, alpha=0.8, color=colour, label=name,
                       edgecolors="white", linewidths=0.5)
    ax.set_yscale("log")
    # The decades alone: a log axis over 10^-2..10^3 has some forty minor ticks, invisible at
    # this size, and laying them out was a third of the class report's time.
    ax.yaxis.set_minor_locator(NullLocator())
    ax.set_xlabel("shader render time, all checks (s)")
    ax.set_ylabel("mean image error (8-bit levels)")
    ax.set_xlim(left=0)
    top = max([y(p) for p in points], default=1.0)
    ax.set_ylim(ERROR_FLOOR / 2, max(top * 3, 10.0))
    ax.get_xlim()  # the right limit from the data, now: the labels are placed against it
    worst = [p for p in sorted(points, key=lambda p: (-p[2], -p[1])) if p[2] > 0][:label_top]
    slowest = sorted(points, key=lambda p: -p[1])[:2]
    anchors = [(p[0], p[1], y(p)) for p in {p[0]: p for p in worst + slowest}.values()]
    for text, x, yv, ox, off in _label_offsets(ax, anchors, fig.dpi):
        moved = {"arrowprops": {"arrowstyle": "-", "color": "#999", "linewidth": 0.6}} if off != 3 else {}
        ax.annotate(text, (x, yv), xytext=(ox, off), textcoords="offset points", fontsize=LABEL_FONT,
                    ha="left" if ox > 0 else "right", **moved)
    ax.axhline(0.5, color="#999", linewidth=0.8, linestyle=":")
    ax.annotate("default tolerance 0.5/255", (1, 0.5), xycoords=("axes fraction", "data"), xytext=(-4, 3),
                textcoords="offset points", fontsize=7, ha="right", color="#777")
    if points:
        ax.legend(fontsize=8, loc="upper left")
    return fig


# -- the page ---------------------------------------------------------------------


def _verdicts_html(result: SubmissionResult) -> str:
    return "".join(f'<span class="verdict" title="{e(said_of(v))}">{e(v.id)}</span>'
                   for v in result.errors)


def _sort_key(name: str) -> str:
    """A name as a class list orders it: by its letters, accents aside (Čeněk beside Cecilia,
    not after Zoe), case aside; the id breaks ties."""
    return unicodedata.normalize("NFKD", name).encode("ascii", "ignore").decode("ascii").casefold()


def _who(student: str, names: Mapping[str, str], feedback: Optional[str], with_id: bool = True) -> str:
    """A student as the page names them: their name, linked to their feedback, and their id
    (what the files and the CSV use) beside it where it differs."""
    shown = names.get(student) or student
    text = e(shown)
    if feedback is not None:
        text = f'<a href="{e(feedback)}/{e(student)}.html">{text}</a>'
    if with_id and shown != student:
        text += f' <span class="id">{e(student)}</span>'
    return text


def _student_table(rows: Sequence[tuple[str, SubmissionResult]], feedback: Optional[str],
                   names: Mapping[str, str]) -> str:
    body = []
    for student, r in rows:
        name = _who(student, names, feedback)
        diagnoses = sorted({c.diagnoses[0].id for c in r.checks if not c.passed and c.diagnoses})
        n_pass = sum(c.passed for c in r.checks)
        badge = '<span class="badge pass">PASS</span>' if r.passed else '<span class="badge fail">FAIL</span>'
        err, t = image_error(r), render_time(r)
        body.append(
            f"<tr><td>{name}</td><td>{badge}</td>"
            f'<td class="num">{e(wording.points(r.score, r.max_score))}</td>'
            f'<td class="num">{n_pass}/{len(r.checks)}</td>'
            f"<td>{_verdicts_html(r)}</td><td>{e(', '.join(diagnoses))}</td>"
            f'<td class="num">{"" if err is None else e(wording.level(err))}</td>'
            f'<td class="num">{"" if t is None else e(wording.seconds(t))}</td></tr>'
        )
    return ('<section><h2>Students</h2><div class="scroll"><table><thead><tr><th>Student</th><th>Status</th>'
            '<th class="num">Score</th><th class="num">Checks</th><th>Verdicts</th><th>Diagnoses</th>'
            '<th class="num">Mean error</th><th class="num">Render time</th></tr></thead>'
            f'<tbody>{"".join(body)}</tbody></table></div></section>')


def _in_order(rows: Iterable[tuple[str, SubmissionResult]], names: Mapping[str, str]) -> list:
    """The rows as the page lists them: by the name a person reads, then by id."""
    return sorted(rows, key=lambda r: (_sort_key(names.get(r[0]) or r[0]), r[0]))


def render_class_report(rows: Iterable[tuple[str, SubmissionResult]], *, lab: str = "",
                        check_ids: Optional[Sequence[str]] = None, title: Optional[str] = None,
                        feedback: Optional[str] = "feedback", names: Optional[Mapping[str, str]] = None,
                        similar: Optional[Sequence[SimilarPair]] = None,
                        drawn: Optional[Mapping[str, str]] = None) -> str:
    """The page as one string.

    ``rows``: (student, result) of every student (the latest attempt each);
    ``check_ids``: the columns of the pass-rate plot, in order (default: as
    the results list them); ``feedback``: the folder, relative to the page,
    holding ``<student>.html`` to link to (None: no links); ``names``: student
    id -> the name a person reads (the id where there is none); ``similar``: the
    pairs of similar submissions (None: not compared, no section); ``drawn``: plot title ->
    its picture's data URI, for plots of class_plots already drawn (elsewhere, at once).
    """
    names = dict(names or {})
    rows = _in_order(rows, names)
    results = [r for _, r in rows]
    lab = lab or (results[0].lab if results else "")
    title = one_line(title or f"Class report: {lab}")
    n = len(results)
    scores = [_finite(r.score) or 0.0 for r in results]
    max_score = max((r.max_score for r in results), default=0.0)
    verdicts = verdict_counts(results)

    stats = [("students", str(n)), ("passed every check", str(sum(r.passed for r in results)))]
    if scores:
        ordered = sorted(scores)
        median = ordered[n // 2] if n % 2 else (ordered[n // 2 - 1] + ordered[n // 2]) / 2
        stats += [("mean score", f"{wording.number(sum(scores) / n)}/{wording.number(max_score)}"),
                  ("median score", wording.number(median))]
    stats += [(k, str(v)) for k, v in verdicts.most_common()]
    parts = [
        "<!DOCTYPE html>", '<html lang="en"><head><meta charset="utf-8">',
        '<meta name="viewport" content="width=device-width, initial-scale=1">',
        f"<title>{e(title)}</title><style>{CSS}</style></head><body><main>",
        f'<header><h1>{e(title)}</h1><div class="stats">'
        + "".join(f"<span><b>{e(v)}</b>{e(k)}</span>" for k, v in stats) + "</div></header>",
    ]
    if results:
        drawn = dict(drawn or {})
        parts.append('<div class="plots">')
        for name, draw, note in class_plots(rows, check_ids=check_ids, names=names):
            uri = drawn[name] if name in drawn else draw()
            parts.append(f'<section><h2>{e(name)}</h2><img src="{uri}" alt="{e(name)}">'
                         + (f'<p class="note">{e(note)}</p>' if note else "") + "</section>")
        parts.append("</div>")
        groups = shared_causes(rows)
        if groups:
            parts.append(_shared_causes_html(groups, n, names, feedback))
        if similar is not None:
            parts.append(_similar_html(similar, n, names, feedback))
        parts.append(_student_table(rows, feedback, names))
    else:
        parts.append('<section><p class="note">No results yet.</p></section>')
    versions = sorted({r.grader_version for r in results if r.grader_version})
    renderers = sorted({r.renderer for r in results if r.renderer})
    foot = "Made by glgrade" + (f" {', '.join(versions)}" if versions else "")
    if renderers:
        foot += f"; renderer: {'; '.join(renderers)}"
    parts.append(f"<footer>{e(foot)}.</footer></main></body></html>")
    return "\n".join(parts)


def class_plots(rows: Iterable[tuple[str, SubmissionResult]], *, check_ids: Optional[Sequence[str]] = None,
                names: Optional[Mapping[str, str]] = None) -> list[tuple[str, Callable[[], str], str]]:
    """The report's plots of ``rows`` (as render_class_report takes them): (title, a function that
    draws it and returns its data URI, the note under it), in the page's order.  Each can be
    drawn on its own, in any process that has the rows."""
    names = dict(names or {})
    rows = _in_order(rows, names)
    results = [r for _, r in rows]
    if check_ids is None:
        check_ids = list(dict.fromkeys(c.id for r in results for c in r.checks))
    hidden = {c.id for r in results for c in r.checks if c.hidden}
    n = len(results)
    diagnoses = diagnosis_counts(results)
    points = []
    for student, r in rows:
        err, t = image_error(r), render_time(r)
        if err is not None and t is not None:
            points.append((names.get(student) or student, t, err, r.passed))
    rates = check_pass_rates(results, check_ids)
    plots = [
        ("Score distribution", lambda: _score_plot(results), ""),
        ("Pass rate per check", lambda: _pass_rate_plot(rates, hidden), ""),
    ]
    if diagnoses:
        plots.append(("Most frequent diagnoses", lambda: _diagnosis_plot(diagnoses, n),
                      "Students whose failed checks look like each known mistake (the closest match per check)."))
    left_out = n - len(points)
    plots.append(("Image error against render time", lambda: _scatter_plot(points),
                  "Per student: mean over the checks of the mean error (log scale; a perfect match is drawn "
                  f"at {ERROR_FLOOR}), against the time the shader took to render every check."
                  + (f" {left_out} student(s) without pictures (not compiled, rejected, timed out) are not shown."
                     if left_out else "")))
    return plots


def write_class_report(rows: Iterable[tuple[str, SubmissionResult]], path: str | Path, **options) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(render_class_report(rows, **options), encoding="utf-8")
    return path
