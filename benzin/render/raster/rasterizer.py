"""``ComputeRasterizer``: records "rasterize these batches from this view into these buffers".

One compute pass, several dispatches (wgpu orders them and makes each one's writes visible to the
next): clear the cells and counters; one thread per element (``batches.py``) culls, clips, sets up
and rasterizes small triangles and lists big ones; one workgroup per big triangle bins it to
16x16-pixel tiles; one workgroup per tile rasterizes it. Without 64-bit atomics ("two-pass") the
element pass and the tile pass run twice, depth first, then ids where the depth is the pixel's
(the big-triangle and tile lists of the first round are reused). ``depth_only`` writes one depth
word a pixel (reversed-Z float bits; larger is nearer) for shadow maps.

The cells (8 bytes a pixel: element in the low word, depth bits in the high word, 0 = empty) are
what the compute path's resolve reads (vis_resolve.wgsl with VIS_BUFFER).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ...errors import ConfigError
from ...gpu.buffer import INDIRECT, STORAGE, UNIFORM, Buffer
from ...gpu.pipelines import ComputePipelineConfig, defines_tuple
from .layout import (
    ARGS_BYTES, BIG_TRI, COUNTERS_BYTES, RASTER_ARGS_GROUP, RASTER_GROUP, RASTER_LAYOUT, RASTER_PARAMS, TILE,
    raster_mode,
)

SHADER = "raster_cs.wgsl"
ELEMENTS_PER_GROUP = 64  # raster_cs.wgsl's triangles workgroup
MAX_GROUPS = 65535  # per dispatch dimension


def capacities(size) -> tuple[int, int]:
    """(big triangles, tile jobs) the lists hold; past them the thread that finds one rasterizes it
    itself (slower, still exact)."""
    w, h = size
    tiles = -(-w // TILE) * -(-h // TILE)
    return max(16384, w * h // 16), max(65536, 16 * tiles)


def target_bytes(size, depth_only: bool = False) -> dict:
    """Bytes of each buffer a rasterization of ``size`` writes (what a graph pass declares)."""
    big, tiles = capacities(size)
    return {"cells": size[0] * size[1] * (4 if depth_only else 8), "big": big * BIG_TRI.size, "tiles": tiles * 8,
            "counters": COUNTERS_BYTES, "args": ARGS_BYTES}


@dataclass
class RasterTargets:
    """The buffers of one rasterization (benzin Buffers or graph transients) and its size."""

    cells: object
    big: object
    tiles: object
    counters: object
    args: object
    size: tuple

    @classmethod
    def create(cls, device, size, depth_only: bool = False, label: str = "raster"):
        """Own buffers (outside a render graph, e.g. a shadow map's)."""
        n = target_bytes(size, depth_only)
        return cls(*(Buffer(device, n[k], STORAGE | (INDIRECT if k == "args" else 0), f"{label} {k}")
                     for k in ("cells", "big", "tiles", "counters", "args")), size=tuple(size))

    def destroy(self):
        for b in (self.cells, self.big, self.tiles, self.counters, self.args):
            b.destroy()


def _rounds(mode: str, depth_only: bool) -> list:
    """The define sets of the rounds one rasterization runs."""
    if depth_only:
        return [{"RASTER_ATOMIC32": 1, "RASTER_DEPTH": 1, "DEPTH_ONLY": 1}]
    if mode == "atomic64":
        return [{"RASTER_ATOMIC64": 1}]
    return [{"RASTER_ATOMIC32": 1, "RASTER_DEPTH": 1}, {"RASTER_ATOMIC32": 1, "RASTER_IDS": 1}]


class ComputeRasterizer:
    """``record(cp, frame_group, scene_group, targets, batches)`` into an open compute pass.

    ``mode``: "atomic64" or "two-pass" (default: what the device has, ``layout.raster_mode``);
    ``depth_only``: depth words only (one round). The View in ``frame_group`` is the point of view;
    its viewport must be ``targets.size``.
    """

    def __init__(self, device, mode: str | None = None, depth_only: bool = False, label: str = "raster"):
        self.device = device
        self.mode = mode or raster_mode(device)
        if self.mode == "atomic64" and raster_mode(device) != "atomic64":
            raise ConfigError(f"compute rasterizer mode 'atomic64' needs 64-bit atomics, which {device.name} lacks")
        self.depth_only = depth_only
        self.label = label
        self.rounds = _rounds(self.mode, depth_only)
        self.params = Buffer(device, RASTER_PARAMS.size, UNIFORM, f"{label} params")
        self._pipes = [self._pipelines(d) for d in self.rounds]
        self._groups_key = None
        self._groups = None

    @property
    def permutations(self) -> list:
        return [dict(d) for d in self.rounds]

    def _pipelines(self, defines) -> dict:
        pipes = {}
        for entry in ("clear", "triangles", "big_args", "bin", "tile_args", "tiles"):
            groups = RASTER_LAYOUT.groups(defines)
            if entry not in ("big_args", "tile_args"):
                groups = groups[:3]  # the argument buffer is bound only where it is written
            cfg = ComputePipelineConfig(SHADER, entry, defines_tuple(defines), groups, label=f"{self.label} {entry}")
            pipes[entry] = self.device.pipelines.get(cfg)
        return pipes

    def _bind(self, targets, batches_buffer):
        key = (id(batches_buffer), *(id(getattr(targets, k)) for k in ("cells", "big", "tiles", "counters", "args")))
        if key != self._groups_key:
            res = {"raster_params": self.params, "raster_batches": batches_buffer, "big_tris": targets.big,
                   "tile_jobs": targets.tiles, "counters": targets.counters}
            self._groups = []
            for d in self.rounds:
                cells = {"vis64" if "RASTER_ATOMIC64" in d else "vis32": targets.cells}
                self._groups.append(RASTER_GROUP.bind(self.device, {**res, **cells}, d, label=self.label))
            self._args_group = RASTER_ARGS_GROUP.bind(self.device, {"dispatch_args": targets.args},
                                                      label=f"{self.label} args")
            self._groups_key = key
        return self._groups

    def write_params(self, targets, element_count: int):
        big, tiles = capacities(targets.size)
        p = RASTER_PARAMS.zeros()
        p["element_count"] = element_count
        p["width"], p["height"] = targets.size
        p["big_capacity"], p["tile_capacity"] = big, tiles
        self.params.write(p)

    def record(self, cp, frame_group, scene_group, targets, batches):
        """Dispatch the rasterization of ``batches`` (a ``RasterBatches``) into ``targets``."""
        self.write_params(targets, batches.element_count)
        groups = self._bind(targets, batches.buffer)
        w, h = targets.size
        n_groups = -(-batches.element_count // ELEMENTS_PER_GROUP)
        gx = min(n_groups, MAX_GROUPS)
        gy = -(-n_groups // gx) if gx else 0
        args = targets.args.wgpu if hasattr(targets.args, "wgpu") else targets.args
        for i, (pipes, group) in enumerate(zip(self._pipes, groups)):
            cp.set_bind_group(0, frame_group)
            cp.set_bind_group(1, scene_group)
            cp.set_bind_group(2, group)
            if i == 0:
                cp.set_pipeline(pipes["clear"])
                cp.dispatch_workgroups(-(-w // 16), -(-h // 16), 1)
            if gx:
                cp.set_pipeline(pipes["triangles"])
                cp.dispatch_workgroups(gx, gy, 1)
            if i == 0:
                cp.set_bind_group(3, self._args_group)
                cp.set_pipeline(pipes["big_args"])
                cp.dispatch_workgroups(1, 1, 1)
            cp.set_pipeline(pipes["bin"])
            cp.dispatch_workgroups_indirect(args, 0)
            if i == 0:
                cp.set_bind_group(3, self._args_group)
                cp.set_pipeline(pipes["tile_args"])
                cp.dispatch_workgroups(1, 1, 1)
            cp.set_pipeline(pipes["tiles"])
            cp.dispatch_workgroups_indirect(args, 16)

    def release(self):
        self.params.destroy()


def cells_to_arrays(cells: np.ndarray, size) -> tuple[np.ndarray, np.ndarray]:
    """(element, depth) images of read-back cells (uint32 pairs): for tests and tools."""
    c = np.asarray(cells, np.uint32).reshape(size[1], size[0], 2)
    return c[..., 0], c[..., 1].view(np.float32)
