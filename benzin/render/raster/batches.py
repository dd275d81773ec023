"""The rasterizer's batch table: every (instance, triangle) of a set of batches numbered once.

Batch after batch, instance after instance, triangle after triangle: element ``e`` of a batch with
``element_offset`` o is instance ``(e - o) // triangle_count`` and triangle ``(e - o) % triangle_count``
of it. The rasterizer runs one thread per element and stores the element in a pixel's 32-bit id word,
so a frame may hold at most 2^32 - 1 elements (4.29 billion instanced triangles).
"""

from __future__ import annotations

import numpy as np

from ...errors import ConfigError
from ...gpu.buffer import STORAGE, Buffer
from ...scene.model import FEATURE_ALPHA_MASK, FEATURE_DOUBLE_SIDED
from .layout import RASTER_BATCH, RASTER_MIRRORED, RASTER_TWO_SIDED

MAX_ELEMENTS = 2**32 - 1


def compute_rasterized(batch) -> bool:
    """Opaque, not alpha-masked: the batches the compute rasterizer draws (MASK goes to the hardware)."""
    return not batch.blend and FEATURE_ALPHA_MASK not in batch.features


def batch_records(batches, two_sided=None) -> tuple[np.ndarray, int]:
    """(RasterBatch records, element count) of ``batches``; ``two_sided`` overrides the materials'
    double-sidedness for every batch (a shadow map may want both faces)."""
    batches = [b for b in batches if b.index_count >= 3 and b.count > 0]
    recs = RASTER_BATCH.zeros(max(len(batches), 1))
    offset = 0
    for i, b in enumerate(batches):
        sided = (FEATURE_DOUBLE_SIDED in b.features) if two_sided is None else two_sided
        recs[i]["element_offset"] = offset
        recs[i]["triangle_count"] = b.index_count // 3
        recs[i]["first_triangle"] = b.first_index // 3
        recs[i]["first_draw"] = b.first_draw
        recs[i]["flags"] = (RASTER_TWO_SIDED if sided else 0) | (RASTER_MIRRORED if b.mirrored else 0)
        offset += b.count * (b.index_count // 3)
    if offset > MAX_ELEMENTS:
        raise ConfigError(f"the compute rasterizer numbers at most {MAX_ELEMENTS:,} instanced triangles a frame; "
                          f"this scene has {offset:,}: use geometry 'visibility' or 'raster'")
    if not batches:
        recs[0]["triangle_count"] = 1
    return recs, offset


class RasterBatches:
    """The batch table on the GPU, rewritten when the scene's structure changes (``update``)."""

    def __init__(self, device, label: str = "raster batches"):
        self.device = device
        self.label = label
        self.buffer = None
        self.element_count = 0
        self.records = None
        self._key = None

    def update(self, scene, select=compute_rasterized, two_sided=None) -> bool:
        """Rebuild from ``scene``'s batches passing ``select``; True when the buffer was replaced."""
        key = (scene.structure_version, select, two_sided)
        if key == self._key:
            return False
        recs, self.element_count = batch_records([b for b in scene.batches if select(b)], two_sided)
        self.records = recs  # the CPU copy (raster/compare.py decodes read-back cells with it)
        self._key = key
        if self.buffer is not None and self.buffer.size == recs.nbytes:
            self.buffer.write(recs)
            return False
        if self.buffer is not None:
            self.buffer.destroy()
        self.buffer = Buffer.from_array(self.device, recs, STORAGE, self.label)
        return True

    def release(self):
        if self.buffer is not None:
            self.buffer.destroy()
            self.buffer = None
        self._key = None
