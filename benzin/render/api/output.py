"""Writing a rendered frame to one image file: .png 8/16-bit, .jpg/.webp, .exr or .npy (the HDR);
the outputs in general are written by files.py."""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

from ...errors import ConfigError
from .files import write_array, write_png16  # noqa: F401  (write_png16: the batch's 16-bit RGB writer)

OUTPUT_TYPES = (".png", ".jpg", ".jpeg", ".webp", ".exr", ".npy")


def check_output(out, bits: int = 8) -> Path:
    """Validate an output path before rendering: known type, PNG bit depth, and that the file can be
    written (not a folder, a folder that exists and takes new files: a file is created and removed
    there). A bad path used to surface only after the whole render."""
    out = Path(out)
    if out.suffix.lower() not in OUTPUT_TYPES:
        raise ConfigError(f"output {out}: use a {', '.join(OUTPUT_TYPES)} file name")
    if bits not in (8, 16):
        raise ConfigError(f"PNG bit depth must be 8 or 16, got {bits}")
    if bits == 16 and out.suffix.lower() in (".jpg", ".jpeg", ".webp"):
        raise ConfigError(f"output {out}: 16 bits need a .png (JPEG and WebP are 8-bit)")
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
    """Write the frame just rendered: .png/.jpg/.webp colour (8-bit: the GPU tonemap; 16-bit PNG: the
    HDR buffer tonemapped on the CPU, so the extra bits are real), .exr or .npy (the linear HDR).
    ``texture`` is unused (kept for old callers): the renderer's outputs are read back."""
    out = check_output(out, bits)
    name = "hdr" if out.suffix.lower() in (".exr", ".npy") else "color"
    try:
        return write_array(name, renderer.read((name,), bits if name == "color" else 8)[name], out)
    except OSError as exc:  # the disk filled up, the folder went away...: one line, not a traceback
        raise ConfigError(f"could not write {out}: {exc.strerror or exc}") from None

