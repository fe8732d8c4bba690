"""Pictures of a colour check for the report: the function's output ramps, the error, chromaticity.

Written through the one image writer every lab uses (grader.io.images.CheckImages).
"""
from __future__ import annotations

import importlib.util
from pathlib import Path

import numpy as np

from ..io.images import CheckImages, heatmap
from ..model.lab import ColourCheck, Tolerance
from . import expected as exp_mod
from . import grid as grid_mod
from .compare import pair_errors
from .evaluate import FunctionEvaluator

# The error heat map saturates at this many times the per-point tolerance.
HEATMAP_SCALE = 10.0

_NONFINITE_COLOUR = np.array([1.0, 0.0, 1.0], dtype=np.float32)  # magenta marks NaN/Inf


def picture_inputs(function: str) -> np.ndarray:
    """(H, W, 3) float32 inputs of the report's pictures of ``function``."""
    domain = grid_mod.FUNCTION_DOMAIN[function]
    if domain == "hls":
        return grid_mod.picture_hls()
    if domain == "channel":
        return grid_mod.picture_channel()
    pic = grid_mod.picture_rgb()
    if domain == "xyz":
        pic = exp_mod.value("linear_rgb_to_xyz", pic).reshape(pic.shape).astype(np.float32)
    return pic


def display(function: str, values: np.ndarray) -> np.ndarray:
    """(H, W, C) outputs -> a displayable (H', W, 3) picture.

    Scalars are grey; HLS and xyY are their channels as grey bands, top to
    bottom (the hue divided by 360); CMYK is CMY as a colour above K as grey;
    the other functions' outputs are shown as colours.  NaN/Inf are magenta.
    """
    v = np.asarray(values, dtype=np.float32)
    h, w, c = v.shape
    bad = ~np.all(np.isfinite(v), axis=-1)
    v = np.nan_to_num(v, nan=0.0, posinf=0.0, neginf=0.0)
    if function == "rgb_to_hls":
        v = v * np.array([1 / 360.0, 1.0, 1.0], dtype=np.float32)
    if c == 1:
        bands = [np.repeat(v, 3, axis=-1)]
    elif function in ("rgb_to_hls", "xyz_to_xyY"):
        bands = [np.repeat(v[..., i : i + 1], 3, axis=-1) for i in range(c)]
    elif c == 4:
        bands = [v[..., :3], np.repeat(v[..., 3:4], 3, axis=-1)]
    else:
        bands = [v]
    bands = [np.where(bad[..., None], _NONFINITE_COLOUR, np.clip(b, 0.0, 1.0)) for b in bands]
    sep = np.full((2, w, 3), 0.5, dtype=np.float32)
    out = [bands[0]]
    for b in bands[1:]:
        out += [sep, b]
    return np.concatenate(out, axis=0)


def _upscale(img: np.ndarray, k: int = 2) -> np.ndarray:
    return np.repeat(np.repeat(img, k, axis=0), k, axis=1)


def chromaticity_image(path: Path, student_xy: np.ndarray, reference_xy: np.ndarray, title: str) -> Path:
    """The CIE 1931 xy diagram: spectral locus, sRGB gamut, D65, and the two point sets."""
    import matplotlib

    matplotlib.use("Agg", force=False)
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fixed = exp_mod.diagram_points()  # shipped: no colour-science at run time
    locus = np.vstack([fixed["locus"], fixed["locus"][:1]])
    gamut = np.vstack([fixed["primaries"], fixed["primaries"][:1]])
    white = fixed["white"]

    fig = Figure(figsize=(5, 5), dpi=100)
    FigureCanvasAgg(fig)
    ax = fig.add_subplot(1, 1, 1)
    ax.plot(locus[:, 0], locus[:, 1], color="0.3", lw=1.2, label="spectral locus")
    ax.plot(gamut[:, 0], gamut[:, 1], color="tab:blue", lw=1.0, label="sRGB gamut")
    ref = reference_xy[np.all(np.isfinite(reference_xy), axis=1)]
    ax.scatter(ref[:, 0], ref[:, 1], s=22, facecolors="none", edgecolors="k", linewidths=0.6, label="reference")
    ok = np.all(np.isfinite(student_xy), axis=1)
    stu = student_xy[ok]
    label = "yours" if ok.all() else f"yours ({int((~ok).sum())} NaN/Inf left out)"
    ax.scatter(stu[:, 0], stu[:, 1], s=9, marker="x", color="tab:red", linewidths=0.7, label=label)
    ax.plot([white[0]], [white[1]], marker="+", color="tab:green", ms=12, mew=1.5, ls="none", label="D65")
    lo = np.minimum(-0.02, np.nanmin(stu, axis=0, initial=0.0) - 0.02) if stu.size else np.array([-0.02, -0.02])
    hi = np.maximum(0.9, np.nanmax(stu, axis=0, initial=0.0) + 0.02) if stu.size else np.array([0.9, 0.9])
    lo, hi = np.maximum(lo, -1.0), np.minimum(hi, 2.0)
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[1], hi[1])
    ax.set_xlabel("x")
    ax.set_ylabel("y")
    ax.set_title(title, fontsize=10)
    ax.set_aspect("equal", adjustable="box")
    ax.grid(True, lw=0.3, alpha=0.5)
    ax.legend(loc="upper right", fontsize=7)
    fig.tight_layout()
    fig.savefig(str(path), dpi=100)
    return path


def write_check_images(evaluator: FunctionEvaluator, program, check: ColourCheck, tol: Tolerance,
                       folder: Path) -> dict[str, str]:
    """PNGs of one check: ramp:student, ramp:reference, error, and chromaticity for the XYZ checks."""
    function = check.function
    pic = picture_inputs(function)
    h, w, _ = pic.shape
    flat = pic.reshape(-1, 3)
    student = evaluator.run(program, function, flat)
    reference = exp_mod.expected(function, flat)
    graded = exp_mod.graded(function, flat)
    err = pair_errors(function, student, reference, graded).reshape(h, w)
    mask = graded.any(axis=1).reshape(h, w)
    c = student.shape[1]
    images = CheckImages(folder, check.id)
    images.save("ramp:reference", _upscale(display(function, reference.reshape(h, w, c))))
    images.save("ramp:student", _upscale(display(function, student.reshape(h, w, c))))
    images.save("error", _upscale(heatmap(err, HEATMAP_SCALE * tol.pixel, mask)))
    if function in ("linear_rgb_to_xyz", "xyz_to_xyY"):
        cube = grid_mod.cube_points()
        if function == "linear_rgb_to_xyz":
            s_xyz = evaluator.run(program, function, cube).astype(np.float64)
            with np.errstate(invalid="ignore", divide="ignore"):
                s_xy = s_xyz[:, :2] / s_xyz.sum(axis=1, keepdims=True)
            r_xy = exp_mod.value("xyz_to_xyY", exp_mod.value("linear_rgb_to_xyz", cube))[:, :2]
            title = "linear_rgb_to_xyz: xy of the RGB cube"
        else:
            xyz = exp_mod.value("linear_rgb_to_xyz", cube).astype(np.float32)
            s_xy = evaluator.run(program, function, xyz)[:, :2].astype(np.float64)
            r_xy = exp_mod.value("xyz_to_xyY", xyz)[:, :2]
            title = "xyz_to_xyY: xy of the RGB cube"
        if importlib.util.find_spec("matplotlib") is not None:
            # The diagram is matplotlib's, which a student's plain install leaves out (the teacher
            # extra): the report then shows the ramps and the error picture without it.
            images.added("chromaticity", chromaticity_image(images.path("chromaticity"), s_xy, r_xy, title))
    return images.paths
