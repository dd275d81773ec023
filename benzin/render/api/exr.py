"""EXR files: written through the OpenEXR package when it is installed (the ``exr`` extra: float32,
ZIP-compressed, any channel count), else by benzin's own minimal writer (uncompressed half-float
scanlines), and read back through OpenEXR (environment maps, tests).

imageio can only write EXR through the FreeImage plugin, which it downloads at run time, so the
fallback writes the format directly (OpenEXR file layout, "Technical Introduction" / "OpenEXR File
Layout" documents): magic + version, a header of typed attributes ending in a null byte, a table of
scanline offsets, then per scanline its y, its byte count and each channel's row in alphabetical
channel order.
"""

from __future__ import annotations

import struct
from pathlib import Path

import numpy as np

MAGIC = 20000630
HALF = 1  # pixel type codes: 0 uint, 1 half, 2 float


def _attr(name: str, kind: str, value: bytes) -> bytes:
    return name.encode() + b"\0" + kind.encode() + b"\0" + struct.pack("<i", len(value)) + value


def have_openexr() -> bool:
    try:
        import OpenEXR  # noqa: F401
    except ImportError:
        return False
    return True


def hdr_half(image) -> bool | None:
    """How an HDR output is written: half floats when they hold every value exactly (an rgba16float target at
    an integer EV: half the file size, nothing lost), else None, float32 where OpenEXR is installed (an
    rgba32float target, render/hdr_format.py, or a fractional EV)."""
    a = np.asarray(image, np.float32)
    with np.errstate(over="ignore"):
        return True if np.array_equal(a.astype(np.float16).astype(np.float32), a, equal_nan=True) else None


def write_exr(path, image, channel: str | None = None, half: bool | None = None) -> Path:
    """Write an (H, W) (one channel, named ``channel``, default "Y") or (H, W, 3|4) float image.

    ``half``: None = float32 through OpenEXR when installed, else half floats (benzin's writer);
    True forces benzin's half-float writer (what the HDR buffer holds anyway).
    """
    a = np.asarray(image)
    if a.ndim == 2:
        a = a[..., None]
    if a.ndim != 3 or a.shape[2] not in (1, 3, 4) or a.shape[0] < 1 or a.shape[1] < 1:
        raise ValueError(f"write_exr needs an (H, W) or (H, W, 3|4) image, got {np.shape(image)}")
    if not half and have_openexr():
        return _write_openexr(path, a, channel)
    return _write_half(path, a, channel)


def _write_openexr(path, a, channel) -> Path:
    import OpenEXR

    a = np.ascontiguousarray(a, dtype=np.float32)
    key = (channel or "Y") if a.shape[2] == 1 else "RGBA"[:a.shape[2]]
    pixels = a[..., 0] if a.shape[2] == 1 else a
    header = {"compression": OpenEXR.ZIP_COMPRESSION, "type": OpenEXR.scanlineimage}
    with OpenEXR.File(header, {key: pixels}) as f:
        f.write(str(path))
    return Path(path)


def read_exr(path) -> np.ndarray:
    """(H, W, C) float32 of an EXR's RGB(A) channels, or (H, W) of a one-channel file (needs OpenEXR)."""
    import OpenEXR

    with OpenEXR.File(str(path)) as f:
        channels = f.channels()
        for key in ("RGBA", "RGB"):
            if key in channels:
                return np.asarray(channels[key].pixels, np.float32)
        if len(channels) == 1:
            return np.asarray(next(iter(channels.values())).pixels, np.float32)
        raise ValueError(f"{path}: channels {sorted(channels)}: expected RGB(A) or a single channel")


def _write_half(path, a, channel) -> Path:
    h, w, c = a.shape
    names = [channel or "Y"] if c == 1 else ["R", "G", "B", "A"][:c]
    order = sorted(range(c), key=lambda i: names[i])  # EXR stores channels alphabetically: A, B, G, R
    if c == 1:  # depth-like data: +inf (background) stays inf
        half = a.astype(np.float32).astype("<f2")
    else:  # colour: NaN -> 0, beyond half range -> the largest half
        half = np.nan_to_num(a.astype(np.float32), nan=0.0, posinf=65504.0, neginf=-65504.0).astype("<f2")
    chlist = b"".join(names[i].encode() + b"\0" + struct.pack("<iB3xii", HALF, 0, 1, 1) for i in order) + b"\0"
    box = struct.pack("<iiii", 0, 0, w - 1, h - 1)
    header = b"".join([
        _attr("channels", "chlist", chlist),
        _attr("compression", "compression", b"\0"),  # NO_COMPRESSION
        _attr("dataWindow", "box2i", box),
        _attr("displayWindow", "box2i", box),
        _attr("lineOrder", "lineOrder", b"\0"),  # INCREASING_Y
        _attr("pixelAspectRatio", "float", struct.pack("<f", 1.0)),
        _attr("screenWindowCenter", "v2f", struct.pack("<ff", 0.0, 0.0)),
        _attr("screenWindowWidth", "float", struct.pack("<f", 1.0)),
    ]) + b"\0"
    head = struct.pack("<ii", MAGIC, 2) + header
    row_bytes = w * 2 * c
    first = len(head) + 8 * h
    offsets = np.arange(h, dtype="<u8") * (8 + row_bytes) + first
    rows = np.concatenate([half[:, :, i] for i in order], axis=1)  # (h, w*c): channel rows side by side
    lines = np.empty((h, 8 + row_bytes), np.uint8)
    lines[:, :8] = np.stack([np.arange(h, dtype="<i4"), np.full(h, row_bytes, "<i4")], axis=1).view(np.uint8)
    lines[:, 8:] = rows.view(np.uint8).reshape(h, row_bytes)
    path = Path(path)
    path.write_bytes(head + offsets.tobytes() + lines.tobytes())
    return path
