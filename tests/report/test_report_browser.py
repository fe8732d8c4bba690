"""The HTML a student and a teacher open, as a browser shows it: headless Chromium loads each
page and reports what it decoded and laid out.

What only a browser can tell: that every picture decodes (data URIs, their size), that a
page fits a narrow window without scrolling sideways (long compile errors, wide tables),
and that the class report's links reach the feedback pages. The pages are real: the
submissions are graded with real renders, the class through a real batch.
"""
from __future__ import annotations

import html
import json
import re
import shutil
import subprocess
from pathlib import Path

import pytest

from grader.classroom.batch import run_batch
from grader.diagnose.submission import write_reference_submission
from grader.grading.session import GradingSession
from grader.io.labs import find_lab
from grader.report.html import write_html
from grader.model.request import GradingRequest, WorkerLimits

CHROMIUM = next((path for path in map(shutil.which, ("chromium", "chromium-browser", "google-chrome")) if path), None)
pytestmark = pytest.mark.skipif(CHROMIUM is None, reason="needs Chromium (scripts/setup.sh installs it)")
LAB = find_lab("lighting-terms")

# Added at the end of a copy of the page, beside it (so relative links resolve as in the
# page): once everything has loaded, what the browser made of it, as JSON in a <pre>.
PROBE = """<script>
window.addEventListener("load", () => {
  const images = [...document.images];
  const links = [...document.querySelectorAll("a[href]")].map(a => a.href).filter(h => h.startsWith("file:"));
  const out = document.createElement("pre");
  out.id = "glgrade-probe";
  out.textContent = JSON.stringify({
    images: images.length,
    undecoded: images.filter(i => !i.complete || i.naturalWidth === 0).map(i => i.alt || i.src.slice(0, 60)),
    page_width: document.documentElement.scrollWidth, window_width: window.innerWidth,
    links: links, text: document.body.innerText.slice(0, 20000)});
  document.body.appendChild(out);
});
</script>"""


def shown(page: Path, width: int) -> dict:
    """What Chromium decoded and laid out of ``page`` in a window ``width`` pixels wide."""
    probe = page.with_name(f".probe-{page.name}")
    probe.write_text(page.read_text(encoding="utf-8").replace("</body>", PROBE + "</body>"), encoding="utf-8")
    try:
        proc = subprocess.run([CHROMIUM, "--headless", "--no-sandbox", "--disable-gpu", "--hide-scrollbars",
                               f"--window-size={width},900", "--virtual-time-budget=10000", "--dump-dom",
                               probe.as_uri()], capture_output=True, text=True, timeout=120)
    finally:
        probe.unlink()
    found = re.search(r'<pre id="glgrade-probe">(.*?)</pre>', proc.stdout, re.S)
    assert found, f"Chromium showed no probe for {page.name}: {proc.stderr[-2000:]}"
    return json.loads(html.unescape(found.group(1)))


def _fits(seen: dict) -> None:
    assert seen["undecoded"] == [], f"pictures the browser could not decode: {seen['undecoded']}"
    assert seen["page_width"] <= seen["window_width"], (
        f"the page is {seen['page_width']} px wide in a {seen['window_width']} px window: it scrolls sideways")


def test_a_failing_submissions_report_decodes_every_picture_and_fits_a_narrow_window(ctx, tmp_path):
    folder = write_reference_submission(LAB, tmp_path / "student", "half-vector-not-normalized")
    result = GradingSession(ctx).grade(GradingRequest.of(LAB, artifacts=tmp_path / "pictures", images=True), folder)
    page = write_html(result, tmp_path / "report.html")
    tags = page.read_text(encoding="utf-8").count("<img")
    assert tags >= 3 * len(result.checks)  # reference, student and error picture of every check at least
    for width in (500, 1280):
        seen = shown(page, width)
        _fits(seen)
        assert seen["images"] == tags
        assert "looks exactly like" in seen["text"] and "normalize(l + v)" in seen["text"]


def test_a_compile_error_with_a_long_line_scrolls_in_its_box_not_the_page(ctx, tmp_path):
    folder = write_reference_submission(LAB, tmp_path / "student")
    frag = folder / "phong.frag"
    long_line = "    vec3 colourOfTheLightThatIsNeverDeclaredAnywhere = " + " + ".join(
        f"undeclaredTerm{i} * vec3({i}.0)" for i in range(12)) + ";"
    frag.write_text(frag.read_text().replace("void main()\n{", "void main()\n{\n" + long_line, 1))
    result = GradingSession(ctx).grade(GradingRequest.of(LAB), folder)
    assert result.errors and {e.id for e in result.errors} == {"compile-error"}
    seen = shown(write_html(result, tmp_path / "report.html"), 500)
    _fits(seen)
    assert "undeclaredTerm0" in seen["text"]


def test_the_class_report_links_every_feedback_page_and_each_page_shows(tmp_path):
    classroom = tmp_path / "class"
    write_reference_submission(LAB, classroom / "ada")
    write_reference_submission(LAB, classroom / "grace-hopper", "specular-missing")
    (classroom / "linus").mkdir()
    (classroom / "linus" / "phong.vert").write_text("this is not GLSL\n")
    (classroom / "linus" / "phong.frag").write_text("#version 330 core\nvoid main() {}\n")
    summary = run_batch(GradingRequest.of(LAB, seed=1, include_hidden=True, images=True, limits=WorkerLimits(timeout=120)),
                        classroom, tmp_path / "out", jobs=1)
    assert summary.graded == 3
    report = tmp_path / "out" / "class-report.html"
    seen = shown(report, 1280)
    _fits(seen)
    pages = {Path(link.split("#")[0].removeprefix("file://")).name for link in seen["links"]}
    assert {"ada.html", "grace-hopper.html", "linus.html"} <= pages
    for name in ("ada", "grace-hopper", "linus"):
        page = tmp_path / "out" / "feedback" / f"{name}.html"
        assert page.is_file()
        feedback = shown(page, 500)
        _fits(feedback)
    assert "specular" in feedback["text"] or "compile" in feedback["text"].lower()
