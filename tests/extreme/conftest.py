"""Fixtures for the extreme-scene tests (docs/extreme.md).

``extreme`` caches, per scene file of scenes/extreme/, the loaded scene (its
SceneWarnings recorded, not raised), its renderer, the reference renders, the
geometry probe and the float64 per-pixel and per-vertex oracle, each made
once per session on the suite's one GL context (tests/conftest.py).
"""
from __future__ import annotations

import warnings
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from render_cache import ReferenceRenders

from grader.compare.masks import CONE_EPS, TERMINATOR_EPS, degenerate_triangles
from grader.compare.oracle import as_uploaded, shade
from grader.compare.probe_oracle import ProbeShading, corner_dont_care, degenerate_by_object, shade_probe
from grader.io.scenes import list_scenes, load_scene
from grader.model import matrices

EXTREME = list_scenes("extreme")


@dataclass
class VertexOracle:
    colours: list[np.ndarray]  # per object, (3n, 4) float64 (NaN where undefined)
    corner_dont_care: list[np.ndarray]  # per object, (3n,) bool
    corner_reasons: list[dict[str, np.ndarray]]


class ExtremeCache(ReferenceRenders):
    def __init__(self, ctx):
        super().__init__(ctx)
        self._scenes: dict[Path, Any] = {}
        self._warnings: dict[Path, list[str]] = {}
        self._pixel: dict[Path, ProbeShading] = {}
        self._vertex: dict[Path, VertexOracle] = {}

    as_uploaded = staticmethod(as_uploaded)

    def scene(self, path: Path):
        if path not in self._scenes:
            with warnings.catch_warnings(record=True) as caught:
                warnings.simplefilter("always")
                self._scenes[path] = load_scene(path)
            self._warnings[path] = [str(w.message) for w in caught]
        return self._scenes[path]

    def warnings(self, path: Path) -> list[str]:
        self.scene(path)
        return self._warnings[path]

    def pixel_oracle(self, path: Path) -> ProbeShading:
        """The equation at every covered pixel, from what phong.frag receives (the probe)."""
        if path not in self._pixel:
            self._pixel[path] = shade_probe(self.probe(path), as_uploaded(self.scene(path)), self.degenerate(path))
        return self._pixel[path]

    def degenerate(self, path: Path) -> list[np.ndarray]:
        """Per object, which triangles are (indistinguishable from) zero-area in eye space."""
        r = self.renderer(path)
        return degenerate_by_object(r.meshes, r.view_model)

    def vertex_oracle(self, path: Path) -> VertexOracle:
        """The equation at every triangle corner: P = VM @ position, N = Nmatrix @ normal (float64)."""
        if path not in self._vertex:
            scene = as_uploaded(self.scene(path))
            view = matrices.view_matrix(scene.camera)
            colours, dont_care, reasons = [], [], []
            for obj, soup in zip(scene.objects, self.renderer(path).meshes):
                vm = view @ matrices.model_matrix(obj.transform)
                P = soup.positions.astype(np.float64) @ vm[:3, :3].T + vm[:3, 3]
                N = soup.normals.astype(np.float64) @ matrices.normal_matrix(vm).T
                s = shade(P, N, scene.lighting, obj.material)
                why = {"terminator": s.terminator < TERMINATOR_EPS, "cone-edge": s.cone_edge < CONE_EPS,
                       "undefined": s.undefined,
                       "degenerate": np.repeat(degenerate_triangles(P), 3)}
                colours.append(s.colour)
                dont_care.append(np.any(list(why.values()), axis=0))
                reasons.append(why)
            self._vertex[path] = VertexOracle(colours, dont_care, reasons)
        return self._vertex[path]

    def triangle_dont_care(self, path: Path, flat: bool) -> tuple[np.ndarray, dict[str, int]]:
        """Pixels of triangles whose corners that matter (all three; flat: the last) are don't-care."""
        return corner_dont_care(self.probe(path), self.vertex_oracle(path).corner_reasons, flat)


@pytest.fixture(scope="session")
def extreme(ctx):
    cache = ExtremeCache(ctx)
    yield cache
    cache.release()


def pytest_generate_tests(metafunc):
    if "extreme_path" in metafunc.fixturenames:
        metafunc.parametrize("extreme_path", EXTREME, ids=[p.stem for p in EXTREME])
