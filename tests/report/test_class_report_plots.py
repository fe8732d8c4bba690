"""The class report's scatter plot: students' names on its points, never on top of each other."""
from __future__ import annotations

import itertools

import pytest
from matplotlib.text import Text

from grader.report.class_report import scatter_figure


def _name_boxes(fig):
    """The names drawn, and each one's text box (without the line that ties a moved name to its point)."""
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    (ax,) = fig.axes
    names = [t for t in ax.texts if not t.get_text().startswith("default tolerance")]
    return names, [Text.get_window_extent(t, renderer) for t in names]


@pytest.mark.parametrize("spread", [0.0, 0.0005, 0.003, 0.02])
def test_names_on_crowded_points_do_not_overlap(spread):
    # Eight failing students whose render times and errors (nearly) coincide, as a class whose
    # submissions share one mistake gives, and a crowd of perfect ones at the floor.
    failing = [(f"s{i:03d}-light-vector-not-normalized", 0.040 + spread * i, 0.15 + spread * i, False)
               for i in range(8)]
    passing = [(f"s{i:03d}-correct", 0.040 + spread * i, 0.0, True) for i in range(8, 30)]
    fig = scatter_figure(failing + passing)
    names, boxes = _name_boxes(fig)
    assert len(names) >= 3  # the crowd is named, as far as there is room
    assert all(0 <= box.x0 and box.x1 <= fig.bbox.x1 + 1 for box in boxes)  # none cut off at an edge
    for (a, box_a), (b, box_b) in itertools.combinations(zip(names, boxes), 2):
        overlap_w = min(box_a.x1, box_b.x1) - max(box_a.x0, box_b.x0)
        overlap_h = min(box_a.y1, box_b.y1) - max(box_a.y0, box_b.y0)
        assert overlap_w <= 1 or overlap_h <= 1, (a.get_text(), b.get_text())


def test_a_spread_class_names_its_worst_and_slowest_right_beside_them():
    # The six worst a decade apart in error and far apart in time; the two slowest passed.
    worst = [(f"w{k}", 0.01 + 0.012 * k, 10.0 ** -k, False) for k in range(6)]
    rest = [(f"s{i:03d}", 0.005 + 0.001 * i, 0.0, True) for i in range(20)]
    slow = [("slowest", 0.2, 0.0, True), ("next", 0.15, 0.0, True)]
    names, _ = _name_boxes(scatter_figure(worst + rest + slow))
    assert {t.get_text() for t in names} == {f"w{k}" for k in range(6)} | {"slowest", "next"}
    assert all(abs(t.xyann[0]) == 4 and t.xyann[1] == 3 for t in names)  # nothing crowded: none moved off its line


def test_matplotlib_imported_for_the_plots_keeps_its_own_kwdoc():
    # class_report imports matplotlib with its artists' property tables left out of their
    # docstrings; matplotlib's own kwdoc must be back afterwards.  In a fresh interpreter:
    # here matplotlib is imported already, and the import would be left as it is.
    import subprocess
    import sys

    code = ("import sys; from grader.report.class_report import _import_matplotlib; _import_matplotlib(); "
            "import matplotlib.artist as a, matplotlib.lines as l; "
            "assert 'matplotlib.figure' in sys.modules; "
            "assert a.kwdoc.__module__ == 'matplotlib.artist' and 'linewidth' in a.kwdoc(l.Line2D); print('ok')")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0 and done.stdout.strip() == "ok", done.stderr
