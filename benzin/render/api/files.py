"""Writing outputs as files: each output's default format, extensions, and the encoders.

======================  =========================================================================
extension               what is written
======================  =========================================================================
.png                    colour (8 or 16 bit, RGBA, or RGB when opaque), alpha / roughness /
                        metallic (8-bit grey), albedo (sRGB-encoded 8-bit RGB), normals (n/2+1/2,
                        8-bit RGB), instance / semantic ids (16-bit grey; > 65535 is refused)
.jpg .jpeg .webp        colour only (8-bit RGB: these formats have no alpha here)
.exr                    float outputs (hdr, depth, range, normals, albedo, roughness, metallic):
                        one channel ("Y") for depth-like outputs, RGB otherwise; float32 through
                        the OpenEXR package (the ``exr`` extra), else benzin's half-float writer;
                        hdr half float when that holds it exactly (exr.hdr_half)
.npy                    any output, the array exactly as documented in render/outputs.py
======================  =========================================================================

A folder of outputs (``write_outputs``) gets ``<name>.<ext>`` per output, ``camera.json`` (the
camera's ``to_dict``) and, for ids, ``instance.json`` / ``semantic.json`` ({id: name}).
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from ...errors import ConfigError
from ..outputs import OUTPUTS

COLOR_EXTS = (".png", ".jpg", ".jpeg", ".webp", ".npy")
FLOAT_OUTPUTS = ("hdr", "depth", "range", "normal", "normal_camera", "albedo", "roughness", "metallic")
# output -> extensions it can be written as (the first is the default of `benzin render --outputs`)
EXTENSIONS = {
    "color": COLOR_EXTS,
    "hdr": (".exr", ".npy"),
    "alpha": (".png", ".npy"),
    "depth": (".exr", ".npy"),
    "range": (".exr", ".npy"),
    "normal": (".exr", ".npy", ".png"),
    "normal_camera": (".exr", ".npy", ".png"),
    "albedo": (".png", ".exr", ".npy"),
    "roughness": (".png", ".exr", ".npy"),
    "metallic": (".png", ".exr", ".npy"),
    "instance": (".png", ".npy"),
    "semantic": (".png", ".npy"),
}
assert set(EXTENSIONS) == set(OUTPUTS)


def check_extension(name: str, path) -> str:
    ext = Path(path).suffix.lower()
    if ext not in EXTENSIONS[name]:
        raise ConfigError(f"output {name} as {Path(path).name}: use one of {', '.join(EXTENSIONS[name])}")
    return ext


def check_folder(path) -> Path:
    p = Path(path)
    if p.parent and not p.parent.exists():
        raise ConfigError(f"output folder {p.parent} does not exist")
    return p


def _png(path, a: np.ndarray) -> None:
    from PIL import Image

    a = np.ascontiguousarray(a)
    if a.dtype == np.uint16 and a.ndim == 3:
        write_png16(path, a)
        return
    Image.fromarray(a).save(path, format="PNG")


def _exr(path, a: np.ndarray, name: str) -> None:
    from .exr import hdr_half, write_exr

    # An rgba16float HDR buffer is half float already: half-float files hold all of it at half the size.
    write_exr(path, np.asarray(a, np.float32), channel="Y" if a.ndim == 2 else None,
              half=hdr_half(a) if name == "hdr" else None)


def encode_for_png(name: str, a: np.ndarray) -> np.ndarray:
    """An output array as the integer image its PNG holds."""
    from ...color import linear_to_srgb

    if name == "color":
        return a[..., :3] if a.ndim == 3 and np.all(a[..., 3] == np.iinfo(a.dtype).max) else a
    if name in ("instance", "semantic"):
        if a.size and int(a.max()) > 65535:
            raise ConfigError(f"{name} ids up to {int(a.max())} do not fit a 16-bit PNG; write .npy instead")
        return a.astype(np.uint16)
    if a.dtype == np.uint8:
        return a
    v = np.asarray(a, np.float64)
    v = v * 0.5 + 0.5 if name.startswith("normal") else (linear_to_srgb(v) if name == "albedo" else v)
    return np.round(np.clip(v, 0.0, 1.0) * 255.0).astype(np.uint8)


def write_array(name: str, a: np.ndarray, path, quality: int = 95) -> Path:
    """Write output ``name`` (an array of its documented dtype) to ``path`` by extension."""
    path = check_folder(path)
    ext = check_extension(name, path)
    if ext == ".npy":
        np.save(path, a, allow_pickle=False)
    elif ext == ".exr":
        _exr(path, a, name)
    elif ext == ".png":
        _png(path, encode_for_png(name, a))
    else:  # JPEG / WebP: 8-bit RGB
        from PIL import Image

        rgb = a[..., :3]
        if rgb.dtype != np.uint8:
            rgb = np.round(rgb.astype(np.float64) / 257.0).astype(np.uint8)
        Image.fromarray(np.ascontiguousarray(rgb)).save(path, quality=quality)
    return path


def write_json(path, obj) -> Path:
    path = Path(path)
    path.write_text(json.dumps(obj, indent=2, sort_keys=True) + "\n")
    return path


def camera_json_path(path) -> Path:
    """Where the camera of an image file goes: ``spin.png`` -> ``spin.camera.json``."""
    p = Path(path)
    return p.with_name(p.stem + ".camera.json")


def write_outputs(folder, arrays: dict, camera_dict: dict, names: dict | None = None, formats=None) -> list:
    """Every array of ``arrays`` into ``folder`` (made if missing) as ``<name><ext>``, plus camera.json
    and {id: name} maps; ``formats`` maps output names to extensions (default: EXTENSIONS[name][0])."""
    folder = Path(folder)
    if folder.exists() and not folder.is_dir():
        raise ConfigError(f"output folder {folder} is a file")
    if not folder.parent.exists():
        raise ConfigError(f"output folder {folder.parent} does not exist")
    folder.mkdir(exist_ok=True)
    formats = formats or {}
    written = []
    for name, a in arrays.items():
        ext = formats.get(name) or EXTENSIONS[name][0]
        written.append(write_array(name, a, folder / f"{name}{ext}"))
    written.append(write_json(folder / "camera.json", camera_dict))
    for kind, mapping in (names or {}).items():
        if kind in arrays:
            written.append(write_json(folder / f"{kind}.json", {str(k): v for k, v in sorted(mapping.items())}))
    return written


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
