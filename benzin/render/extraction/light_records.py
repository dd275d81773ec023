"""Light records on the CPU: the 12 float32 columns of a 48-byte Light record (gpu_structs.LIGHT), the
float64 -> hi/lo position split, and ``ArraySegment``: one PointLightArray's records and what they were
packed from (lights.py assembles the light buffer from them).

Arrays of more than PARALLEL_ROWS lights are packed in row blocks on a thread pool (numpy releases the
GIL), each block in pieces of PACK_ROWS records so that all columns of a piece are written while it is
in cache (memory traffic, not arithmetic, is the cost: docs/benchmarks.md "upload").
"""

from __future__ import annotations

import os
from concurrent.futures import ThreadPoolExecutor

import numpy as np

from ..camera_relative import F32_MAX
from ..gpu_structs import LIGHT, NO_SHADOW, NO_SPOT

# A record as 12 float32 columns (gpu_structs.LIGHT, asserted below): the columns each field occupies.
FLOATS = LIGHT.size // 4
POS_HI, RANGE, POS_LO, SPOT_INDEX, COLOR, SHADOW = slice(0, 3), 3, slice(4, 7), 7, slice(8, 11), 11
assert [f for f, _ in LIGHT.fields] == ["position_hi", "range", "position_lo", "spot", "color", "shadow"] \
    and FLOATS == 12, "extraction/light_records.py packs LIGHT by column: update the columns with the struct"
_ARRAY_FIELDS = ("positions", "colors", "intensities", "ranges")
BOUNDS_SAMPLE = 65_536
PARALLEL_ROWS = 131_072
PACK_ROWS = 8_192  # records packed per piece: 384 KiB, so every column of a piece is written while it is in cache
_TRIPLE = np.dtype((np.void, 12))
_POOL = None


def _triples(records, column: int) -> np.ndarray:
    """The records' three float32 words from ``column`` as one (n,) 12-byte item each: copying whole
    triples is one strided copy, where a (n, 3) column slice loops three floats at a time."""
    return records.view(np.uint8)[:, column * 4:column * 4 + 12].view(_TRIPLE).reshape(-1)


def _as_triples(a) -> np.ndarray:
    return a.view(_TRIPLE).reshape(-1)


def _pool():
    global _POOL
    if _POOL is None:
        _POOL = ThreadPoolExecutor(max_workers=min(8, os.cpu_count() or 1), thread_name_prefix="benzin-lights")
    return _POOL


def _in_blocks(n: int, pack) -> None:
    """``pack(start, stop)`` over row blocks, on the pool when ``n`` is large."""
    if n <= PARALLEL_ROWS:
        pack(0, n)
        return
    workers = _pool()._max_workers
    step = -(-n // workers)
    list(_pool().map(lambda a: pack(a, min(a + step, n)), range(0, n, step)))


def cull_radius(intensity_rgb_max, ranges, cutoff: float):
    """Radius beyond which a light is skipped: its range, or where I/d^2 falls below ``cutoff``.

    0 means never culled (infinite range and no cutoff). With a cutoff, ranged lights are culled at
    min(range, sqrt(I / cutoff)): the error that introduces is what the culling knob trades. The
    shaders apply the same rule (``light_cull_radius`` in common_clusters.wgsl).
    """
    ranges = np.asarray(ranges, np.float64)
    r = np.where(ranges > 0, ranges, 0.0)
    if cutoff > 0:
        rc = np.sqrt(np.maximum(intensity_rgb_max, 0.0) / cutoff)
        r = np.where(r > 0, np.minimum(r, rc), rc)
    return r


def empty_records(n: int) -> np.ndarray:
    """(n, FLOATS) float32 light records with no spot and no shadow (their u32 words set)."""
    rec = np.zeros((n, FLOATS), np.float32)
    bits = rec.view(np.uint32)
    bits[:, SPOT_INDEX], bits[:, SHADOW] = NO_SPOT, NO_SHADOW
    return rec


def pack_positions(rec, positions) -> None:
    """World positions (float64) into the records' camera-independent hi/lo pair: camera_relative.split_hi_lo,
    written into the records (one float32 temporary: a million lights may repack every frame)."""
    positions = np.asarray(positions, np.float64)
    if len(positions) and not (positions.max() <= F32_MAX and positions.min() >= -F32_MAX):
        positions = np.clip(positions, -F32_MAX, F32_MAX)  # saturate, as split_hi_lo (NaN stays NaN)
    hi = positions.astype(np.float32)  # contiguous: the subtraction below reads it fast
    rec[:, POS_HI] = hi
    np.subtract(positions, hi, out=rec[:, POS_LO], casting="same_kind")  # float32(x - hi), taken in float64


class ArraySegment:
    """The packed records of one PointLightArray and what they were packed from."""

    def __init__(self, array):
        self.array = array
        self.records = empty_records(len(array))
        self.versions = dict.fromkeys(_ARRAY_FIELDS, None)
        self.matrix = None
        self.identity = True
        self.revision = 0  # counts repacks (the bounds' cache key)
        self.bounds_key = None
        self.bounds = None
        self.stale_positions = False  # the GPU split wrote the positions: the CPU records' are older

    def changes(self, matrix) -> tuple:
        """(positions, ranges, colours): which columns moved since the last call (which then counts as packed)."""
        a = self.array
        versions = {name: a.field_version(name) for name in _ARRAY_FIELDS}
        moved = self.matrix is None or not np.array_equal(self.matrix, matrix)
        positions = moved or versions["positions"] != self.versions["positions"]
        ranges = versions["ranges"] != self.versions["ranges"]
        colors = any(versions[k] != self.versions[k] for k in ("colors", "intensities"))
        if moved:
            self.matrix, self.identity = np.array(matrix, copy=True), bool(np.array_equal(matrix, np.eye(4)))
        self.versions = versions
        self.revision += positions or ranges or colors
        return positions, ranges, colors

    def refresh(self, matrix) -> bool:
        """Repack on the CPU the columns that moved; True when anything was repacked."""
        changed = self.changes(matrix)
        self.pack(*changed)
        return any(changed)

    def world_positions(self, i: int = 0, j: int | None = None, step: int = 1) -> np.ndarray:
        """Float64 world positions of lights i:j:step (the array's, through its entity's matrix; clipped to
        float32's range, as split_hi_lo saturates; the array's own are checked there already)."""
        pos = self.array.positions[i:j:step]
        if self.identity:
            return pos
        m = self.matrix
        return np.clip(pos @ m[:3, :3].T + m[:3, 3], -F32_MAX, F32_MAX)

    def pack(self, positions: bool, ranges: bool, colors: bool) -> None:
        """Repack those columns of every record (row blocks on the pool, each packed in cache-sized pieces)."""
        a, rec = self.array, self.records

        def pack(start, stop):
            hi, d = np.empty((PACK_ROWS, 3), np.float32), np.empty((PACK_ROWS, 3))
            hi_v, lo_v, color_v = (_triples(rec, c) for c in (POS_HI.start, POS_LO.start, COLOR.start))
            for i in range(start, stop, PACK_ROWS):
                j = min(i + PACK_ROWS, stop)
                h, dd = hi[:j - i], d[:j - i]
                if positions:  # float64 in, the hi/lo split of pack_positions: float32(x - hi) taken in float64
                    p = self.world_positions(i, j)
                    np.copyto(h, p, casting="same_kind")
                    hi_v[i:j] = _as_triples(h)
                    np.subtract(p, h, out=dd)
                    np.copyto(h, dd, casting="same_kind")
                    lo_v[i:j] = _as_triples(h)
                if ranges:
                    np.maximum(a.ranges[i:j], 0.0, out=rec[i:j, RANGE], casting="same_kind")
                if colors:  # colours <= 1 (PointLightArray's checks): the product stays within float32
                    np.multiply(a.colors[i:j], a.intensities[i:j, None], out=dd)
                    np.copyto(h, dd, casting="same_kind")
                    color_v[i:j] = _as_triples(h)

        if positions or ranges or colors:
            _in_blocks(len(rec), pack)
        if positions:
            self.stale_positions = False

    def cpu_records(self) -> np.ndarray:
        """The records, their positions packed on the CPU first if the GPU split wrote the newer ones."""
        if self.stale_positions:
            self.pack(True, False, False)
        return self.records

    def sphere_bounds(self, cutoff: float, key):
        """A world box around the lights' cull spheres (None when no light has a finite one), from at most
        BOUNDS_SAMPLE of them: the positions' box grown by the largest radius."""
        if key == self.bounds_key:
            return self.bounds
        step = max(1, -(-len(self.records) // BOUNDS_SAMPLE))
        rec = self.records[::step]
        self.bounds = None
        if len(rec):
            ranges = rec[:, RANGE]
            if cutoff > 0:
                c = COLOR.start
                radius = float(np.max(cull_radius(np.maximum(np.maximum(rec[:, c], rec[:, c + 1]), rec[:, c + 2]),
                                                  ranges, cutoff)))
            else:
                radius = float(ranges.max())
            if radius > 0:
                pos = self.world_positions(step=step)
                self.bounds = (pos.min(axis=0) - radius, pos.max(axis=0) + radius)
        self.bounds_key = key
        return self.bounds
