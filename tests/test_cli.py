"""The glgrade command as a student and a teacher run it (real processes)."""
from __future__ import annotations

import json
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
CORRECT = ROOT / "examples" / "submissions" / "phong-correct"
FAULTY = ROOT / "tests" / "submissions" / "faulty"


def glgrade(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "grader.cli", *map(str, args)], capture_output=True,
                          text=True, cwd=cwd or ROOT, timeout=300)


def test_labs_lists_every_lab():
    out = glgrade("labs")
    assert out.returncode == 0
    for lab in ("lighting-terms", "shading-modes", "light-sources", "normals"):
        assert lab in out.stdout


@pytest.fixture(scope="module")
def correct_run(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("cli")
    out = glgrade("check", "lighting-terms", CORRECT, "--json", tmp / "r.json", "--html", tmp / "r.html",
                  "--junit", tmp / "r.xml")
    return out, tmp


def test_check_passes_a_correct_submission(correct_run):
    out, _ = correct_run
    assert out.returncode == 0, out.stdout + out.stderr
    assert "PASS" in out.stdout and "ambient" in out.stdout


def test_check_json_has_the_documented_keys(correct_run):
    _, tmp = correct_run
    data = json.loads((tmp / "r.json").read_text(), parse_constant=lambda c: pytest.fail(f"non-JSON {c}"))
    for key in ("lab", "passed", "score", "max_score", "checks", "errors", "time_s", "renderer"):
        assert key in data
    assert data["lab"] == "lighting-terms" and data["passed"] is True and data["score"] == data["max_score"]
    for c in data["checks"]:
        for key in ("id", "passed", "score", "max_score", "message", "metrics", "time_s", "diagnoses"):
            assert key in c
        assert c["time_s"] > 0 and "max_error" in c["metrics"]
    assert "llvmpipe" in data["renderer"]  # the renderer that drew the pictures (tests run on Mesa's)


def test_check_html_is_self_contained(correct_run):
    _, tmp = correct_run
    html = (tmp / "r.html").read_text()
    assert html.count("data:image/png;base64,") >= 3
    assert 'src="http' not in html and "href=\"http" not in html


def test_check_fails_a_faulty_submission_with_exit_1_and_names_the_mistake(tmp_path):
    from grader.diagnose.submission import write_reference_submission
    from grader.io.labs import find_lab

    folder = write_reference_submission(find_lab("lighting-terms"), tmp_path / "s", "half-vector-not-normalized")
    out = glgrade("check", "lighting-terms", folder, "--json", tmp_path / "r.json")
    assert out.returncode == 1
    data = json.loads((tmp_path / "r.json").read_text())
    assert any(d["id"] == "half-vector-not-normalized" for c in data["checks"] for d in c["diagnoses"])
    assert "FAIL" in out.stdout


@pytest.mark.parametrize("args", [("check", "no-such-lab", CORRECT), ("check", "lighting-terms", ROOT / "nowhere"),
                                  ("check", "lighting-terms", FAULTY / "compile-error" / "phong.vert")])
def test_check_exits_2_when_it_cannot_grade(args):
    out = glgrade(*args)
    assert out.returncode == 2
    assert out.stderr.startswith("glgrade: ") and "Traceback" not in out.stderr


def test_compile_error_exit_1_and_printed_with_file_and_line():
    out = glgrade("check", "lighting-terms", FAULTY / "compile-error")
    assert out.returncode == 1
    assert "phong.frag:8" in out.stdout


def test_submit_bundle_has_files_and_a_verifiable_manifest(tmp_path):
    from grader.classroom.bundle import verify_bundle

    bundle = tmp_path / "b.zip"
    out = glgrade("submit", "lighting-terms", CORRECT, "-o", bundle)
    assert out.returncode == 0, out.stderr
    with zipfile.ZipFile(bundle) as zf:
        assert sorted(zf.namelist()) == ["manifest.json", "phong.frag", "phong.vert"]
        manifest = json.loads(zf.read("manifest.json"))
    assert manifest["lab"] == "lighting-terms" and manifest["result"]["passed"] is True
    assert verify_bundle(bundle) == []


def test_render_writes_png_and_exr(tmp_path):
    from grader.io.images import read_image

    for suffix in ("png", "exr"):
        path = tmp_path / f"out.{suffix}"
        out = glgrade("render", "sphere-directional", "--shading", "gouraud", "--size", "64", "-o", path)
        assert out.returncode == 0, out.stderr
        image = read_image(path)
        assert image.shape[:2] == (64, 64) and image[..., :3].max() > 0.5


@pytest.mark.parametrize("args", [("info",), ("check", "lighting-terms", CORRECT)])
def test_without_egl_the_message_says_what_to_install(args):
    """No EGL vendor library: exit 2 with installation advice, not a traceback."""
    import os

    env = {**os.environ, "__EGL_VENDOR_LIBRARY_FILENAMES": "/nonexistent/egl_vendor.json"}
    out = subprocess.run([sys.executable, "-m", "grader.cli", *map(str, args)], capture_output=True,
                         text=True, cwd=ROOT, timeout=120, env=env)
    assert out.returncode == 2
    assert "apt-get install libegl1 libegl-mesa0 libgl1-mesa-dri" in out.stderr
    assert "Traceback" not in out.stderr


def test_info_names_the_renderer_the_reports_name(tmp_path):
    """glgrade info said "256 bits" where every report said "128 bits": the workers set
    llvmpipe's vector width, and info now shows the renderer as they run it."""
    info = glgrade("info")
    assert info.returncode == 0, info.stderr
    renderer = info.stdout.splitlines()[0].removeprefix("GL_RENDERER: ")
    out = glgrade("check", "lighting-terms", CORRECT, "--json", tmp_path / "r.json")
    assert out.returncode == 0, out.stderr
    assert json.loads((tmp_path / "r.json").read_text())["renderer"].startswith(renderer + " / ")


def test_a_version_the_renderer_lacks_is_not_graded_rather_than_zero_points(tmp_path):
    # GLSL 4.60 is real GLSL that llvmpipe's OpenGL 4.5 does not compile: 0 points would read as
    # a mark the student earned, so the header and every row say "not graded" and whose limit it is.
    for src in CORRECT.iterdir():
        (tmp_path / src.name).write_text(src.read_text().replace("#version 330 core", "#version 460 core"))
    out = glgrade("check", "lighting-terms", tmp_path, "--json", tmp_path / "r.json", "--html", tmp_path / "r.html")
    head = out.stdout.splitlines()[0]
    assert "not graded: the grader failed, not a mistake of yours" in head, out.stdout
    assert "points" not in head and "FAIL" not in out.stdout
    assert "cannot compile this version of GLSL (its limit, not your shader's)" in " ".join(out.stdout.split())
    verdicts = json.loads((tmp_path / "r.json").read_text())["errors"]
    assert {v["id"] for v in verdicts} == {"grader-failed"}
    page = (tmp_path / "r.html").read_text()  # the page says the same: no score, no FAIL badge
    assert "not graded: the grader failed, not a mistake of yours" in page
    assert 'class="badge fail"' not in page and 'class="num">0</span>' not in page
    assert page.count('class="badge ungraded"') == 1 + 8  # the header's and each visible check's
