"""Session caches of reference renders shared by the oracle and extreme-scene tests.

Subclasses say how a scene is loaded (``scene``); this class keeps one renderer,
reference render and geometry probe per scene, and one program per reference,
on the suite's single GL context.
"""
from __future__ import annotations

from pathlib import Path
from typing import Any


class ReferenceRenders:
    def __init__(self, ctx):
        self.ctx = ctx
        self._renderers: dict[Any, Any] = {}
        self._programs: dict[str, Any] = {}
        self._references: dict[tuple, Any] = {}
        self._probes: dict[Any, Any] = {}

    def scene(self, path: Path):  # pragma: no cover - subclasses load scenes their way
        raise NotImplementedError

    def renderer(self, path: Path):
        from grader.gl.render import SceneRenderer

        if path not in self._renderers:
            self._renderers[path] = SceneRenderer(self.ctx, self.scene(path))
        return self._renderers[path]

    def program(self, name: str):
        from grader.gl.program import build_program
        from grader.io.shaders import reference_sources

        if name not in self._programs:
            self._programs[name] = build_program(self.ctx, *reference_sources(name), program=name)
        return self._programs[name]

    def reference(self, path: Path, name: str):
        """The reference program ``name`` (phong, gouraud, flat) rendered for the scene."""
        key = (path, name)
        if key not in self._references:
            self._references[key] = self.renderer(path).render(self.program(name))
        return self._references[key]

    def probe(self, path: Path):
        if path not in self._probes:
            self._probes[path] = self.renderer(path).probe()
        return self._probes[path]

    def release(self) -> None:
        for r in self._renderers.values():
            r.release()
        for p in self._programs.values():
            p.release()
