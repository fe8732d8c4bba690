"""The pictures of a check (reference, student, error, don't-care, closest mistake) as PNG files.

Written by the grading process so that reporters only read files and never
render.  The error heatmap's scale is fixed (HEATMAP_MAX) so that pictures of
different checks and students can be compared by eye.

The reference, don't-care and closest-mistake pictures of a check are the same
for every student, so a worker encodes each once: ``encoded`` (a dict kept by
the caller per warm scene state) maps what a picture shows to its PNG bytes,
later students get those bytes copied.  Only the student's own pictures (its
render and its error) are encoded per submission.
"""
from __future__ import annotations

from pathlib import Path
from typing import Callable, Optional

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
                       masks: CompareMasks, closest=None, encoded: Optional[dict] = None) -> dict[str, str]:
    images = CheckImages(folder, check.id)
    save = images.save

    def save_shared(name: str, make: Callable[[], np.ndarray]) -> None:
        """A picture that depends on the check's scene and reference only, not on the student."""
        # The reference render and masks are the warm state's own objects, held by it as
        # long as ``encoded`` is, so their identities name what the picture shows.
        key = (id(reference), id(masks), name)
        if encoded is None or key not in encoded:
            path = save(name, make())
            if encoded is not None:
                encoded[key] = Path(path).read_bytes()
        else:
            images.save_bytes(name, encoded[key])

    save_shared("reference", lambda: _on_black(reference.colour, reference.coverage))
    save("student", _on_black(student.colour, student.coverage))
    if cmp.error is not None:
        shown = masks.coverage & student.coverage & ~masks.dont_care
        save("error", heatmap(cmp.error, HEATMAP_MAX, mask=shown))
    elif cmp.coverage_diff is not None:
        save("error", np.repeat(cmp.coverage_diff[..., None].astype(np.float32), 3, axis=-1))
    if masks.dont_care.any():
        save_shared("dont_care", lambda: _dont_care(reference, masks))
    if closest is not None:
        mid, image = closest
        save_shared(f"mutant:{mid}", lambda: _on_black(image, reference.coverage))
    return images.paths


def _dont_care(reference, masks: CompareMasks) -> np.ndarray:
    dc = _on_black(reference.colour, reference.coverage) * 0.35
    dc[masks.dont_care] = (1.0, 0.0, 1.0)
    return dc
