"""The material table's window buffer: every material row again as a MATERIAL_WINDOW uniform record.

A raster batch whose draws all have one material (``Batch.material_row``) binds its row through a dynamic
offset (passes/batch_material.py ``MaterialBinder``) and its fragment shader reads the material from there
(MATERIAL_WINDOW, wgsl/geometry_material.wgsl) instead of ``materials[draws[draw].material]``, with the
index-table entries (pool slot, layer) of its five core texture slots resolved here, so no storage buffer is
read per fragment. On llvmpipe (Mesa 22.3) every storage-buffer read of a fragment shader is a loop over the
lanes, even at a constant offset; a uniform read at a constant offset is one scalar load
(docs/benchmarks.md, CPU adapters, seventh round). Rows are ``stride`` bytes apart: the device's uniform
offset alignment. A texture id keeps its entry while it lives (gpu/descriptors.py), and the material rows are
written again whenever their ids change, so the entries written with the rows stay true.
"""

from __future__ import annotations

import numpy as np

from ...gpu.buffer import COPY_DST, UNIFORM, Buffer
from ..gpu_structs import MATERIAL, MATERIAL_WINDOW


class MaterialWindows:
    """``buffer``: row r = the MATERIAL row r of the table, as MATERIAL_WINDOW, at ``offset(r)``."""

    def __init__(self, device, descriptors):
        self.device = device
        self.descriptors = descriptors
        align = int(device.wgpu.limits.get("min-uniform-buffer-offset-alignment", 256))
        self.stride = (MATERIAL_WINDOW.size + align - 1) // align * align
        self.buffer = None

    def offset(self, row: int) -> int:
        """The dynamic offset of material row ``row``."""
        return int(row) * self.stride

    def rows(self, records) -> np.ndarray:
        """(n, stride) bytes of the MATERIAL records ``records``: their fields, then their core slots' entries."""
        records = np.asarray(records, MATERIAL.dtype).reshape(-1)
        w = MATERIAL_WINDOW.zeros(len(records))
        for name in MATERIAL.dtype.names:
            w[name] = records[name]
        ids = np.concatenate([records["textures0"], records["textures1"][:, :1]], axis=1)
        w["entries"][..., :2] = self.descriptors.entries(ids)  # (NO_TEXTURE is the table's INVALID)
        out = np.zeros((len(records), self.stride), np.uint8)
        out[:, :MATERIAL_WINDOW.size] = w.view(np.uint8).reshape(len(records), MATERIAL_WINDOW.size)
        return out

    def upload(self, records) -> None:
        """A new buffer holding every row (the table was laid out again)."""
        self.destroy()
        self.buffer = Buffer.from_array(self.device, self.rows(records), UNIFORM | COPY_DST, "material windows")

    def write(self, records, first_row: int) -> None:
        """Rewrite the rows from ``first_row`` on (a pose's animated materials)."""
        self.buffer.write(self.rows(records), self.offset(first_row))

    def destroy(self) -> None:
        if self.buffer is not None:
            self.buffer.destroy()
            self.buffer = None
