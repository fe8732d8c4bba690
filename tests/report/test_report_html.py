"""The HTML report: self-contained, with the images inline and every part of the result on the page."""
from __future__ import annotations

import base64
from dataclasses import replace
import re
from html.parser import HTMLParser

from grader.report.html import render_html, write_html
from report_samples import MISSING_SPECULAR, with_first_error


class Links(HTMLParser):
    """Every src/href on the page, and whether the markup nests properly."""

    VOID = {"meta", "img", "br", "hr", "link", "input", "source"}

    def __init__(self):
        super().__init__()
        self.urls, self.stack, self.problems = [], [], []

    def handle_starttag(self, tag, attrs):
        self.urls += [v for k, v in attrs if k in ("src", "href") and v]
        if tag not in self.VOID:
            self.stack.append(tag)

    def handle_endtag(self, tag):
        if not self.stack or self.stack.pop() != tag:
            self.problems.append(tag)


def parse(page: str) -> Links:
    p = Links()
    p.feed(page)
    p.close()
    assert not p.problems and not p.stack, (p.problems, p.stack)
    return p


def test_images_are_inline_png_data_uris(some_fail):
    page = render_html(some_fail)
    links = parse(page)
    images = [u for u in links.urls if u.startswith("data:")]
    assert len(images) == 9  # 4 of the passing check, 5 of the failing one (with the mutant)
    for uri in images:
        assert uri.startswith("data:image/png;base64,")
        assert base64.b64decode(uri.split(",", 1)[1])[:8] == b"\x89PNG\r\n\x1a\n"


def test_nothing_is_fetched(some_fail, compile_error):
    for result in (some_fail, compile_error):
        page = render_html(result)
        for url in parse(page).urls:
            assert url.startswith(("data:", "#")), url
        assert not re.search(r"""(src|href)\s*=\s*["']?\s*(https?:)?//""", page)
        assert "@import" not in page and "url(" not in page
        assert "<script" not in page and "<link" not in page


def test_card_content(some_fail):
    page = render_html(some_fail)
    assert "PASS" in page and "FAIL" in page
    assert MISSING_SPECULAR in page and "(matches: no-specular)" in page
    for caption in ("Reference", "Your shader", "Error", "Don&#x27;t-care pixels", "Closest known mistake: no-specular"):
        assert caption in page
    assert "181.0/255" in page and "18.30%" in page and "31%" in page
    assert "yellow: 25.5/255 or more" in page  # the heatmap's scale, from metrics["heatmap_max"]
    assert "Spot light cones were not checked" in page
    assert 'id="check-phong-specular"' in page and 'href="#check-phong-specular"' in page
    assert "width: 33.3%" in page  # the score bar, 2 of 6 points


def test_compile_errors_at_the_top_in_monospace(compile_error):
    page = render_html(compile_error, title="Lab 3 feedback")
    assert "<title>Lab 3 feedback</title>" in page
    pre = re.search(r"<pre>(.*?)</pre>", page, re.S).group(1)
    assert "phong.frag:12 (fragment)" in pre and "phong.vert:30 (vertex)" in pre
    assert "[near &quot;nrm&quot;]" in pre  # escaped, not markup
    assert page.index("<pre>") < page.index("Not checked")
    # checks that were not graded get a table row but no card of their own
    assert "not graded: the shaders did not compile" in page
    assert "<article" not in page and 'href="#check-' not in page


def test_student_text_is_escaped(compile_error):
    page = render_html(with_first_error(compile_error, message="<img src=x onerror=alert(1)>"))
    assert "<img src=x" not in page and "&lt;img src=x" in page


def test_hidden_checks_shown_by_default_and_withheld_on_request(with_hidden, tmp_path):
    assert "hidden-lights" in render_html(with_hidden)
    page = write_html(with_hidden, tmp_path / "r.html", show_hidden=False).read_text(encoding="utf-8")
    assert "hidden-lights" not in page and "SECRET-HIDDEN-DETAIL" not in page
    assert "2 hidden checks: 1 passed" in page


def test_missing_image_file_does_not_break_the_page(some_fail):
    broken = replace(some_fail.checks[1], images={**some_fail.checks[1].images, "student": "/nonexistent/student.png"})
    page = render_html(replace(some_fail, checks=(some_fail.checks[0], broken, *some_fail.checks[2:])))
    assert "image not available" in page
    parse(page)


def test_nan_metrics(nan_metrics):
    page = render_html(nan_metrics)
    assert "n/a" in page and "inf" in page and "Some pixels are NaN or infinite." in page
    assert 'class="errors"' not in page  # the check's own verdict is shown on its card, not again


def test_timeout_in_the_problems_box(timed_out):
    page = render_html(timed_out)
    box = re.search(r'<section class="errors">(.*?)</section>', page, re.S).group(1)
    assert "timeout: the shaders took longer than 60 s" in box
