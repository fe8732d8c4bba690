"""PrairieLearn's external-grader results.json (docs.prairielearn.com/externalGrading, "Grading results").

``score`` is a fraction in 0..1; a submission that did not compile is
``gradable: false`` with ``format_errors`` (PrairieLearn then neither awards nor
takes points, nor counts the attempt).  PrairieLearn limits the whole file to
1 MB: the text is bounded first (budget.py: at most ``TEXT_LIMIT``, cut where
it is cut with a note saying so), then the pictures of failed checks go in
``images`` as PNG data URIs, as many as fit in what is left.

PrairieLearn's results.json has no format field.  Its ``<pl-external-grader-results>``
element shows ``message`` and ``output`` (the file's and each test's) through an
ANSI-to-HTML converter, which escapes markup but turns ESC sequences into colours and
styles, and puts ``name`` and ``description`` through its template's HTML escaping.  So a
shader's ``#error <script>`` is shown as the text it is, and what must not reach the file
raw is a control character: every string is made printable (model/text.py) as the file is
written, whatever a message was built from.
"""
from __future__ import annotations

import json
from pathlib import Path
from typing import Any, Iterator, Optional

from ..io.images import png_data_uri, read_image
from ..model.result import CheckResult, SubmissionResult
from ..model.text import printable_tree
from ..model.verdicts import NOT_BUILT, Fault, VerdictKind
from . import wording
from .i18n import _, said_note, said_of, speaking
from .budget import bounded

FILE_LIMIT = 1_000_000  # bytes, PrairieLearn's limit for results.json
TEXT_LIMIT = 400_000  # bytes of the file without its images: the rest is for the pictures
CUT_WHY = "to keep the result under PrairieLearn's 1 MB limit"
_MARGIN = 4_096  # room for the note about left-out images and the JSON around each image
# The lighting checks' pictures, then the colour lab's (ramps, chromaticity diagram).
IMAGE_KINDS = ("student", "reference", "error", "ramp:student", "ramp:reference", "chromaticity")
# Not gradable (the student loses no attempt): files that could not be built (invalid input),
# and faults not the student's (no grade at all).
NOT_GRADABLE = NOT_BUILT | {k for k in VerdictKind if k.fault is not Fault.STUDENT}



def _size(d: dict[str, Any]) -> int:
    return len(_dumps(d).encode("utf-8"))


def _dumps(d: dict[str, Any]) -> str:
    return json.dumps(d, ensure_ascii=False, allow_nan=False)


def _test(c: CheckResult, show_hidden: bool) -> dict[str, Any]:
    if c.hidden and not show_hidden:  # no id, scene, figures or points: only that it passed
        return {
            "name": _("hidden check"),
            "message": _("passed") if c.passed else _("failed"),
            "output": _("The details of hidden checks are not shown."),
        }
    output = [said_of(c)] if c.message else []
    fig = wording.figures(c)
    if fig:
        output.append(_("Figures: {figures}").format(figures=fig))
    output.extend(wording.diagnosis_lines(c))
    return {
        "name": c.id,
        "description": c.title,
        "points": wording.finite(c.score),
        "max_points": wording.finite(c.max_score),
        "message": _("Passed.") if c.passed else wording.diagnosis(c),
        "output": "\n".join(output),
    }


def _data_uris(path: str) -> Iterator[str]:
    """The image as a data URI, then at half and a quarter of the size (for when it does not fit)."""
    yield png_data_uri(path=path)
    image = read_image(path)
    for step in (2, 4):
        if min(image.shape[:2]) >= 8 * step:
            yield png_data_uri(image=image[::step, ::step])


def _add_images(d: dict[str, Any], checks: list[CheckResult], max_image_bytes: int) -> tuple[int, int]:
    """Add the failed checks' images while they fit; how many were left out and how many shrunk.

    Each image gets an even share of the space left: one too large for its share
    goes in at half or a quarter of its size, or, if even that is too large, at
    its smallest as long as the space lasts.
    """
    wanted = [(c, kind) for c in checks for kind in IMAGE_KINDS if kind in c.images]
    budget = min(max_image_bytes, FILE_LIMIT - _size(d) - _MARGIN)
    left_out = shrunk = 0
    for i, (c, kind) in enumerate(wanted):
        label = f"{c.id}: {wording.image_caption(kind)}"
        overhead = len(_dumps({"label": label, "url": ""}).encode("utf-8")) + 2
        share = budget / (len(wanted) - i) - overhead
        try:
            versions = list(_data_uris(c.images[kind]))
        except OSError:
            versions = []
        fitting = [u for u in versions if len(u) <= share] or [u for u in versions[-1:] if len(u) <= budget - overhead]
        if not fitting:
            left_out += 1
            continue
        shrunk += fitting[0] is not versions[0]
        d["images"].append({"label": label, "url": fitting[0]})
        budget -= len(fitting[0]) + overhead
    return left_out, shrunk


def prairielearn_results(
    result: SubmissionResult, *, max_image_bytes: int = 900_000, show_hidden: bool = False,
    lang: Optional[str] = None,
) -> dict[str, Any]:
    """The results.json dict, under 1 MB whatever the images, its words in ``lang`` (i18n.py;
    None: the language already spoken).

    ``max_image_bytes`` bounds the images' data URIs together; hidden checks
    count but show only passed/failed unless ``show_hidden``.
    """
    if lang is not None:
        with speaking(lang):
            return prairielearn_results(result, max_image_bytes=max_image_bytes, show_hidden=show_hidden)
    errors = result.errors if show_hidden else wording.public_errors(result)
    skipped = result.skipped if show_hidden else wording.public_skipped(result)
    blocking = [v for v in errors if v.id in NOT_GRADABLE]
    tests = [_test(c, show_hidden) for c in result.checks]
    max_score = wording.finite(result.max_score)
    score = wording.finite(result.score) / max_score if max_score > 0 and not blocking else 0.0
    d: dict[str, Any] = {
        "gradable": not blocking,
        "score": min(max(score, 0.0), 1.0),
        "message": wording.summary(result, show_hidden=show_hidden),
        "output": "\n".join([wording.error_line(v) for v in errors]
                            + [_("Not checked: {reason}").format(reason=said_note(result, s)) for s in skipped]),
        "tests": tests,
        "images": [],
    }
    if blocking:
        d["format_errors"] = [wording.error_block(v) for v in blocking]
    d = bounded(d, TEXT_LIMIT, CUT_WHY, measure=_size)
    failed = [c for c in result.checks if not c.passed and (show_hidden or not c.hidden)]
    left_out, shrunk = _add_images(d, failed, max_image_bytes)
    if left_out or shrunk:
        d["message"] += " " + _("To keep the result under PrairieLearn's 1 MB limit, {shrunk} image(s) are shown "
                                "at a reduced size and {left_out} left out.").format(shrunk=shrunk, left_out=left_out)
    return d


def write_prairielearn(d: dict[str, Any], path: str | Path = "/grade/results/results.json") -> Path:
    """Write ``d``, every string of it printable (model/text.py); its text is bounded once more
    (a grader failure's message is not built above)."""
    d = bounded(printable_tree(d), FILE_LIMIT - _MARGIN, CUT_WHY, measure=_size)
    if _size(d) > FILE_LIMIT:  # only images can be left over the limit here: they go, and the file says so
        d = {**d, "images": [], "message": d.get("message", "") + " The images were left out (1 MB limit)."}
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(_dumps(d), encoding="utf-8")
    return path


# -- the platform sink (report/sinks.py) ---------------------------------------------


def platform_results(result: SubmissionResult) -> dict[str, Any]:
    """Hidden checks count and show only passed/failed; the pictures are read here, so this runs
    before the folder that holds them goes."""
    return prairielearn_results(result)


def platform_failed(message: str, max_score: float, elapsed_s: float) -> dict[str, Any]:
    """The grader's own failure: not gradable, so that it costs the student no attempt."""
    return {
        "gradable": False,
        "score": 0.0,
        "message": "The grader failed, not your submission; this attempt does not count. Please tell your instructor.",
        "output": message,
        "format_errors": [f"grader failed: {message}"],
        "tests": [],
        "images": [],
    }


def write_results(d: dict[str, Any], path: str | Path) -> Path:
    return write_prairielearn(d, path)
