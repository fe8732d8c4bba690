"""Fixtures for the oracle tests (docs/oracles.md).

- ``ctx`` and the check that a test leaves no GL error pending come from
  tests/conftest.py: the whole suite shares ONE moderngl EGL context (a
  second one would become current behind the first one's back).  Every
  fixture here that draws goes through ``ctx``, so the check covers them.
- ``scene_path``: every scene file of scenes/ (one test id per scene).
- ``scene_cache``: scenes, renderers, reference renders, geometry probes and
  per-vertex float64 lighting, each made once per session.
- ``fixed_function_images``: Mesa's fixed-function renders of every scene,
  drawn in one spawned child process (fixed_function.py, beside these tests).
- ``artifacts``: images a test registers are written to a folder if it fails
  (``$GLGRADE_TEST_ARTIFACTS/<test>/`` or the test's tmp_path).
- ``figures``: measured figures, written at the end of the run as a table to
  ``build/test-figures/oracle-figures.txt`` (and .json; ``$GLGRADE_TEST_ARTIFACTS``
  instead when set); printed too with ``-v``.
"""
from __future__ import annotations

import json
import os
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import oracle_figures
from render_cache import ReferenceRenders

from grader.compare.masks import CONE_EPS, TERMINATOR_EPS
from grader.compare.oracle import shade
from grader.compare.probe_oracle import corner_dont_care
from grader.io.scenes import list_scenes, load_scene
from grader.model import matrices

SCENE_PATHS = list_scenes()
_FIGURES = pytest.StashKey[list]()


def pytest_generate_tests(metafunc):
    if "scene_path" in metafunc.fixturenames:
        metafunc.parametrize("scene_path", SCENE_PATHS, ids=[p.stem for p in SCENE_PATHS])


# -- per-scene data, made once ---------------------------------------------------
@dataclass
class VertexShading:
    """The float64 lighting of one object's triangle corners, as the reference vertex stage sees them."""

    colour: np.ndarray  # (3n, 4) float64, clamped
    near_boundary: np.ndarray  # (3n,) bool: a decision variable near its boundary, or undefined
    reasons: dict[str, np.ndarray]  # reason -> (3n,) bool
    P: np.ndarray  # (3n, 3) eye-space corner positions
    N: np.ndarray  # (3n, 3) unit eye-space corner normals


class SceneCache(ReferenceRenders):
    """Everything a per-scene oracle test needs, computed at most once per session."""

    def __init__(self, ctx):
        super().__init__(ctx)
        self._scenes: dict[Any, Any] = {}  # Path of a scene file, or a registered key
        self._vertex: dict[Path, list[VertexShading]] = {}

    def register(self, key: str, scene) -> str:
        """Add an in-memory scene (a variant of a file's scene) under ``key``; other methods take the key."""
        self._scenes.setdefault(key, scene)
        return key

    def scene(self, path: Path):
        """The loaded scene; a scene that does not load fails every test of it with its SceneError."""
        if path not in self._scenes:
            try:
                self._scenes[path] = load_scene(path)
            except Exception as exc:  # kept, so that each test of the scene reports it
                self._scenes[path] = exc
        value = self._scenes[path]
        if isinstance(value, Exception):
            raise value
        return value

    def vertex_shading(self, path: Path) -> list[VertexShading]:
        """Per-object corner lighting in float64: P = VM @ position, N = normalize(Nmatrix @ normal)."""
        if path not in self._vertex:
            scene = self.scene(path)
            view = matrices.view_matrix(scene.camera)
            out = []
            for obj, soup in zip(scene.objects, self.renderer(path).meshes):
                vm = view @ matrices.model_matrix(obj.transform)
                positions = soup.positions.astype(np.float64)
                P = positions @ vm[:3, :3].T + vm[:3, 3]
                N = soup.normals.astype(np.float64) @ matrices.normal_matrix(vm).T
                N /= np.linalg.norm(N, axis=1, keepdims=True)
                s = shade(P, N, scene.lighting, obj.material)
                reasons = {
                    "terminator": s.terminator < TERMINATOR_EPS,
                    "cone-edge": s.cone_edge < CONE_EPS,
                    "undefined": np.asarray(s.undefined, dtype=bool),
                }
                near = reasons["terminator"] | reasons["cone-edge"] | reasons["undefined"]
                out.append(VertexShading(s.colour, near, reasons, P, N))
            self._vertex[path] = out
        return self._vertex[path]

    def triangle_dont_care(self, path: Path, flat: bool) -> tuple[np.ndarray, dict[str, int]]:
        """Pixels of triangles whose lighting decided something near a boundary at a corner
        that counts (smooth: any of the three; flat: the provoking, last one), found through
        the probe's ids, which are exact because the probe rasterises like the references
        (checked by the tests).  Returns the mask and, per reason, how many pixels it marks."""
        return corner_dont_care(self.probe(path), [vs.reasons for vs in self.vertex_shading(path)], flat)


@pytest.fixture(scope="session")
def scene_cache(ctx):
    cache = SceneCache(ctx)
    yield cache
    cache.release()


@pytest.fixture(scope="session")
def fixed_function_images(scene_cache):
    """{(scene path, shading): FixedFunctionImage}, all drawn by one spawned child.

    Scenes that do not load or that fixed function cannot draw are left out
    (their tests fail or skip on their own).  If the child fails, the error is
    returned in place of the dict so that every fixed-function test reports it.
    """
    from fixed_function import SHADINGS, render_many, unsupported_reason

    jobs, keys = [], []
    for path in SCENE_PATHS:
        try:
            scene = scene_cache.scene(path)
        except Exception:
            continue
        if unsupported_reason(scene) is None:
            for shading in SHADINGS:
                jobs.append((scene, shading))
                keys.append((path, shading))
    try:
        return dict(zip(keys, render_many(jobs)))
    except Exception as exc:
        return exc


# -- images of a failing comparison -------------------------------------------------
@pytest.hookimpl(hookwrapper=True, tryfirst=True)
def pytest_runtest_makereport(item, call):
    outcome = yield
    report = outcome.get_result()
    setattr(item, f"rep_{report.when}", report)


class Artifacts:
    """Images registered by a test; written only if the test fails."""

    def __init__(self, folder: Path):
        self.folder = folder
        self.images: dict[str, np.ndarray] = {}

    def add(self, name: str, image: np.ndarray) -> None:
        self.images[name] = np.asarray(image, dtype=np.float32)

    def error_image(self, name: str, error: np.ndarray, tolerance: float, compared: np.ndarray) -> None:
        """A heat map of ``error`` scaled so that the tolerance is full scale; grey = not compared."""
        from grader.io.images import heatmap

        self.images[name] = heatmap(error, tolerance, compared)

    def write(self) -> list[Path]:
        from grader.io.images import write_image

        self.folder.mkdir(parents=True, exist_ok=True)
        written = []
        for name, image in self.images.items():
            written.append(write_image(self.folder / f"{name}.png", image))
            written.append(write_image(self.folder / f"{name}.exr", image))
        return written


@pytest.fixture
def artifacts(request, tmp_path):
    root = os.environ.get("GLGRADE_TEST_ARTIFACTS")
    safe = re.sub(r"[^A-Za-z0-9_.-]+", "_", request.node.nodeid).strip("_")
    store = Artifacts(Path(root) / safe if root else tmp_path / "images")
    yield store
    report = getattr(request.node, "rep_call", None)
    if report is not None and report.failed and store.images:
        store.write()


# -- measured figures --------------------------------------------------------------
def pytest_configure(config):
    config.stash[_FIGURES] = []


@pytest.fixture
def figures(request):
    """``figures(oracle, scene, **values)`` records one row for the end-of-run table."""
    rows = request.config.stash[_FIGURES]

    def record(oracle: str, scene: str, **values):
        rows.append({"oracle": oracle, "scene": scene, **values})

    return record


def pytest_sessionfinish(session):
    """Each process's measured rows: an xdist worker leaves its share for the controller to
    merge (tests/conftest.py); a run without workers writes the tables itself."""
    rows = session.config.stash.get(_FIGURES, [])
    worker = getattr(session.config, "workerinput", {}).get("workerid")
    if rows and worker:
        oracle_figures.write_share(rows, oracle_figures.figures_folder(session.config), worker)
    elif rows:
        oracle_figures.write_tables(rows, oracle_figures.figures_folder(session.config))


def pytest_terminal_summary(terminalreporter, exitstatus, config):
    """With -v the table is printed too (a passing suite stays quiet)."""
    rows = config.stash.get(_FIGURES, [])
    if rows and config.option.verbose > 0:
        oracle_figures.print_tables(terminalreporter, rows, oracle_figures.figures_folder(config))
