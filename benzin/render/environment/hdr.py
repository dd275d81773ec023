"""Loading equirectangular environment maps into linear float32 radiance.

imageio 2.38 in benzin's venv has no Radiance (.hdr) reader without downloading freeimage, so .hdr is
decoded here: the RGBE format of Greg Ward's Radiance ("Real Pixels", Graphics Gems II, 1991; the
Radiance file format notes). Scanlines are either "new-style" run-length encoded (a 4-byte marker
2, 2, W>>8, W&255, then each of R, G, B, E as runs: a count byte > 128 repeats the next byte
count-128 times, a count <= 128 is followed by that many literal bytes) or flat 4-byte pixels.
Every failure is an AssetError naming the file. Files are streamed: the header and
scanlines are read from an ``mmap``, a block of rows at a time (prepare.py).
"""

from __future__ import annotations

import re
import warnings
from pathlib import Path

import numpy as np

from ...errors import AssetError

_RES = re.compile(rb"^([+-])([XY]) +(\d+) +([+-])([XY]) +(\d+)$")
MAX_PIXELS = 1 << 28  # 16k x 16k: streamed, so this bounds time, not memory


EXR_MAGIC = b"\x76\x2f\x31\x01"


def exr_read(path: Path, label: str) -> np.ndarray:
    """An EXR's RGB(A) (or single) channel as float32, through the OpenEXR package (the ``exr`` extra)."""
    try:
        import OpenEXR
    except ImportError:
        raise AssetError(label, None, "EXR environments need the OpenEXR package: pip install 'benzin[exr]' "
                                      "(or convert to Radiance .hdr)") from None
    try:
        with OpenEXR.File(str(path)) as f:
            channels = f.channels()
            key = next((k for k in ("RGBA", "RGB") if k in channels), None)
            if key is None and len(channels) == 1:
                key = next(iter(channels))
            if key is None:
                raise ValueError(f"channels {sorted(channels)}: expected RGB(A) or a single channel")
            return np.asarray(channels[key].pixels, np.float32)
    except Exception as exc:  # the library raises RuntimeError/ValueError for broken files
        raise AssetError(label, None, f"not a readable EXR: {str(exc)[:200]}") from None


def imageio_read(path: Path, label: str) -> np.ndarray:
    """A non-Radiance environment image: EXR through OpenEXR, the rest as imageio decodes it (integers
    are sRGB-decoded later)."""
    if path.suffix.lower() == ".exr" or _starts_with(path, EXR_MAGIC):
        return exr_read(path, label)
    try:
        import imageio.v3 as iio

        with warnings.catch_warnings():  # imageio's plugin probing warns about its own deprecations
            warnings.simplefilter("ignore")
            img = iio.imread(path)
    except Exception as exc:  # imageio raises OSError/ValueError/plugin errors; all mean "can't read"
        raise AssetError(label, None, f"not an image benzin can read: {str(exc)[:200]}") from None
    return np.asarray(img)


def _starts_with(path: Path, magic: bytes) -> bool:
    try:
        with open(path, "rb") as f:
            return f.read(len(magic)) == magic
    except OSError:
        return False


def parse_rgbe_header(data, label: str = "<hdr>") -> tuple:
    """-> (height, width, byte offset of the first scanline, bottom-up?, right-to-left?).

    EXPOSURE / COLORCORR header lines are ignored, as most real-time loaders do: the pixel values
    are taken as the radiance. XYZE files are refused (no colour conversion here).
    """
    pos = 0
    lines = []
    while True:  # header: text lines up to an empty line
        end = data.find(b"\n", pos, pos + 4096)
        if end < 0:
            raise AssetError(label, f"byte {pos}", "truncated header (no resolution line)")
        line = data[pos:end].rstrip(b"\r")
        pos = end + 1
        if not line:
            break
        lines.append(line)
        if len(lines) > 1000:
            raise AssetError(label, f"byte {pos}", "header too long: not a Radiance file")
    if not lines or not lines[0].startswith(b"#?"):
        raise AssetError(label, "byte 0", "not a Radiance .hdr (no '#?' magic)")
    for line in lines[1:]:
        if line.startswith(b"FORMAT=") and line.strip() != b"FORMAT=32-bit_rle_rgbe":
            raise AssetError(label, "header", f"unsupported {line.decode('latin-1')!r} (only 32-bit_rle_rgbe)")
    end = data.find(b"\n", pos, pos + 256)
    if end < 0:
        raise AssetError(label, f"byte {pos}", "truncated: no resolution line")
    m = _RES.match(data[pos:end].strip())
    if not m or m.group(2) != b"Y" or m.group(5) != b"X":
        raise AssetError(label, f"byte {pos}", f"unsupported resolution line {data[pos:end][:40]!r} (need '-Y H +X W')")
    h, w = int(m.group(3)), int(m.group(6))
    if h == 0 or w == 0:
        raise AssetError(label, f"byte {pos}", f"empty image of size {w}x{h}")
    if h * w > MAX_PIXELS:
        raise AssetError(label, f"byte {pos}", f"image of {w}x{h} is larger than the {MAX_PIXELS} pixels benzin reads")
    return h, w, end + 1, m.group(1) == b"+", m.group(4) == b"-"


def decode_rgbe(data: bytes, label: str = "<hdr>") -> np.ndarray:
    """Radiance RGBE bytes -> (H, W, 3) float32 (top row first, left to right), the whole image."""
    h, w, pos, flip_y, flip_x = parse_rgbe_header(data, label)
    rgbe = np.concatenate([block for _, block, _ in rgbe_scanlines(data, pos, w, h, label, h)])
    if flip_y:  # +Y: bottom row first
        rgbe = rgbe[::-1]
    if flip_x:  # -X: right to left
        rgbe = rgbe[:, ::-1]
    return rgbe_to_float(rgbe)


def rgbe_scanlines(data, pos: int, w: int, h: int, label: str, rows: int):
    """Yield (first file row, (n, W, 4) uint8 RGBE, byte offset after it) blocks of at most ``rows``
    scanlines, in file order."""
    buf = np.frombuffer(data, dtype=np.uint8)
    n = len(data)
    for y0 in range(0, h, rows):
        out = np.empty((min(rows, h - y0), w, 4), dtype=np.uint8)
        for y in range(y0, y0 + len(out)):
            pos = _scanline(data, buf, n, pos, w, h, y, out[y - y0], label)
        yield y0, out, pos


def _scanline(data, buf, n, pos, w, h, y, row, label) -> int:
    """Decode scanline ``y`` at byte ``pos`` into ``row`` (W, 4); returns the next scanline's offset."""
    if pos + 4 > n:
        raise AssetError(label, f"byte {pos}", f"truncated at scanline {y} of {h}")
    b = data[pos:pos + 4]
    if 8 <= w < 32768 and b[0] == 2 and b[1] == 2 and not (b[2] & 0x80):
        if (b[2] << 8 | b[3]) != w:
            raise AssetError(label, f"byte {pos}", f"scanline {y}: run-length width {b[2] << 8 | b[3]} != {w}")
        pos += 4
        for c in range(4):
            x = 0
            while x < w:
                if pos >= n:
                    raise AssetError(label, f"byte {pos}", f"truncated at scanline {y} of {h}")
                count = data[pos]
                pos += 1
                if count > 128:  # a run of one byte
                    count -= 128
                    if x + count > w or pos >= n:
                        raise AssetError(label, f"byte {pos}", f"scanline {y}: bad run length")
                    row[x:x + count, c] = data[pos]
                    pos += 1
                else:  # count literal bytes
                    if count == 0 or x + count > w or pos + count > n:
                        bad = count == 0 or x + count > w
                        raise AssetError(label, f"byte {pos}", f"scanline {y}: bad literal run" if bad
                                         else f"truncated at scanline {y} of {h}")
                    row[x:x + count, c] = buf[pos:pos + count]
                    pos += count
                x += count
        return pos
    # flat scanline; old-style RLE (1,1,1,n repeat markers) is refused, not guessed at
    if pos + 4 * w > n:
        raise AssetError(label, f"byte {pos}", f"truncated at scanline {y} of {h}")
    flat = buf[pos:pos + 4 * w].reshape(w, 4)
    if np.any((flat[:, 0] == 1) & (flat[:, 1] == 1) & (flat[:, 2] == 1)):
        raise AssetError(label, f"byte {pos}", "old-style RLE scanlines are not supported")
    row[:] = flat
    return pos + 4 * w


def rgbe_to_float(rgbe: np.ndarray) -> np.ndarray:
    """(..., 4) uint8 RGBE -> (..., 3) float32. Radiance's colr_color: (m + 0.5) * 2^(e - 136), 0 if e = 0."""
    e = rgbe[..., 3].astype(np.int32)
    scale = np.where(e > 0, np.ldexp(1.0, e - 136), 0.0).astype(np.float32)
    return ((rgbe[..., :3].astype(np.float32) + 0.5) * scale[..., None]).astype(np.float32)


def float_to_rgbe(rgb: np.ndarray) -> np.ndarray:
    """(..., 3) float -> (..., 4) uint8 RGBE (inverse of rgbe_to_float up to quantisation); for tests and tools."""
    rgb = np.maximum(np.asarray(rgb, dtype=np.float64), 0.0)
    mx = rgb.max(axis=-1)
    mant, exp = np.frexp(mx)  # mx = mant * 2^exp, mant in [0.5, 1)
    scale = np.where(mx > 1e-32, mant * 256.0 / np.where(mx > 0, mx, 1.0), 0.0)
    out = np.zeros(rgb.shape[:-1] + (4,), dtype=np.uint8)
    out[..., :3] = np.clip(rgb * scale[..., None], 0, 255).astype(np.uint8)
    out[..., 3] = np.where(mx > 1e-32, exp + 128, 0).astype(np.uint8)
    return out


def encode_rgbe_file(rgb: np.ndarray, rle: bool = True) -> bytes:
    """A Radiance .hdr file of ``rgb`` (H, W, 3), flat or with simple literal-only RLE scanlines."""
    px = float_to_rgbe(rgb)
    h, w = px.shape[:2]
    head = b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n" + f"-Y {h} +X {w}\n".encode()
    if not rle or not (8 <= w < 32768):
        return head + px.tobytes()
    parts = [head]
    for y in range(h):
        parts.append(bytes([2, 2, w >> 8, w & 255]))
        for c in range(4):
            chan = px[y, :, c]
            for x in range(0, w, 128):
                chunk = chan[x:x + 128]
                parts.append(bytes([len(chunk)]) + chunk.tobytes())
    return b"".join(parts)
