"""The light clusters of a frame: three compute passes that sort every light into the froxel pyramid.

``clusters.count`` (the per-frame ClusterInfo uniform, then phase 0 of wgsl/cluster_assign.wgsl: each
light's view-space sphere, its cells, a count per cell) -> ``clusters.scan`` (wgsl/cluster_scan.wgsl:
the counts' exclusive prefix sum into offsets) -> ``clusters.fill`` (phase 1: each light's index
into its cells' ranges of the global index buffer). The readers (lighting, transparent, the cluster
debug views) bind ``ClusterNames.reads()`` (``cluster_resources``). Geometry, budgets and memory:
benzin/render/clusters.py.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ...gpu.pipelines import ComputePipelineConfig
from ..bindings import CLUSTER_ASSIGN_GROUP, CLUSTER_ASSIGN_LAYOUT, CLUSTER_SCAN_GROUP, CLUSTER_SCAN_LAYOUT
from ..clusters import MIN_LIGHT_CAPACITY, ClusterGrid, check_limits, index_capacity, pack_cluster_info
from ..graph import BufferDesc
from ..gpu_structs import CLUSTER_INFO, CLUSTER_META_DISPATCH, CLUSTER_META_WORDS

SCAN_BLOCK = 1024  # values per scan workgroup (cluster_scan.wgsl)
MAX_GROUPS_X = 65535
ALIGN = 256  # minimum storage/uniform binding offset alignment


@dataclass(frozen=True)
class ClusterNames:
    """The graph names of one frame's cluster resources (and of the light buffers they index).

    ``built`` False: a light-window frame (clusters.py, light_loop "window"), which shades every light from its
    uniform window and builds no clusters: its shading passes bind the light records alone. ``has_spots``: whether
    any record is a spot light (without, the shaders leave the spot cone's test and read out: SPOTS)."""

    lights: str = "lights"  # imported: the Light records
    spots: str = "spots"  # imported: the spot cones
    info: str = "clusters.info"  # ClusterInfo uniform
    phase: str = "clusters.phase"  # two vec4<u32> uniforms (count, fill) at offsets 0 and 256
    counts: str = "clusters.counts"  # per cell, then CLUSTER_META_WORDS words
    offsets: str = "clusters.offsets"  # per cell + total + occupied-level mask
    scan_a: str = "clusters.scan.a"  # block sums of the prefix sum's levels (alternating buffers)
    scan_b: str = "clusters.scan.b"
    scan_params: str = "clusters.scan.params"  # one vec4<u32> uniform per prefix-sum level (+ finish), 256 B apart
    spheres: str = "clusters.spheres"  # per light: view-space centre, padded radius (0: everywhere)
    big: str = "clusters.big"  # the lights that need a workgroup of their own
    dispatch: str = "clusters.dispatch"  # indirect dispatch of the big-light pass (copied from the counts' meta)
    indices: str = "clusters.indices"  # the global index buffer
    built: bool = True
    has_spots: bool = True

    def reads(self) -> tuple:
        """(name, read usage) of everything a shading pass binds."""
        records = ((self.lights, "storage-buffer"), (self.spots, "storage-buffer"))
        if not self.built:
            return records
        return records + ((self.info, "uniform"), (self.offsets, "storage-buffer"), (self.indices, "storage-buffer"),
                          (self.spheres, "storage-buffer"))


def cluster_resources(ctx, names: ClusterNames) -> dict:
    """LIGHTS_ENV_GROUP's light and (when built) cluster slots from the graph resources."""
    res = {"lights": ctx.buffer(names.lights), "spots": ctx.buffer(names.spots)}
    if names.built:
        res.update({"clusters": ctx.buffer(names.info), "cluster_offsets": ctx.buffer(names.offsets),
                    "cluster_indices": ctx.buffer(names.indices), "light_spheres": ctx.buffer(names.spheres)})
    return res


def scan_levels(n: int) -> list:
    """Values per level of the prefix sum: the counts (+1 for the total), then each level's block sums."""
    levels = [n]
    while levels[-1] > SCAN_BLOCK:
        levels.append(-(-levels[-1] // SCAN_BLOCK))
    return levels


def _groups_1d(n: int) -> tuple:
    """A 2D grid of at least ``n`` workgroups (x at most 65535; shaders linearise wid.y * nwg.x + wid.x)."""
    n = max(int(n), 1)
    x = min(n, MAX_GROUPS_X)
    return x, -(-n // x)


def _aligned(nbytes: int) -> int:
    return -(-nbytes // ALIGN) * ALIGN


class ClusterPasses:
    """Adds the three cluster passes for an internal image of ``size`` and ``capacity`` lights."""

    def __init__(self, size, capacity: int, names: ClusterNames = ClusterNames()):
        self.grid = ClusterGrid(*size)
        self.capacity, self.lights, self.names = max(int(capacity), MIN_LIGHT_CAPACITY), names.lights, names
        self.entries = index_capacity(self.grid, self.capacity)
        cells = self.grid.cells
        self.levels = scan_levels(cells + 1)
        # Block sums of level j live in scan_a (j even) or scan_b (j odd), one 256-byte aligned region each.
        self.sum_regions = []
        used = [0, 0]
        for j, n in enumerate(self.levels):
            buf = j % 2
            nbytes = _aligned(4 * -(-n // SCAN_BLOCK))
            self.sum_regions.append((buf, used[buf], nbytes))
            used[buf] += nbytes
        self.scan_bytes = [max(u, ALIGN) for u in used]

    def add_to(self, graph):
        graph.add_pass("clusters.count", self.setup_count, self.execute_count, kind="compute",
                       prepare=self.prepare_count)
        graph.add_pass("clusters.scan", self.setup_scan, self.execute_scan, kind="compute", prepare=self.prepare_scan)
        graph.add_pass("clusters.fill", self.setup_fill, self.execute_fill, kind="compute", prepare=self.prepare_fill)
        return self

    # --- clusters.count -------------------------------------------------------------------------
    def setup_count(self, b):
        n, cells = self.names, self.grid.cells
        b.read(self.lights, "storage-buffer")
        b.create_buffer(n.info, BufferDesc(CLUSTER_INFO.size, "uniform"))
        b.create_buffer(n.phase, BufferDesc(ALIGN + 16, "uniform"))
        b.create_buffer(n.counts, BufferDesc(4 * (cells + CLUSTER_META_WORDS)))
        b.create_buffer(n.dispatch, BufferDesc(16, "indirect"))
        b.write(n.dispatch, "copy-dst")
        b.create_buffer(n.offsets, BufferDesc(4 * (cells + 2)))
        b.create_buffer(n.spheres, BufferDesc(16 * self.capacity))
        b.create_buffer(n.big, BufferDesc(4 * self.capacity))
        b.create_buffer(n.indices, BufferDesc(4 * self.entries))
        for name in (n.info, n.phase):
            b.write(name, "copy-dst")
        for name in (n.counts, n.spheres, n.big, n.offsets, n.indices):
            b.write(name, "storage")
        b.write(n.counts, "copy-dst")
        b.shader("cluster_assign.wgsl", {})

    def _assign_group(self, ctx, phase: int):
        n = self.names
        res = {"lights": ctx.buffer(self.lights), "clusters": ctx.buffer(n.info),
               "phase": ctx.buffer(n.phase).binding(phase * ALIGN, 16), "cluster_counts": ctx.buffer(n.counts),
               "light_spheres": ctx.buffer(n.spheres), "big_lights": ctx.buffer(n.big),
               "cluster_offsets": ctx.buffer(n.offsets), "cluster_indices": ctx.buffer(n.indices)}
        return CLUSTER_ASSIGN_GROUP.bind(ctx.device, res, label=f"clusters assign {phase}")

    def _assign_pipelines(self, device):
        groups = CLUSTER_ASSIGN_LAYOUT.groups()
        return tuple(device.pipelines.get(ComputePipelineConfig("cluster_assign.wgsl", entry, (), groups,
                                                                label=f"clusters {entry}"))
                     for entry in ("assign_small", "assign_big"))

    def prepare_count(self, ctx, _):
        check_limits(ctx.device, self.grid, self.capacity, ctx.extra.light_count)
        return self._assign_pipelines(ctx.device), self._assign_group(ctx, 0)

    def _dispatch_assign(self, ctx, pipelines, group, fill: bool):
        """assign_small over every light, then assign_big over the lights it listed (an indirect
        dispatch of min(big lights, 1024) workgroups, written by assign_small's count phase)."""
        state, n = ctx.extra, self.names
        small, big = pipelines
        cp = ctx.begin_compute_pass()
        cp.set_pipeline(small)
        cp.set_bind_group(0, state.frame_group)
        cp.set_bind_group(1, group)
        cp.dispatch_workgroups(*_groups_1d(-(-state.light_count // 64)), 1)
        cp.end()
        if not fill:  # the arguments may not sit in a buffer the dispatch also binds: a copy of its own
            meta = 4 * (self.grid.cells + CLUSTER_META_DISPATCH)
            ctx.encoder.copy_buffer_to_buffer(ctx.buffer(n.counts).wgpu, meta, ctx.buffer(n.dispatch).wgpu, 0, 12)
        cp = ctx.begin_compute_pass()
        cp.set_pipeline(big)
        cp.set_bind_group(0, state.frame_group)
        cp.set_bind_group(1, group)
        cp.dispatch_workgroups_indirect(ctx.buffer(n.dispatch).wgpu, 0)
        cp.end()

    def execute_count(self, ctx, prepared):
        pipelines, group = prepared
        state = ctx.extra
        info = pack_cluster_info(self.grid, state.view, state.light_bounds, state.light_count, self.capacity)
        ctx.buffer(self.names.info).write(info)
        phases = np.zeros(ALIGN // 4 + 4, np.uint32)
        phases[ALIGN // 4] = 1  # count at offset 0, fill at 256 (rewritten every frame: transients may alias)
        ctx.buffer(self.names.phase).write(phases)
        counts = ctx.buffer(self.names.counts)
        ctx.encoder.clear_buffer(counts.wgpu, 0, counts.size)
        self._dispatch_assign(ctx, pipelines, group, fill=False)

    # --- clusters.scan --------------------------------------------------------------------------
    def setup_scan(self, b):
        n = self.names
        b.read(n.counts, "copy-src")
        b.read(n.counts, "storage-buffer")
        b.create_buffer(n.scan_a, BufferDesc(self.scan_bytes[0]))
        b.create_buffer(n.scan_b, BufferDesc(self.scan_bytes[1]))
        b.create_buffer(n.scan_params, BufferDesc(ALIGN * len(self.levels) + 16, "uniform"))
        b.write(n.scan_params, "copy-dst")
        b.write(n.offsets, "copy-dst")
        for name in (n.offsets, n.scan_a, n.scan_b):
            b.write(name, "storage")
        b.shader("cluster_scan.wgsl", {})

    def prepare_scan(self, ctx, _):
        dev, n = ctx.device, self.names
        groups = CLUSTER_SCAN_LAYOUT.groups()
        pipes = {e: dev.pipelines.get(ComputePipelineConfig("cluster_scan.wgsl", e, (), groups, label=f"clusters {e}"))
                 for e in ("scan_blocks", "add_sums", "finish")}
        sums = (ctx.buffer(n.scan_a), ctx.buffer(n.scan_b))
        params = ctx.buffer(n.scan_params)
        steps = []
        for j, count in enumerate(self.levels):
            buf, off, size = self.sum_regions[j]
            if j == 0:
                data = ctx.buffer(n.offsets).binding()
            else:
                pbuf_, poff, psize = self.sum_regions[j - 1]
                data = sums[pbuf_].binding(poff, psize)
            group = CLUSTER_SCAN_GROUP.bind(dev, {"data": data, "sums": sums[buf].binding(off, size),
                                                  "params": params.binding(j * ALIGN, 16)},
                                            label=f"clusters scan {j}")
            steps.append((group, _groups_1d(-(-count // SCAN_BLOCK))))
        finish = CLUSTER_SCAN_GROUP.bind(dev, {"data": ctx.buffer(n.offsets), "sums": ctx.buffer(n.counts),
                                               "params": params.binding(len(self.levels) * ALIGN, 16)},
                                         label="clusters scan finish")
        return pipes, steps, finish

    def _scan_params(self) -> np.ndarray:
        """Per level (values to read, values to write); the last row is finish's (cells)."""
        cells = self.grid.cells
        params = np.zeros((len(self.levels) + 1, ALIGN // 4), np.uint32)
        for j, count in enumerate(self.levels):
            params[j, :2] = (cells if j == 0 else count, count)
        params[-1, :2] = (cells, cells)
        return params.reshape(-1)[:ALIGN // 4 * len(self.levels) + 4]

    def execute_scan(self, ctx, prepared):
        pipes, steps, finish = prepared
        n = self.names
        ctx.buffer(n.scan_params).write(self._scan_params())
        ctx.encoder.copy_buffer_to_buffer(ctx.buffer(n.counts).wgpu, 0, ctx.buffer(n.offsets).wgpu, 0,
                                          4 * self.grid.cells)
        cp = ctx.begin_compute_pass()
        cp.set_pipeline(pipes["scan_blocks"])
        for group, (gx, gy) in steps:
            cp.set_bind_group(0, group)
            cp.dispatch_workgroups(gx, gy, 1)
        cp.set_pipeline(pipes["add_sums"])
        for group, (gx, gy) in reversed(steps[:-1]):
            cp.set_bind_group(0, group)
            cp.dispatch_workgroups(gx, gy, 1)
        cp.set_pipeline(pipes["finish"])
        cp.set_bind_group(0, finish)
        cp.dispatch_workgroups(1, 1, 1)
        cp.end()

    # --- clusters.fill --------------------------------------------------------------------------
    def setup_fill(self, b):
        n = self.names
        b.read(self.lights, "storage-buffer")
        for name in (n.info, n.phase):
            b.read(name, "uniform")
        for name in (n.offsets, n.spheres, n.big):
            b.read(name, "storage-buffer")
        b.read(n.dispatch, "copy-src")  # the big-light pass's indirect arguments (written by clusters.count)
        for name in (n.counts, n.indices):
            b.write(name, "storage")
        b.shader("cluster_assign.wgsl", {})

    def prepare_fill(self, ctx, _):
        return self._assign_pipelines(ctx.device), self._assign_group(ctx, 1)

    def execute_fill(self, ctx, prepared):
        self._dispatch_assign(ctx, *prepared, fill=True)
