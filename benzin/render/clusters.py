"""The light clusters' geometry (a pyramid of view-space froxel grids) and their per-frame uniform.

Level 0 cuts the internal image into tiles of ``2^TILE_LOG2`` pixels and the view depth into ``SLICES``
slices (logarithmic for perspective cameras, linear for orthographic ones, between the nearest and
the farthest point any ranged light reaches). Each level above halves every axis (two tiles, two
slices); the top level is one cell covering everything. A light goes to the finest level at which its
bounds span at most ``budget`` cells, and into each of those cells its sphere touches
(wgsl/cluster_assign.wgsl), so a light costs a bounded number of entries whatever its size: lights
without a range, or whose range covers the whole view, land in the top cell once. A pixel reads one
cell per occupied level (wgsl/common_clusters.wgsl).

The index buffer holds ``index_capacity`` entries, which bounds every frame's total by construction:
the per-light budget is ``capacity // lights`` (at least MIN_ENTRIES_PER_LIGHT, at most BIG_BUDGET_MAX),
so no frame can overflow it and no light is ever dropped. ``cluster_stats`` describes the memory.

Everything here is plain numpy: the renderer's passes (render/passes/clusters.py) use it, and the
tests use it to find a pixel's cells in read-back buffers.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import ConfigError
from .gpu_structs import CLUSTER_INFO, CLUSTER_VIEWS, LIGHT, WINDOW_LIGHTS
from .lighting_mode import adapter_key

TILE_LOG2 = 3  # 8x8-pixel tiles at level 0
SLICES = 64  # depth slices at level 0 (a power of two)
SMALL_BUDGET = 64  # cells one thread assigns a light to; a light needing more gets a workgroup
BIG_BUDGET_MAX = 4096  # cells a workgroup assigns one light to at most (64 per thread)
MIN_ENTRIES_PER_LIGHT = 16  # the index buffer holds at least this many entries per light ...
ENTRIES_PER_CELL = 4  # ... and at least this many per cell of the grid
MIN_LIGHT_CAPACITY = 256
# Radius padding of the culling tests (of the radius, and of the light's distance from the eye plus its radius:
# positions are camera-relative, so they are float32-exact relative to that distance): the clusters may only
# ever hold more than the lights that reach a pixel, never fewer, so every test they make is widened beyond
# the float32 rounding of the transforms that feed it.
PAD_RELATIVE = 1e-4
PAD_DISTANCE = 5e-7  # ~8 float32 ulps of the camera-relative positions involved


@dataclass(frozen=True)
class ClusterGrid:
    """The froxel pyramid for an internal image of ``width`` x ``height`` pixels."""

    width: int
    height: int
    tile_log2: int = TILE_LOG2
    slices: int = SLICES

    def __post_init__(self):
        if self.slices < 1 or self.slices & (self.slices - 1):
            raise ValueError(f"cluster slices must be a power of two, got {self.slices}")

    @property
    def tiles(self) -> tuple:
        t = 1 << self.tile_log2
        return (-(-self.width // t), -(-self.height // t))

    @property
    def levels(self) -> int:
        """Number of levels; the last one is a single cell."""
        tx, ty = self.tiles
        top = max((tx - 1).bit_length(), (ty - 1).bit_length(), self.slices.bit_length() - 1)
        return top + 1

    def dims(self, level: int) -> tuple:
        """(tiles x, tiles y, slices) of ``level``."""
        tx, ty = self.tiles
        return (((tx - 1) >> level) + 1, ((ty - 1) >> level) + 1, max(self.slices >> level, 1))

    @property
    def level_bases(self) -> tuple:
        bases, n = [], 0
        for k in range(self.levels):
            bases.append(n)
            x, y, z = self.dims(k)
            n += x * y * z
        return tuple(bases)

    @property
    def cells(self) -> int:
        x, y, z = self.dims(self.levels - 1)
        return self.level_bases[-1] + x * y * z

    def cell(self, level: int, tile_x, tile_y, slice_):
        """The index of the level-``level`` cell holding level-0 tile (tile_x, tile_y) and slice ``slice_``
        (numpy arrays welcome): the same arithmetic as ``cluster_cell`` in common_clusters.wgsl."""
        x, y, _ = self.dims(level)
        tx = np.asarray(tile_x) >> level
        ty = np.asarray(tile_y) >> level
        s = np.asarray(slice_) >> level
        return self.level_bases[level] + (s * y + ty) * x + tx


def light_capacity(count: int) -> int:
    """Lights the per-light cluster buffers are sized for: the next power of two (a new plan only
    when the count crosses one)."""
    return max(MIN_LIGHT_CAPACITY, 1 << max(int(count) - 1, 0).bit_length())


def index_capacity(grid: ClusterGrid, lights: int) -> int:
    """Entries of the cluster index buffer for ``lights`` (a light capacity)."""
    return max(MIN_ENTRIES_PER_LIGHT * lights, ENTRIES_PER_CELL * grid.cells)


def light_budget(grid: ClusterGrid, capacity: int, count: int) -> int:
    """Cells one light may be assigned to this frame: the index buffer's entries shared by ``count`` lights
    (at least MIN_ENTRIES_PER_LIGHT, as ``count`` <= ``capacity``)."""
    if count > capacity:
        raise ValueError(f"{count} lights exceed the cluster buffers' capacity of {capacity}")
    return int(min(BIG_BUDGET_MAX, index_capacity(grid, capacity) // max(count, 1)))


def cluster_memory(grid: ClusterGrid, capacity: int) -> dict:
    """Bytes of the cluster buffers for ``capacity`` lights: per light (its record, view-space sphere,
    big-light slot, the index entries it is guaranteed) and per cell (count, offset, its share of the
    index buffer's floor)."""
    entries = index_capacity(grid, capacity)
    return {"cells": grid.cells, "levels": grid.levels, "light_capacity": capacity, "index_entries": entries,
            "bytes_per_light": LIGHT.size + 16 + 4 + 4 * MIN_ENTRIES_PER_LIGHT,
            "bytes_per_cell": 8 + 4 * ENTRIES_PER_CELL,
            "total_bytes": (LIGHT.size + 16 + 4) * capacity + 8 * grid.cells + 4 * entries}


def check_limits(device, grid: ClusterGrid, capacity: int, count: int) -> None:
    """ConfigError when ``count`` lights need more than one storage binding of this device holds."""
    limit = device.limits.get("max-storage-buffer-binding-size", 1 << 27)
    need = max(4 * index_capacity(grid, capacity), LIGHT.size * capacity)
    if need > limit:
        most = 1 << ((limit // max(4 * MIN_ENTRIES_PER_LIGHT, LIGHT.size)).bit_length() - 1)
        raise ConfigError(f"{count:,} punctual lights need a {need:,}-byte cluster index buffer, more than "
                          f"{device.name}'s storage binding limit of {limit:,} bytes: at most {most:,} lights here")


# How a pixel walks the lights of its clusters (RenderSettings.light_loop; lighting_clustered.wgsl):
# "direct" shades each light as its sphere test passes; "compacted" collects the passing lights first and
# shades them after, so pixels of one SIMD group that pass different lights shade side by side instead of
# taking turns (what costs when lights are a few pixels wide: the million-light field). Measured by
# `benzin bench --scene lights` (the "light loop" rows); the per-adapter default:
LIGHT_LOOP_MEASURED = (
    ("nvidia", "compacted"),  # 32-wide warps; not measured yet: run the lights suite's light-loop rows
    ("llvmpipe", "direct"),  # lavapipe 480x270 field: 1.22 s direct vs 1.81 s compacted (1k), 4.16 vs 4.67 (100k)
)


def default_light_loop(device) -> str:
    name = adapter_key(device)
    return next((loop for key, loop in LIGHT_LOOP_MEASURED if key in name), "direct")


# "window": a set of at most WINDOW_LIGHTS lights is copied, on the GPU, into a uniform array (LIGHTS_ENV_GROUP's
# light_window) at the start of each frame, and every pixel shades all of them from there at a uniform index, the
# clusters unused (the sum is the same: shade_light's own range test is the brute-force one). llvmpipe (Mesa 22.3)
# runs a storage-buffer read in a shader as a loop over the lanes, a uniform read at a uniform index as one load.
# lavapipe, scene A at 256² (docs/benchmarks.md, CPU adapters, eighth round): 2-16 lights; the default scene at 256²
# (ninth round, raster G-buffer, wall ms a frame): 192 lights clusters 429-447 against the window 154-157, 256 lights
# 573 against 195; 640x360, 192 lights 1385 against the forward window's 616. Every pixel loops over the whole
# window (its range test is cheap where it fails), so past a few hundred lights the clusters must win again: the
# window stops at WINDOW_LIGHTS = 256, where it was still 2.9x ahead.
LIGHT_WINDOW_MEASURED = ("llvmpipe",)


def resolve_light_loop(device, setting: str, count: int, reads_clusters: bool = False) -> str:
    """The frame's light loop: ``setting`` unless "auto"; "window" only for 1..WINDOW_LIGHTS lights in a frame that
    does not read the clusters otherwise (``reads_clusters``: the heat views, the statistics; the cluster error view
    then compares the window's sum with brute force); asked for where it cannot run, the adapter's default loop."""
    fits = 0 < count <= WINDOW_LIGHTS and not reads_clusters
    if setting == "auto" and fits and any(k in adapter_key(device) for k in LIGHT_WINDOW_MEASURED):
        return "window"
    return default_light_loop(device) if setting == "auto" or (setting == "window" and not fits) else setting


def reads_clusters(view: str, cluster_stats: bool) -> bool:
    """Whether a frame reads the clusters whatever its light loop: the heat views and the cluster statistics."""
    return view in CLUSTER_VIEWS or cluster_stats


def frame_light_loop(device, settings, count: int, cluster_stats: bool) -> str:
    """resolve_light_loop for a frame of ``settings``."""
    return resolve_light_loop(device, settings.light_loop, count, reads_clusters(settings.view, cluster_stats))


# --- the per-frame uniform -----------------------------------------------------------------------
def _projection_kind(p: np.ndarray) -> int:
    """0 perspective (w = -z, no skew), 1 orthographic (w = 1), 2 anything else (no screen bounds)."""
    if abs(p[0, 1]) > 1e-9 or abs(p[1, 0]) > 1e-9:
        return 2
    if np.allclose(p[3], (0.0, 0.0, -1.0, 0.0), atol=1e-7) and abs(p[0, 3]) < 1e-9 and abs(p[1, 3]) < 1e-9:
        return 0
    if np.allclose(p[3], (0.0, 0.0, 0.0, 1.0), atol=1e-7) and abs(p[0, 2]) < 1e-9 and abs(p[1, 2]) < 1e-9:
        return 1
    return 2


def depth_range(view_from_rel: np.ndarray, eye, bounds, near: float, kind: int) -> tuple:
    """(d0, d1): the view depths between which the slices are spread, from the world box ``bounds``
    ((lo, hi) of every ranged light's sphere, or None), seen from ``eye`` (float64) through the camera's
    rotation ``view_from_rel``. Only the slices' tightness depends on it:
    depths outside fall into the first or last slice, and a light's slices are clamped alike."""
    if bounds is None:
        d0 = max(near, 1e-3)
        return d0, d0 * 2.0
    lo, hi = (np.asarray(b, np.float64) for b in bounds)
    corners = np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])])
    depths = -((corners - eye) @ view_from_rel[:3, :3].T)[:, 2]
    dmin, dmax = float(depths.min()), float(depths.max())
    if kind == 1:  # orthographic: linear slices
        d0 = max(dmin, near)
        return d0, max(dmax, d0 + 1e-6 * max(1.0, abs(d0)))
    d0 = max(dmin, near, 1e-6)
    if near <= 0 and dmin <= 0:
        d0 = max(1e-4 * dmax, 1e-6)
    return d0, max(dmax, d0 * 1.0001)


def pack_cluster_info(grid: ClusterGrid, view_record, bounds, count: int, capacity: int) -> np.ndarray:
    """The ClusterInfo record of one frame from its packed View (``uniforms.pack_view``)."""
    v = view_record
    view_from_rel = np.asarray(v["view_from_rel"], np.float64).reshape(4, 4).T
    clip_from_view = np.linalg.inv(np.asarray(v["view_from_clip"], np.float64).reshape(4, 4).T)
    near = float(np.asarray(v["near"]).reshape(()))
    eye = np.asarray(v["eye_hi"], np.float64).reshape(3) + np.asarray(v["eye_lo"], np.float64).reshape(3)
    kind = _projection_kind(clip_from_view)
    w, h = grid.width, grid.height
    p = clip_from_view
    if kind == 0:
        pixel_map = (0.5 * w * p[0, 0], 0.5 * w * (1.0 - p[0, 2]), -0.5 * h * p[1, 1], 0.5 * h * (1.0 + p[1, 2]))
    elif kind == 1:
        pixel_map = (0.5 * w * p[0, 0], 0.5 * w * (1.0 + p[0, 3]), -0.5 * h * p[1, 1], 0.5 * h * (1.0 - p[1, 3]))
    else:
        pixel_map = (0.0, 0.0, 0.0, 0.0)
    d0, d1 = depth_range(view_from_rel, eye, bounds, near, kind)
    scale = grid.slices / (d1 - d0) if kind == 1 else grid.slices / np.log2(d1 / d0)
    rec = CLUSTER_INFO.zeros()
    rec["pixel_map"] = pixel_map
    rec["depth_map"] = (d0, scale, near, float(kind))
    tx, ty = grid.tiles
    rec["grid"] = (tx, ty, grid.slices, grid.tile_log2)
    rec["counts"] = (grid.levels, grid.cells, SMALL_BUDGET, light_budget(grid, capacity, count))
    rec["screen"] = (w, h, PAD_RELATIVE, PAD_DISTANCE)
    bases = list(grid.level_bases) + [0] * (16 - grid.levels)
    for i in range(4):
        rec[f"level_base{i}"] = bases[4 * i:4 * i + 4]
    return rec

