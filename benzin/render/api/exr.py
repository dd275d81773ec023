"""A minimal OpenEXR writer: uncompressed scanline images of half-float R, G, B (and A) channels.

imageio can only write EXR through the FreeImage plugin, which it downloads at run time; the HDR
buffer is already half float, so writing it directly is a few lines of the format (OpenEXR file
layout, "Technical Introduction" / "OpenEXR File Layout" documents): magic + version, a header of
typed attributes ending in a null byte, a table of scanline offsets, then per scanline its y, its byte
count and each channel's row in alphabetical channel order.
"""

from __future__ import annotations

import struct
from pathlib import Path

import numpy as np

MAGIC = 20000630
HALF = 1  # pixel type codes: 0 uint, 1 half, 2 float


def _attr(name: str, kind: str, value: bytes) -> bytes:
    return name.encode() + b"\0" + kind.encode() + b"\0" + struct.pack("<i", len(value)) + value


def write_exr(path, image) -> Path:
    """Write an (H, W, 3|4) float image (linear) as a half-float, uncompressed scanline EXR."""
    a = np.asarray(image)
    if a.ndim != 3 or a.shape[2] not in (3, 4) or a.shape[0] < 1 or a.shape[1] < 1:
        raise ValueError(f"write_exr needs an (H, W, 3|4) image, got {a.shape}")
    h, w, c = a.shape
    names = ["R", "G", "B", "A"][:c]
    order = sorted(range(c), key=lambda i: names[i])  # EXR stores channels alphabetically: A, B, G, R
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
