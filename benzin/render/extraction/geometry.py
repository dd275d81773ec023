"""The geometry pool: every primitive of every model in one vertex and one index storage buffer.

Vertex pulling (the thesis's design): the G-buffer vertex shader reads ``vertices[vertex_index]`` (or, with
render/vertex_fetch.py, the same buffer bound as a vertex buffer); indices stay local to their primitive and
each draw passes its ``base_vertex``. One pool means one bind group for all draws, so the geometry pass binds
once and only changes pipelines.

After the models' vertices the buffer holds the **deformed region** (``reserve_deformed``): the
skinned / morphed copies the deformation pass writes each frame (extraction/deform.py). Its capacity
grows by 1.5x, so adding a character rarely re-creates the buffer; a scene without deformed draws has
none.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ...errors import GpuError
from ...gpu.buffer import INDEX, STORAGE, VERTEX as VERTEX_USAGE, Buffer
from ...scene.model import MODE_LINES
from ..gpu_structs import VERTEX


@dataclass(frozen=True)
class PrimitiveRange:
    first_index: int
    index_count: int
    base_vertex: int
    vertex_count: int


def pack_vertices(p) -> np.ndarray:
    """One primitive's attributes in the pool's 64-byte vertex layout."""
    n = p.vertex_count
    v = VERTEX.zeros(n)
    pos = np.asarray(p.positions, dtype=np.float32)
    v["px"], v["py"], v["pz"] = pos[:, 0], pos[:, 1], pos[:, 2]
    if p.normals is not None:
        nrm = np.asarray(p.normals, dtype=np.float32)
        v["nx"], v["ny"], v["nz"] = nrm[:, 0], nrm[:, 1], nrm[:, 2]
    else:
        v["ny"] = 1.0
    if p.texcoord0 is not None:
        v["u0"], v["v0"] = p.texcoord0[:, 0], p.texcoord0[:, 1]
    if p.tangents is not None:
        t = np.asarray(p.tangents, dtype=np.float32)
        v["tx"], v["ty"], v["tz"], v["tw"] = t[:, 0], t[:, 1], t[:, 2], t[:, 3]
    else:
        v["tx"], v["tw"] = 1.0, 1.0
    if p.texcoord1 is not None:
        v["u1"], v["v1"] = p.texcoord1[:, 0], p.texcoord1[:, 1]
    col = np.ones((n, 4), np.float32) if p.colors is None else np.asarray(p.colors, dtype=np.float32)
    half = col.astype(np.float16).view(np.uint16).astype(np.uint32)
    # pack2x16float: first component in the low 16 bits
    v["color_rg"] = half[:, 0] | (half[:, 1] << 16)
    v["color_ba"] = half[:, 2] | (half[:, 3] << 16)
    return v


class GeometryPool:
    """Collects models' primitives; ``upload()`` (re)builds the GPU buffers when models were added."""

    def __init__(self, device):
        self.device = device
        self.ranges = {}  # (model uid, mesh index, primitive index) -> PrimitiveRange
        self._chunks = {}  # model uid -> [((mesh, primitive), packed vertices, indices, is a line list)], pool order
        self.vertex_count = 0  # the models' (rest) vertices
        self.deformed_count = 0  # vertices of the deformed region, right after them
        self._deformed_capacity = 0
        self.index_count = 0
        self._index_parts = []  # index arrays in pool order, with the padding that aligns line segments
        self.vertices = None
        self.indices = None
        self.version = 0
        self._uploaded_version = -1

    def add_model(self, uid, model):
        """Register all primitives of ``model`` (idempotent per uid)."""
        if uid in self._chunks:
            return
        self._chunks[uid] = [((mi, pi), pack_vertices(prim), np.asarray(prim.indices, dtype=np.uint32),
                              prim.mode == MODE_LINES)
                             for mi, mesh in enumerate(model.meshes) for pi, prim in enumerate(mesh.primitives)]
        self._layout()

    def remove_model(self, uid):
        """Drop a model's primitives; the pool is re-packed at the next upload."""
        if self._chunks.pop(uid, None) is not None:
            self._layout()

    def _layout(self):
        """Assign every primitive its place in the pool (models in insertion order)."""
        self.ranges = {}
        self._index_parts = []
        nv = ni = 0
        for uid, chunks in self._chunks.items():
            for key, verts, idx, lines in chunks:
                if lines and ni % 2:  # segments start at even positions: the line pass finds index 2k from k
                    self._index_parts.append(np.zeros(1, np.uint32))
                    ni += 1
                self._index_parts.append(idx)
                self.ranges[(uid,) + key] = PrimitiveRange(ni, int(idx.size), nv, len(verts))
                nv += len(verts)
                ni += int(idx.size)
        self.vertex_count, self.index_count = nv, ni
        self.version += 1

    def reserve_deformed(self, count: int) -> int:
        """Make room for ``count`` deformed vertices after the models' ones; returns the region's first vertex."""
        self.deformed_count = int(count)
        if count > self._deformed_capacity or (count == 0 and self._deformed_capacity):
            self._deformed_capacity = max(int(count), int(self._deformed_capacity * 1.5)) if count else 0
            self.version += 1
        return self.vertex_count

    def write_copies(self, sources, first: int) -> None:
        """Fill the deformed region from vertex ``first`` with the rest vertices of ``sources`` ((model uid,
        mesh, primitive) each, in region order): the attributes the deformation pass leaves alone (uvs,
        colours, tangent sign) come from here; it rewrites positions, normals and tangent directions."""
        if not sources:
            return
        chunk = {(uid,) + key: verts for uid, chunks in self._chunks.items() for key, verts, *_ in chunks}
        self.vertices.write(np.concatenate([chunk[s] for s in sources]), first * VERTEX.size)

    @property
    def _vertex_chunks(self):
        return [c[1] for chunks in self._chunks.values() for c in chunks]

    @property
    def _index_chunks(self):
        return self._index_parts

    def upload(self) -> bool:
        """Create the buffers if models changed; returns True when new buffers were made."""
        if self._uploaded_version == self.version:
            return False
        limit = self.device.limits.get("max-storage-buffer-binding-size", 1 << 27)
        total = self.vertex_count + self._deformed_capacity
        nbytes = total * VERTEX.size
        if nbytes > limit:
            deformed = f" ({self._deformed_capacity:,} of them deformed copies)" if self._deformed_capacity else ""
            raise GpuError(f"geometry pool: {total:,} vertices{deformed} ({nbytes:,} bytes) exceed this device's "
                           f"storage binding limit of {limit:,} bytes")
        verts = np.concatenate(self._vertex_chunks) if self._vertex_chunks else VERTEX.zeros(1)
        idx = np.concatenate(self._index_chunks) if self._index_chunks else np.zeros(3, np.uint32)
        for b in (self.vertices, self.indices):
            if b is not None:
                b.destroy()
        # the deformed region starts zeroed (new buffers are): see write_copies
        self.vertices = Buffer.from_array(self.device, verts, STORAGE | VERTEX_USAGE, "geometry vertices",
                                          min_size=nbytes)  # pulled, or fetched as attributes (vertex_fetch.py)
        self.indices = Buffer.from_array(self.device, idx, INDEX | STORAGE, "geometry indices")
        self._uploaded_version = self.version
        return True

    def release(self):
        """Destroy the pool's buffers (a later upload makes new ones)."""
        for b in (self.vertices, self.indices):
            if b is not None:
                b.destroy()
        self.vertices = self.indices = None
        self._uploaded_version = -1

    @property
    def nbytes(self) -> int:
        return (self.vertex_count + self._deformed_capacity) * VERTEX.size + self.index_count * 4
