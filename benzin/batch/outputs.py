"""The outputs a batch job can ask for: their file formats and the disk estimate.

The outputs themselves -- names, numpy dtypes and shapes -- are declared once, in
``benzin/render/outputs.py`` (``OUTPUTS``); ``frames.render_views`` yields exactly those arrays at
the job's size, and this module adds what only the batch needs: which file formats each output may
be written as (the first is the default), and the bytes per pixel of each for ``--dry-run``.
Every renderer output is available to a job.

Files (writers.py): color png (RGB, or RGBA with a transparent background) / png16 / npy; hdr exr
(half float) / npy / npz; depth and range npz / npy / exr (one float channel) / png16 (integer units
of ``scale`` metres, BOP style); normals npz / npy / exr / png (n/2 + 1/2); albedo png / png16 (sRGB
encoded) / exr / npy; roughness and metallic png / png16 / npy / npz; instance and semantic png16
(ids above 65535 refused) / npy / npz (uint32); alpha png / npy.
"""

from __future__ import annotations

from dataclasses import dataclass

from ..render.outputs import OUTPUTS as RENDER_OUTPUTS


@dataclass(frozen=True)
class OutputKind:
    name: str
    formats: tuple  # the first is the default
    # bytes per channel of each format's raw pixels (used by the disk estimate)
    raw_bytes: dict

    @property
    def what(self) -> str:
        return RENDER_OUTPUTS[self.name].what

    @property
    def channels(self) -> int:
        """Channels in a file: colour is estimated as RGB (its alpha is written only when transparent)."""
        c = RENDER_OUTPUTS[self.name].channels
        return 3 if self.name == "color" else max(c, 1)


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
    OutputKind("color", ("png", "png16", "npy"), {"png": 1, "png16": 2, "npy": 1}),
    OutputKind("hdr", ("exr", "npy", "npz"), {"exr": 2, "npy": 4, "npz": 4}),
    OutputKind("depth", ("npz", "npy", "exr", "png16"), {"npz": 4, "npy": 4, "exr": 4, "png16": 2}),
    OutputKind("range", ("npz", "npy", "exr", "png16"), {"npz": 4, "npy": 4, "exr": 4, "png16": 2}),
    OutputKind("normal", ("npz", "npy", "exr", "png"), {"npz": 4, "npy": 4, "exr": 4, "png": 1}),
    OutputKind("normal_camera", ("npz", "npy", "exr", "png"), {"npz": 4, "npy": 4, "exr": 4, "png": 1}),
    OutputKind("albedo", ("png", "png16", "exr", "npy"), {"png": 1, "png16": 2, "exr": 4, "npy": 4}),
    OutputKind("roughness", ("png", "png16", "npy", "npz"), {"png": 1, "png16": 2, "npy": 4, "npz": 4}),
    OutputKind("metallic", ("png", "png16", "npy", "npz"), {"png": 1, "png16": 2, "npy": 4, "npz": 4}),
    OutputKind("instance", ("png16", "npy", "npz"), {"png16": 2, "npy": 4, "npz": 4}),
    OutputKind("semantic", ("png16", "npy", "npz"), {"png16": 2, "npy": 4, "npz": 4}),
    OutputKind("alpha", ("png", "npy"), {"png": 1, "npy": 1}),
)}
assert set(OUTPUTS) == set(RENDER_OUTPUTS), "every renderer output has its batch formats"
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
