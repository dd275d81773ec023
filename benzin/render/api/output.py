"""Writing a rendered frame to a file: .png 8/16-bit, .exr (half-float HDR) or .npy (float32 HDR)."""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

import numpy as np

from ...errors import ConfigError

OUTPUT_TYPES = (".png", ".exr", ".npy")


def check_output(out, bits: int = 8) -> Path:
    """Validate an output path before rendering: known type, PNG bit depth, and that the file can be
    written (not a folder, a folder that exists and takes new files: a file is created and removed
    there). A bad path used to surface only after the whole render."""
    out = Path(out)
    if out.suffix.lower() not in OUTPUT_TYPES:
        raise ConfigError(f"output {out}: use a {', '.join(OUTPUT_TYPES)} file name")
    if bits not in (8, 16):
        raise ConfigError(f"PNG bit depth must be 8 or 16, got {bits}")
    folder = out.parent if str(out.parent) else Path(".")
    if out.is_dir():
        raise ConfigError(f"output {out} is a folder")
    if not folder.exists():
        raise ConfigError(f"output folder {folder} does not exist")
    if not folder.is_dir():
        raise ConfigError(f"output folder {folder} is not a folder")
    if out.exists() and not out.is_file():
        raise ConfigError(f"output {out} exists and is not a regular file")
    try:
        probe = tempfile.NamedTemporaryFile(dir=folder, prefix=".benzin-", delete=True)
        probe.close()
        if out.exists() and not os.access(out, os.W_OK):
            raise PermissionError(f"{out} is read-only")
    except OSError as exc:
        raise ConfigError(f"output {out} cannot be written: {exc.strerror or exc}") from None
    return out


def needs_hdr(out, bits: int = 8) -> bool:
    """Whether writing ``out`` needs the HDR buffer (render with ``want_hdr=True``)."""
    return Path(out).suffix.lower() in (".exr", ".npy") or bits == 16


def write_output(renderer, texture, out, bits: int = 8) -> Path:
    """Write the frame just rendered: .png 8-bit (the GPU tonemap), .png 16-bit (the HDR buffer
    tonemapped on the CPU, so the extra bits are real), .exr (half-float HDR) or .npy (float32 HDR)."""
    out = check_output(out, bits)
    try:
        _write(renderer, texture, out, bits)
    except OSError as exc:  # the disk filled up, the folder went away...: one line, not a traceback
        raise ConfigError(f"could not write {out}: {exc.strerror or exc}") from None
    return out


def _write(renderer, texture, out, bits):
    ext = out.suffix.lower()
    if ext == ".npy":
        np.save(out, renderer.read_hdr()[..., :3])
    elif ext == ".exr":
        from .exr import write_exr

        write_exr(out, renderer.read_hdr()[..., :3])
    elif bits == 16:
        from .tonemap_cpu import tonemap_to_srgb16

        write_png16(out, tonemap_to_srgb16(renderer.read_hdr()[..., :3], renderer.settings))
    else:
        import imageio.v3 as iio

        iio.imwrite(out, texture.read()[..., :3])


def write_png16(path, rgb) -> None:
    """Write an (H, W, 3|4) uint16 array as a 16-bit PNG (Pillow cannot write 16-bit RGB PNGs)."""
    import struct
    import zlib

    a = np.ascontiguousarray(rgb, dtype=np.uint16)
    if a.ndim != 3 or a.shape[2] not in (3, 4):
        raise ValueError(f"write_png16 needs an (H, W, 3|4) array, got {a.shape}")
    h, w, c = a.shape
    rows = a.astype(">u2").reshape(h, w * c).view(np.uint8)
    raw = np.concatenate([np.zeros((h, 1), np.uint8), rows], axis=1).tobytes()  # filter type 0 per row

    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF)

    ihdr = struct.pack(">IIBBBBB", w, h, 16, 2 if c == 3 else 6, 0, 0, 0)
    with open(path, "wb") as f:
        f.write(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", ihdr) + chunk(b"IDAT",
                                                                    zlib.compress(raw, 6)) + chunk(b"IEND", b""))
