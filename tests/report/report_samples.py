"""Builders of synthetic SubmissionResults and small PNGs (written through grader.io.images).

Nothing here renders: the "renders" are shaded spheres computed with NumPy.
"""
from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np

from grader.io.images import heatmap, write_image
from grader.model.result import CheckResult, SubmissionResult

HEATMAP_MAX = 0.1  # as grader.grading.artifacts
MISSING_SPECULAR = "The highlight is missing: the specular term is never added."


def sphere(size: int = 64, *, specular: bool = True) -> tuple[np.ndarray, np.ndarray]:
    """A Phong-shaded sphere (H, W, 3) in [0, 1] and its coverage mask."""
    y, x = np.mgrid[0:size, 0:size]
    u = (x + 0.5) / size * 2 - 1
    v = 1 - (y + 0.5) / size * 2
    r2 = u * u + v * v
    cov = r2 < 0.8
    n = np.stack([u, v, np.sqrt(np.clip(1 - r2, 0, 1))], axis=-1)
    light = np.array([0.5, 0.6, 0.62])
    light /= np.linalg.norm(light)
    diff = np.clip(n @ light, 0, 1)
    h = light + np.array([0, 0, 1.0])
    h /= np.linalg.norm(h)
    spec = np.clip(n @ h, 0, 1) ** 40 if specular else np.zeros_like(diff)
    rgb = 0.08 + diff[..., None] * np.array([0.75, 0.22, 0.18]) + (spec * 0.9)[..., None]
    rgb = np.where(cov[..., None], np.clip(rgb, 0, 1), np.array([0.12, 0.13, 0.16]))
    return rgb.astype(np.float32), cov


def write_check_images(folder: Path, name: str, *, size: int = 64, mutant: str | None = None) -> dict[str, str]:
    folder.mkdir(parents=True, exist_ok=True)
    ref, cov = sphere(size)
    stu, _ = sphere(size, specular=False)
    err = np.max(np.abs(ref - stu), axis=-1)
    ring = np.abs(np.hypot(*(np.mgrid[0:size, 0:size] + 0.5 - size / 2)) - size * 0.447) < 1.0
    dont_care = np.where(ring[..., None], np.array([1.0, 0.0, 1.0], np.float32), ref * 0.35)
    images = {
        "reference": write_image(folder / f"{name}-reference.png", ref),
        "student": write_image(folder / f"{name}-student.png", stu),
        "error": write_image(folder / f"{name}-error.png", heatmap(err, HEATMAP_MAX, cov)),
        "dont_care": write_image(folder / f"{name}-dont-care.png", dont_care),
    }
    if mutant:
        images[f"mutant:{mutant}"] = write_image(folder / f"{name}-mutant.png", stu)
    return {k: str(v) for k, v in images.items()}


def check(cid: str, passed: bool, points: float = 2.0, **kw) -> CheckResult:
    metrics = {
        "max_error": 0.004 if passed else 0.71,
        "mean_error": 0.0005 if passed else 0.042,
        "bad_fraction": 0.0 if passed else 0.183,
        "coverage_mismatch": 0.0,
        "compared_pixels": 3120,
        "dont_care_pixels": 88,
        "severity": 0.4 if passed else 91.5,
    }
    if not passed:
        metrics["heatmap_max"] = HEATMAP_MAX
    defaults = dict(
        id=cid,
        title=cid.replace("-", " ").capitalize(),
        passed=passed,
        max_score=points,
        message="Matches the reference." if passed else "The picture differs from the reference.",
        metrics=metrics,
        time_s=0.231,
        scene="sphere",
        term="full",
    )
    defaults.update(kw)
    return CheckResult(**defaults)


def with_first_error(result: SubmissionResult, **changes) -> SubmissionResult:
    """``result`` whose first verdict has ``changes`` (results are immutable: a new one)."""
    first = replace(result.errors[0], **changes)
    return replace(result, errors=(first, *result.errors[1:]))


def result(checks, **kw) -> SubmissionResult:
    defaults = dict(
        lab="phong",
        max_score=sum(c.max_score for c in checks),
        checks=list(checks),
        time_s=1.84,
        renderer="llvmpipe (LLVM 15.0.6, 256 bits) / Mesa 22.3.6",
        grader_version="0.1.0",
        seed=1234,
        files={"phong.vert": "ab" * 32, "phong.frag": "cd" * 32},
        timings={"compile": 0.12, "render": 1.3, "compare": 0.42},
    )
    defaults.update(kw)
    return SubmissionResult(**defaults)
