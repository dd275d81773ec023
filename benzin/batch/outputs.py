"""The catalogue of per-frame outputs a batch job can ask for: names, array contracts, file formats.

This is the one declaration of the output names (the job schema, the disk estimate and the writers
read it). Which of them the renderer can deliver today is the adapter's business (``frames.py``):
the names are already the full list so that only the adapter changes when the renderer grows
G-buffer read-backs.

Array contracts (what ``frames.render_views`` yields per output, H x W = the job's size):

=========  ===========================  =======================================================
name       dtype, shape                 meaning
=========  ===========================  =======================================================
color      uint8 or uint16 (H, W, 3)    tonemapped sRGB (uint16 when the format is png16)
hdr        float32 (H, W, 3)            linear scene-referred radiance before exposure/tonemap
depth      float32 (H, W)               metres along the optical axis (OpenCV z), inf = background
normal     float32 (H, W, 3)            world-space unit normals, 0 = background
albedo     float32 (H, W, 3)            linear base colour
instance   uint16 (H, W)                per-entity id, 0 = background
semantic   uint16 (H, W)                per-label id, 0 = background
alpha      uint8 (H, W)                 coverage, 255 = opaque
=========  ===========================  =======================================================
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class OutputKind:
    name: str
    what: str
    formats: tuple  # the first is the default
    channels: int
    # bytes per pixel of the raw array for each format (used by the disk estimate)
    raw_bytes: dict


@dataclass(frozen=True)
class FileFormat:
    name: str
    extension: str
    # PNG compresses: the estimate assumes this fraction of the raw size (said in the dry-run output)
    estimate_factor: float


FORMATS = {
    "png": FileFormat("png", ".png", 0.5),
    "png16": FileFormat("png16", ".png", 0.6),
    "exr": FileFormat("exr", ".exr", 1.0),  # uncompressed half-float scanlines
    "npy": FileFormat("npy", ".npy", 1.0),
    "npz": FileFormat("npz", ".npz", 0.8),  # deflate on float data gains little
}

OUTPUTS = {o.name: o for o in (
    OutputKind("color", "tonemapped sRGB colour", ("png", "png16", "npy"), 3,
               {"png": 1, "png16": 2, "npy": 1}),
    OutputKind("hdr", "linear HDR radiance", ("exr", "npy", "npz"), 3, {"exr": 2, "npy": 4, "npz": 4}),
    OutputKind("depth", "metric depth along the optical axis", ("npz", "npy", "exr", "png16"), 1,
               {"npz": 4, "npy": 4, "exr": 4, "png16": 2}),
    OutputKind("normal", "world-space unit normals", ("npz", "npy", "exr", "png"), 3,
               {"npz": 4, "npy": 4, "exr": 2, "png": 1}),
    OutputKind("albedo", "linear base colour", ("png", "png16", "exr", "npy"), 3,
               {"png": 1, "png16": 2, "exr": 2, "npy": 4}),
    OutputKind("instance", "per-entity instance ids", ("png16", "npy", "npz"), 1, {"png16": 2, "npy": 2, "npz": 2}),
    OutputKind("semantic", "per-label semantic ids", ("png16", "npy", "npz"), 1, {"png16": 2, "npy": 2, "npz": 2}),
    OutputKind("alpha", "coverage", ("png", "npy"), 1, {"png": 1, "npy": 1}),
)}

OUTPUT_NAMES = tuple(OUTPUTS)


@dataclass(frozen=True)
class OutputSpec:
    """One requested output: its name, file format and format options."""

    name: str
    format: str
    compression: int | None = None  # png / npz deflate level 0..9 (None: the library default)
    scale: float | None = None  # depth as png16: metres per unit (BOP's depth_scale is in mm)

    @property
    def extension(self) -> str:
        return FORMATS[self.format].extension

    @property
    def bits(self) -> int:
        return 16 if self.format == "png16" else 8

    def estimated_bytes(self, width: int, height: int) -> int:
        kind = OUTPUTS[self.name]
        return int(width * height * kind.channels * kind.raw_bytes[self.format] * FORMATS[self.format].estimate_factor)
