"""An equirect environment in bounded memory: streamed, downsampled early, SH projected on the way.

An 8k x 4k HDRI decoded whole is 400 MB of float32, and the SH projection used to build (H, W, 9)
float64 arrays on top (7 GB peak; 16k x 8k did not fit in 3 GB). Here the source is read in strips
of rows (a Radiance file through ``mmap``, scanline by scanline; an array or an imageio image row
block by row block), and each strip is

1. sanitised (NaN/Inf -> 0, negatives -> 0, integers decoded from sRGB), counted for one warning;
2. projected onto the 9 SH coefficients in float64 with exact per-texel solid angles, at full
   resolution (so the diffuse term is exactly what the whole image gives);
3. box-filtered into the kept image, at most ``max_width`` wide (the GPU samples the equirect only
   to fill the cube, whose texels at 256^2 per face cover ~4 source texels of a 1k equirect).

Peak memory is the kept image plus a strip, whatever the source size (docs/reliability.md).
"""

from __future__ import annotations

import mmap
import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ...color import srgb_to_linear
from ...errors import AssetError
from ...scene.files import check_input_file
from .hdr import parse_rgbe_header, rgbe_scanlines, rgbe_to_float
from .sh import SH_BANDS, SH_COSINE_KERNEL, project_sh_rows

EQUIRECT_MAX_WIDTH = 4096  # kept equirect width; 2:1 sources wider than this are box-filtered down
STRIP_BYTES = 4 << 20  # float32 bytes of one strip of source rows (the SH step needs ~3x that)


@dataclass
class Equirect:
    """A prepared environment: the kept (h, w, 3) float32 image and the SH of the full source."""

    image: np.ndarray  # (h, w, 3) float32 linear radiance, at most max_width wide
    sh: np.ndarray  # (9, 3) float64 coefficients of E(n)/pi (see env_sh.irradiance_sh)
    source_shape: tuple  # (H, W, 3) of the source


def load_equirect(source, name: str | None = None, max_width: int | None = None) -> np.ndarray:
    """A 2:1 equirect environment as (H, W, 3) float32 linear radiance.

    ``source``: a path to a Radiance .hdr (decoded here), an .exr or other image imageio can read,
    or an in-memory array (H, W), (H, W, 3) or (H, W, 4) (alpha dropped). NaN/Inf become 0 and
    negatives 0, each with a warning; a non-2:1 image loads with a warning; an empty one is refused.
    ``max_width`` box-filters wider sources down (``prepare_equirect``, which the renderer uses, also
    projects the SH while streaming).
    """
    return prepare_equirect(source, max_width, name).image


def prepare_equirect(source, max_width: int | None = EQUIRECT_MAX_WIDTH, name: str | None = None) -> Equirect:
    """``source``: a path (.hdr streamed; other images through imageio) or an array (H, W[, 3|4])."""
    if isinstance(source, np.ndarray) or (not isinstance(source, (str, Path)) and hasattr(source, "__array__")):
        return _from_array(np.asarray(source), name or "<array>", max_width)
    path = Path(source)
    label = str(path)
    check_input_file(path)
    with open(path, "rb") as fh:
        head = fh.read(2)
        if head == b"#?" or path.suffix.lower() in (".hdr", ".pic", ".rgbe"):
            if path.stat().st_size == 0:
                raise AssetError(label, "byte 0", "not a Radiance .hdr (empty file)")
            # not closed explicitly: numpy views of it may live on in an exception's traceback;
            # it is unmapped when the last reference goes
            data = mmap.mmap(fh.fileno(), 0, access=mmap.ACCESS_READ)
            if hasattr(mmap, "MADV_SEQUENTIAL"):
                data.madvise(mmap.MADV_SEQUENTIAL)
            return _from_rgbe(data, label, max_width)
    from .hdr import imageio_read

    return _from_array(imageio_read(path, label), label, max_width)


def _from_rgbe(data, label, max_width) -> Equirect:
    h, w, pos, flip_y, flip_x = parse_rgbe_header(data, label)
    acc = _Accumulator(h, w, 3, label, max_width)
    rows_per_strip = max(1, min(h, STRIP_BYTES // (w * 12)))
    dropped = 0
    for file_row, block, end in rgbe_scanlines(data, pos, w, h, label, rows_per_strip):
        if isinstance(data, mmap.mmap) and hasattr(mmap, "MADV_DONTNEED"):
            # the file's pages already decoded leave the resident set (a 16k HDRI is 0.5 GB of them)
            upto = end - end % mmap.PAGESIZE
            if upto > dropped:
                data.madvise(mmap.MADV_DONTNEED, dropped, upto - dropped)
                dropped = upto
        rows = rgbe_to_float(block)
        if flip_x:
            rows = rows[:, ::-1]
        y = np.arange(file_row, file_row + len(rows))
        if flip_y:  # +Y: the file's first row is the image's bottom row
            y, rows = h - 1 - y[::-1], rows[::-1]
        acc.add(int(y[0]), rows)
    return acc.finish()


def _from_array(img: np.ndarray, label, max_width) -> Equirect:
    if img.dtype == object or not (np.issubdtype(img.dtype, np.floating) or np.issubdtype(img.dtype, np.integer)):
        raise AssetError(label, None, f"not an image: dtype {img.dtype}")
    if img.ndim == 2:
        img = img[:, :, None]
    if img.ndim != 3 or img.shape[2] not in (1, 3, 4):
        raise AssetError(label, None, f"an environment must be (H, W), (H, W, 3) or (H, W, 4), got shape {img.shape}")
    h, w = img.shape[:2]
    acc = _Accumulator(h, w, img.shape[2], label, max_width)
    srgb = np.issubdtype(img.dtype, np.integer)
    if srgb:
        warnings.warn(f"{label}: integer image used as an environment; decoded from sRGB, no HDR range", stacklevel=3)
    step = max(1, min(h, STRIP_BYTES // (max(w, 1) * 12)))
    for y0 in range(0, h, step):
        rows = img[y0:y0 + step]
        if rows.shape[2] == 1:
            rows = np.repeat(rows, 3, axis=2)
        rows = rows[:, :, :3]
        if srgb:  # 8/16-bit images are display-referred sRGB: decode to linear
            rows = srgb_to_linear(rows / float(np.iinfo(img.dtype).max)).astype(np.float32)
        acc.add(y0, np.array(rows, dtype=np.float32))  # a copy: the caller's array is never touched
    return acc.finish()


class _Accumulator:
    """Rows in (any order, each once) -> the box-filtered image and the full-resolution SH."""

    def __init__(self, h, w, channels, label, max_width):
        if h == 0 or w == 0:
            raise AssetError(label, None, f"empty image of size {w}x{h}")
        if w != 2 * h:
            warnings.warn(f"{label}: equirect is {w}x{h}, not 2:1; it is stretched over the sphere", stacklevel=4)
        self.h, self.w, self.label = h, w, label
        # integer factor so that the kept width is at most max_width; the last block may be short
        self.k = 1 if max_width is None or w <= max_width else -(-w // max_width)
        self.sum = np.zeros((-(-h // self.k), -(-w // self.k), 3), np.float32)
        self.cols = np.arange(0, w, self.k)
        self.sh = np.zeros((9, 3))
        self.bad = self.neg = 0

    def add(self, y0: int, rows: np.ndarray):
        """``rows``: (n, W, 3) float32 image rows y0..y0+n-1 (sanitised here, in place)."""
        bad = ~np.isfinite(rows)
        if bad.any():
            self.bad += int(bad.sum())
            rows[bad] = 0.0
        neg = rows < 0
        if neg.any():
            self.neg += int(neg.sum())
            rows[neg] = 0.0
        self.sh += project_sh_rows(rows, y0, self.h)  # full resolution, float64
        if self.k == 1:
            self.sum[y0:y0 + len(rows)] = rows
            return
        col_sums = np.add.reduceat(rows, self.cols, axis=1)  # (n, ow, 3) sums of k columns
        np.add.at(self.sum, np.arange(y0, y0 + len(rows)) // self.k, col_sums)

    def finish(self) -> Equirect:
        if self.bad:
            warnings.warn(f"{self.label}: {self.bad} NaN/Inf values replaced by 0", stacklevel=4)
        if self.neg:
            warnings.warn(f"{self.label}: {self.neg} negative values clamped to 0", stacklevel=4)
        img = self.sum
        if self.k > 1:  # sums -> means (edge blocks may hold fewer texels)
            rows = np.diff(np.r_[np.arange(0, self.h, self.k), self.h]).astype(np.float32)
            cols = np.diff(np.r_[self.cols, self.w]).astype(np.float32)
            img /= rows[:, None, None] * cols[None, :, None]
        sh = self.sh * (SH_COSINE_KERNEL[SH_BANDS] / np.pi)[:, None]
        return Equirect(image=img, sh=sh, source_shape=(self.h, self.w, 3))
