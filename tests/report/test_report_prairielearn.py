"""PrairieLearn's results.json: score fraction, gradable, images under the 1 MB limit."""
from __future__ import annotations

import base64
import json

from grader.report.prairielearn import prairielearn_results, write_prairielearn


def test_score_tests_and_images(some_fail, tmp_path):
    d = prairielearn_results(some_fail)
    assert d["gradable"] is True and "format_errors" not in d
    assert d["score"] == 2 / 6
    assert [t["name"] for t in d["tests"]] == ["phong-diffuse", "phong-specular", "phong-geometry"]
    spec = d["tests"][1]
    assert spec["points"] == 0 and spec["max_points"] == 3
    assert "(matches: no-specular)" in spec["message"] and "max 181.0/255" in spec["output"]
    labels = [i["label"] for i in d["images"]]
    assert labels == ["phong-specular: Your shader", "phong-specular: Reference", "phong-specular: Error"]
    assert all(i["url"].startswith("data:image/png;base64,") for i in d["images"])
    assert json.loads(write_prairielearn(d, tmp_path / "results.json").read_text()) == d


def png_width(uri: str) -> int:
    png = base64.b64decode(uri.split(",", 1)[1])
    return int.from_bytes(png[16:20], "big")


def test_large_images_keep_the_file_under_1_mb(big_images, tmp_path):
    d = prairielearn_results(big_images)
    size = write_prairielearn(d, tmp_path / "results.json").stat().st_size
    assert size < 1_000_000
    assert sum(len(i["url"]) for i in d["images"]) <= 900_000
    assert len(d["images"]) == 9  # every image, at a reduced size
    assert all(png_width(i["url"]) < 400 for i in d["images"])
    assert "9 image(s) are shown at a reduced size and 0 left out" in d["message"]


def test_a_small_image_budget_leaves_images_out(big_images):
    d = prairielearn_results(big_images, max_image_bytes=300_000)
    assert sum(len(i["url"]) for i in d["images"]) <= 300_000
    assert 0 < len(d["images"]) < 9
    assert f"{9 - len(d['images'])} left out" in d["message"]
    assert prairielearn_results(big_images, max_image_bytes=0)["images"] == []


def test_small_images_go_in_as_they_are(some_fail):
    d = prairielearn_results(some_fail)
    assert all(png_width(i["url"]) == 64 for i in d["images"])
    assert "reduced" not in d["message"]


def test_compile_error_is_not_gradable(compile_error):
    d = prairielearn_results(compile_error)
    assert d["gradable"] is False and d["score"] == 0
    assert d["format_errors"] == [
        "phong.frag:12 (fragment): 'vec3' : syntax error: syntax error [near \"nrm\"]",
        "phong.vert:30 (vertex): undeclared identifier 'uLightPos'",
    ]


def test_runtime_verdicts_are_gradable(nan_metrics):
    d = prairielearn_results(nan_metrics)
    assert d["gradable"] is True and d["score"] == 0
    json.dumps(d, allow_nan=False)


def test_hidden_checks_count_but_say_nothing(with_hidden):
    d = prairielearn_results(with_hidden)
    assert d["score"] == 3 / 6
    text = json.dumps(d)
    assert "SECRET-HIDDEN-DETAIL" not in text and "hidden-lights" not in text
    assert [t["name"] for t in d["tests"]] == ["visible-ok", "hidden check", "hidden check"]
    assert "hidden-lights" in json.dumps(prairielearn_results(with_hidden, show_hidden=True))
