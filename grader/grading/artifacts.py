"""The pictures of a check (reference, student, error, don't-care, closest mistake,
marked pixels, alpha) as PNG files.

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
MARK_COLOUR = (0.0, 1.0, 1.0)  # cyan: no lighting colour of the labs' scenes is this saturated
MARK_RADIUS = 3  # a hollow square of 7 x 7 pixels around each marked pixel


def mark_pixels(image: np.ndarray, places: list[dict]) -> np.ndarray:
    """``image`` dimmed, with a cyan square around each of ``places`` (x, y) and the pixel itself kept.

    A 128-pixel render is shown about 300 pixels wide: one pixel is two screen
    pixels, too small to find without a ring around it.
    """
    out = image.copy() * 0.6
    h, w = out.shape[:2]
    r = MARK_RADIUS
    for p in places:
        x, y = int(p["x"]), int(p["y"])
        y0, y1, x0, x1 = max(y - r, 0), min(y + r, h - 1), max(x - r, 0), min(x + r, w - 1)
        out[y0, x0:x1 + 1] = MARK_COLOUR
        out[y1, x0:x1 + 1] = MARK_COLOUR
        out[y0:y1 + 1, x0] = MARK_COLOUR
        out[y0:y1 + 1, x1] = MARK_COLOUR
        out[y, x] = image[y, x]
    return out


NOTHING_DRAWN = (0.15, 0.25, 0.45)  # dark blue, no alpha value is shown in colour


def _alpha(image, coverage: np.ndarray) -> np.ndarray:
    """The alpha channel as grey (clamped to 0..1 for display; 1 is white), dark blue where nothing was drawn."""
    a = np.clip(np.nan_to_num(image.colour[..., 3], nan=1.0, posinf=1.0, neginf=0.0), 0.0, 1.0)
    out = np.repeat(a[..., None], 3, axis=-1)
    out[~coverage] = NOTHING_DRAWN
    return out


def _on_black(colour: np.ndarray, coverage: np.ndarray) -> np.ndarray:
    rgb = np.nan_to_num(colour[..., :3], nan=1.0, posinf=1.0, neginf=0.0)
    return np.where(coverage[..., None], rgb, 0.0)


def write_check_images(folder: Path, check: CheckSpec, student, reference, cmp: Comparison,
                       masks: CompareMasks, closest=None, encoded: Optional[dict] = None, *, marked=None,
                       show_alpha: bool = False) -> dict[str, str]:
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
    if marked:
        save("marked", mark_pixels(_on_black(student.colour, student.coverage), marked))
    if show_alpha:
        save_shared("alpha:reference", lambda: _alpha(reference, reference.coverage))
        save("alpha:student", _alpha(student, student.coverage))
    if closest is not None:
        mid, image = closest
        save_shared(f"mutant:{mid}", lambda: _on_black(image, reference.coverage))
    return images.paths


def _dont_care(reference, masks: CompareMasks) -> np.ndarray:
    dc = _on_black(reference.colour, reference.coverage) * 0.35
    dc[masks.dont_care] = (1.0, 0.0, 1.0)
    return dc
