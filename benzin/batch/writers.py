"""Encoding arrays into files, written atomically: temp file in the same folder, fsync, rename.

A file at its final name is therefore always complete; a crash leaves at most a hidden
``.NAME.*.tmp`` file, which resume deletes. Encoders are deterministic (fixed compression levels, no
time stamps: the zip inside .npz gets a fixed date), so the same arrays give the same bytes.
Encoding runs on the runner's thread pool: Pillow, zlib, hashlib and file I/O release the GIL.
"""

from __future__ import annotations

import hashlib
import io
import os
import tempfile
import zipfile
from pathlib import Path

import numpy as np

from ..errors import ConfigError

TEMP_SUFFIX = ".tmp"
_ZIP_DATE = (1980, 1, 1, 0, 0, 0)  # the zip format's epoch: no wall-clock time in the file


SRGB_OUTPUTS = ("color", "albedo")  # display colours, sRGB-encoded in integer files; other floats are data


def _opaque_rgb(name: str, a: np.ndarray) -> np.ndarray:
    """Colour without its alpha channel when every pixel is opaque (an RGB file, as before alpha existed)."""
    if name == "color" and a.ndim == 3 and a.shape[2] == 4 and np.all(a[..., 3] == np.iinfo(a.dtype).max):
        return a[..., :3]
    return a


def _png8(name: str, a: np.ndarray) -> np.ndarray:
    if a.dtype == np.uint8:
        return _opaque_rgb(name, a)
    from ..color import linear_to_srgb

    a = np.asarray(a, np.float64)
    if name.startswith("normal"):
        v = a * 0.5 + 0.5  # normals mapped to [0, 1]
    else:
        v = linear_to_srgb(a) if name in SRGB_OUTPUTS else a
    return np.round(np.clip(v, 0, 1) * 255).astype(np.uint8)


def _png16(spec, a: np.ndarray) -> np.ndarray:
    if a.dtype == np.uint16:
        return _opaque_rgb(spec.name, a)
    if spec.name in ("depth", "range"):  # metres -> integer units of `scale`; background and overflow -> 0 (BOP)
        units = np.asarray(a, np.float64) / spec.scale
        ok = np.isfinite(units) & (units >= 0) & (units <= 65535)
        return np.where(ok, np.round(np.where(ok, units, 0)), 0).astype(np.uint16)
    if np.issubdtype(a.dtype, np.integer):  # instance / semantic ids
        if a.size and int(a.max()) > 65535:
            raise ConfigError(f"{spec.name} ids up to {int(a.max())} do not fit png16; use npy or npz")
        return a.astype(np.uint16)
    from ..color import linear_to_srgb

    v = np.asarray(a, np.float64)
    v = linear_to_srgb(v) if spec.name in SRGB_OUTPUTS else v
    return np.round(np.clip(v, 0, 1) * 65535).astype(np.uint16)


def _pillow_png(a: np.ndarray, level) -> bytes:
    from PIL import Image

    buf = io.BytesIO()
    img = Image.fromarray(np.ascontiguousarray(a))
    img.save(buf, format="PNG", compress_level=6 if level is None else level)
    return buf.getvalue()


def _npy(a: np.ndarray) -> bytes:
    buf = io.BytesIO()
    np.save(buf, np.ascontiguousarray(a), allow_pickle=False)
    return buf.getvalue()


def _npz(name: str, a: np.ndarray, level) -> bytes:
    """np.savez_compressed's layout (``NAME.npy`` inside a deflated zip) with a fixed date."""
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w", compression=zipfile.ZIP_DEFLATED) as z:
        info = zipfile.ZipInfo(f"{name}.npy", date_time=_ZIP_DATE)
        info.compress_type = zipfile.ZIP_DEFLATED
        z.writestr(info, _npy(a), compresslevel=6 if level is None else level)
    return buf.getvalue()


def encode(spec, array: np.ndarray):
    """The file content for one output: bytes, or a function writing a given path."""
    a = np.asarray(array)
    fmt = spec.format
    if fmt == "png":
        return _pillow_png(_png8(spec.name, a), spec.compression)
    if fmt == "png16":
        a = _png16(spec, a)
        if a.ndim == 2:
            return _pillow_png(a, spec.compression)  # Pillow writes 16-bit greyscale ("I;16")
        from ..render.api.output import write_png16

        return lambda path: write_png16(path, a)
    if fmt == "exr":
        from ..render.api.exr import hdr_half, write_exr

        half = hdr_half(a) if spec.name == "hdr" else None  # half when exact (rgba16float); data floats float32
        return lambda path: write_exr(path, a, half=half)
    if fmt == "npy":
        return _npy(a)
    if fmt == "npz":
        return _npz(spec.name, a, spec.compression)
    raise ConfigError(f"unknown file format {fmt!r}")


def write_atomic(path: Path, payload, fsync: bool = True) -> tuple:
    """Write ``payload`` (bytes, or a function of a path) to ``path`` atomically; (bytes, sha256)."""
    path = Path(path)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=TEMP_SUFFIX)
    try:
        if callable(payload):
            os.close(fd)
            fd = -1
            payload(tmp)
            data = Path(tmp).read_bytes()
            fd = os.open(tmp, os.O_RDONLY) if fsync else -1
        else:
            data = payload
            with os.fdopen(fd, "wb", closefd=False) as f:
                f.write(data)
        if fsync:
            os.fsync(fd)
        if fd >= 0:
            os.close(fd)
            fd = -1
        os.replace(tmp, path)
    except BaseException:
        if fd >= 0:
            os.close(fd)
        Path(tmp).unlink(missing_ok=True)
        raise
    return len(data), hashlib.sha256(data).hexdigest()


def write_json(path: Path, obj, fsync: bool = True, indent: int | None = None) -> tuple:
    """JSON with sorted keys; compact by default (json's C encoder: a model's cameras.json is
    written on the render thread, and pretty-printing goes through the pure-Python encoder)."""
    import json

    return write_atomic(path, (json.dumps(obj, indent=indent, sort_keys=True) + "\n").encode(), fsync)


def clean_temp_files(folder: Path) -> int:
    """Delete the temp files a killed writer left in ``folder`` (not recursive); how many."""
    n = 0
    if Path(folder).is_dir():
        for p in Path(folder).glob(f".*{TEMP_SUFFIX}"):
            p.unlink(missing_ok=True)
            n += 1
    return n
