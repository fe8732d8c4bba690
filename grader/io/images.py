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
        arr = np.nan_to_num(arr, nan=0.0, posinf=1.0, neginf=0.0)
        data = (np.clip(arr, 0.0, 1.0) * 255.0 + 0.5).astype(np.uint8)
        fmt = oiio.UINT8
    else:
        data, fmt = np.ascontiguousarray(arr), oiio.FLOAT
    h, w, c = data.shape
    spec = oiio.ImageSpec(w, h, c, fmt)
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
    scaled = np.clip(e / max(vmax, 1e-12), 0.0, 1.0)[..., None]
    buf = oiio.ImageBuf(np.ascontiguousarray(scaled))
    mapped = oiio.ImageBufAlgo.color_map(buf, 0, map_name)
    rgb = np.asarray(mapped.get_pixels(oiio.FLOAT), dtype=np.float32).reshape(e.shape + (3,))
    if mask is not None:
        rgb = np.where(mask[..., None], rgb, np.float32(0.25))
    return rgb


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
