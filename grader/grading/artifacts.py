"""The pictures of a check (reference, student, error, don't-care, closest mistake) as PNG files.

Written by the grading process so that reporters only read files and never
render.  The error heatmap's scale is fixed (HEATMAP_MAX) so that pictures of
different checks and students can be compared by eye.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from ..compare.masks import CompareMasks
from ..compare.metrics import Comparison
from ..io.images import CheckImages, heatmap
from ..model.lab import CheckSpec

HEATMAP_MAX = 0.1  # error 0.1 (about 25/255) and above is the brightest colour


def _on_black(colour: np.ndarray, coverage: np.ndarray) -> np.ndarray:
    rgb = np.nan_to_num(colour[..., :3], nan=1.0, posinf=1.0, neginf=0.0)
    return np.where(coverage[..., None], rgb, 0.0)


def write_check_images(folder: Path, check: CheckSpec, student, reference, cmp: Comparison,
                       masks: CompareMasks, closest=None) -> dict[str, str]:
    images = CheckImages(folder, check.id)
    save = images.save

    save("reference", _on_black(reference.colour, reference.coverage))
    save("student", _on_black(student.colour, student.coverage))
    if cmp.error is not None:
        shown = masks.coverage & student.coverage & ~masks.dont_care
        save("error", heatmap(cmp.error, HEATMAP_MAX, mask=shown))
    elif cmp.coverage_diff is not None:
        save("error", np.repeat(cmp.coverage_diff[..., None].astype(np.float32), 3, axis=-1))
    if masks.dont_care.any():
        dc = _on_black(reference.colour, reference.coverage) * 0.35
        dc[masks.dont_care] = (1.0, 0.0, 1.0)
        save("dont_care", dc)
    if closest is not None:
        mid, image = closest
        save(f"mutant:{mid}", _on_black(image, reference.coverage))
    return images.paths
