"""Images to files and back, through OpenImageIO.

PNG stores the renders as they are, quantised to 8 bits: they are already display
values (the lighting equation works in display space, as fixed-function
OpenGL does, with no transfer function applied).  EXR
keeps the float32 values exactly (for looking at out-of-range or NaN output).
"""
from __future__ import annotations

import base64
import os
import re
import tempfile
from pathlib import Path

import numpy as np


# zlib's level for PNG files: the pixels are the same at every level, only the file's
# size and the time to write it change.  Measured on 200 pictures of a class's failed
# checks (128 px): level 1 writes in 0.6-0.7 of OIIO's default level 6's time, and the
# files are 1.23x as large (4.4 kB instead of 3.6 kB on average).
PNG_COMPRESSION_LEVEL = 1
# libpng's row filter, fixed to "sub" (each byte less the one to its left): libpng's default
# tries every filter on every row and keeps the best, which was half of the writing.  On 647
# pictures of a class's failed checks, "sub" wrote in 0.35 ms instead of 0.67 and the files
# were the same size (4.43 kB against 4.36 on average); no filter at all wrote in 0.32 ms
# and made them 1.28x as large.
PNG_FILTER_SUB = 16


def _oiio():
    import OpenImageIO as oiio

    return oiio


def write_image(path: str | Path, image: np.ndarray) -> Path:
    """Write (H, W[, C]) float data; the format follows the suffix (.png 8-bit, .exr float)."""
    oiio = _oiio()
    path = Path(path)
    arr = np.asarray(image, dtype=np.float32)
    if arr.ndim == 2:
        arr = arr[..., None]
    suffix = path.suffix.lower()
    if suffix in (".png", ".jpg", ".jpeg"):
        # Clamped to 0..1 with NaN as 0: fmax and fmin pass over a NaN to the other operand,
        # which does in two passes what nan_to_num and clip did in three and a copy.
        data = (np.fmin(np.fmax(arr, 0.0), 1.0) * 255.0 + 0.5).astype(np.uint8)
        fmt = oiio.UINT8
    else:
        data, fmt = np.ascontiguousarray(arr), oiio.FLOAT
    h, w, c = data.shape
    spec = oiio.ImageSpec(w, h, c, fmt)
    if suffix == ".png":
        spec.attribute("png:compressionLevel", PNG_COMPRESSION_LEVEL)
        spec.attribute("png:filter", PNG_FILTER_SUB)
    out = oiio.ImageOutput.create(str(path))
    if out is None:
        raise OSError(f"OpenImageIO cannot write {path}: {oiio.geterror()}")
    path.parent.mkdir(parents=True, exist_ok=True)
    if not out.open(str(path), spec):
        raise OSError(f"OpenImageIO cannot open {path}: {out.geterror()}")
    out.write_image(np.ascontiguousarray(data))
    out.close()
    return path


def read_image(path: str | Path) -> np.ndarray:
    """(H, W, C) float32 in [0, 1] for 8-bit files, as stored for float files."""
    oiio = _oiio()
    buf = oiio.ImageBuf(str(path))
    if buf.has_error:
        raise OSError(f"OpenImageIO cannot read {path}: {buf.geterror()}")
    return np.asarray(buf.get_pixels(oiio.FLOAT), dtype=np.float32)


def heatmap(error: np.ndarray, vmax: float, mask: np.ndarray | None = None, map_name: str = "inferno") -> np.ndarray:
    """An (H, W, 3) colour-mapped picture of a per-pixel error, 0..vmax, OpenImageIO's colour map.

    Pixels outside ``mask`` are grey so that "not compared" is not confused with "no error".
    """
    oiio = _oiio()
    e = np.nan_to_num(np.asarray(error, dtype=np.float32), nan=vmax, posinf=vmax)
    scaled = np.clip(e / max(vmax, 1e-12), 0.0, 1.0)
    if mask is None:
        return _colour_map(oiio, scaled, map_name).reshape(e.shape + (3,))
    # The colour map is applied pixel by pixel: only the compared pixels need it (about a
    # third of a render), given to OIIO as one row.
    mask = np.asarray(mask, dtype=bool)
    rgb = np.full(e.shape + (3,), 0.25, dtype=np.float32)
    if mask.any():
        rgb[mask] = _colour_map(oiio, scaled[mask], map_name)
    return rgb


def _colour_map(oiio, values: np.ndarray, map_name: str) -> np.ndarray:
    """(H, W) or (n,) values in 0..1 -> (H * W or n, 3) float32 colours of OIIO's colour map
    ``map_name`` (n values are given to OIIO as one row)."""
    values = np.ascontiguousarray(values, dtype=np.float32)
    buf = oiio.ImageBuf(values.reshape(values.shape if values.ndim == 2 else (1, -1))[..., None])
    mapped = oiio.ImageBufAlgo.color_map(buf, 0, map_name)
    return np.asarray(mapped.get_pixels(oiio.FLOAT), dtype=np.float32).reshape(-1, 3)


def png_bytes(image: np.ndarray) -> bytes:
    """Encode an image as PNG in memory (through a temporary file: OIIO writes files)."""
    fd, name = tempfile.mkstemp(suffix=".png")
    os.close(fd)
    try:
        write_image(name, image)
        return Path(name).read_bytes()
    finally:
        os.unlink(name)


def png_data_uri(image: np.ndarray | None = None, path: str | Path | None = None) -> str:
    data = Path(path).read_bytes() if path is not None else png_bytes(image)
    return "data:image/png;base64," + base64.b64encode(data).decode("ascii")


class CheckImages:
    """The pictures of one check, as files ``<folder>/<check id>.<name>.png``.

    The one image writer of every kind of lab: the same names on disk, made safe
    the same way, and ``paths`` (picture name -> file) for CheckResult.images.
    """

    def __init__(self, folder: str | Path, check_id: str):
        self.folder = Path(folder)
        self.folder.mkdir(parents=True, exist_ok=True)
        self.stem = _safe_name(check_id)
        self.paths: dict[str, str] = {}

    def path(self, name: str) -> Path:
        """Where picture ``name`` goes (a caller that draws it itself, with matplotlib, then calls ``added``)."""
        return self.folder / f"{self.stem}.{_safe_name(name)}.png"

    def save(self, name: str, image: np.ndarray) -> Path:
        return self.added(name, write_image(self.path(name), image))

    def save_bytes(self, name: str, data: bytes) -> Path:
        """A picture already encoded (the same one for every student of a warm worker)."""
        path = self.path(name)
        path.write_bytes(data)
        return self.added(name, path)

    def added(self, name: str, path: Path) -> Path:
        self.paths[name] = str(path)
        return path


def _safe_name(name: str) -> str:
    """A file-name part from a check id or picture name: letters, digits, ``_ . -`` only."""
    return re.sub(r"[^A-Za-z0-9_.-]+", "_", name)
