"""Isolating one term of the lighting equation by zeroing the others' material colours.

The student's shader is rendered with the same uniforms as the reference,
so a term can be graded on its own: the ambient-only render, for instance,
has the material's diffuse, specular and emission colours set to zero.  The
diffuse alpha is kept, since it is the output alpha.
"""
from __future__ import annotations

from dataclasses import replace

from .lab import TERMS
from .scene import Material, Scene

_KEEP = {
    "ambient": ("ambient",),
    "diffuse": ("diffuse",),
    "specular": ("specular",),
    "emission": ("emission",),
}


def _black(c):
    return (0.0, 0.0, 0.0, c[3])


def isolate_material(material: Material, term: str) -> Material:
    if term not in TERMS:
        raise ValueError(f"unknown term {term!r}; expected one of {', '.join(TERMS)}")
    if term == "full":
        return material
    keep = _KEEP[term]
    changes = {
        name: _black(getattr(material, name))
        for name in ("ambient", "diffuse", "specular", "emission")
        if name not in keep
    }
    return replace(material, **changes)


def isolate_term(scene: Scene, term: str) -> Scene:
    """The scene with every object's material reduced to ``term``."""
    if term == "full":
        return scene
    objects = tuple(replace(o, material=isolate_material(o.material, term)) for o in scene.objects)
    return replace(scene, objects=objects)
