"""Geometry "compute": the visibility buffer rasterized in compute shaders, then the same resolve.

``vis.compute`` (``ComputeVisPass``) runs the compute rasterizer (benzin/render/raster/) over the
opaque batches that are not alpha-masked and leaves one 8-byte cell a pixel (element, depth).
Alpha-masked batches are drawn by the hardware visibility pass (``VisibilityPass`` restricted to them,
into ``vis.hw`` + ``depth.hw``): their coverage depends on a texture fetched with screen-space
derivatives, which the hardware has. ``vis.resolve`` (``CellsResolvePass``) reads the cells directly
(no copy into an rg32uint texture), takes the nearer of a cell and the hardware pass's pixel, and
writes the same G-buffer as the visibility path plus the depth (r32float; compute cannot write
depth32float). Passes that depth-test in hardware (BLEND, the fragment path's sky) get a depth32float
copy from ``DepthAttachmentPass``.
"""

from __future__ import annotations

from ...gpu.pipelines import RenderPipelineConfig
from ...scene.model import FEATURE_ALPHA_MASK
from ..bindings import DEPTH_FORMAT, IDS_FORMAT
from ..graph import BufferDesc, TextureDesc
from ..raster import ComputeRasterizer, RasterBatches, RasterTargets
from ..raster.batches import compute_rasterized
from ..raster.layout import CELLS_DEPTH_FORMAT, DEPTH_COPY_GROUP, DEPTH_COPY_LAYOUT, VIS_CELLS_GROUP, VIS_CELLS_LAYOUT
from ..raster.rasterizer import target_bytes
from .common import MaterialComputePipeline, dispatch_2d, draw_fullscreen
from .gbuffer import SHADER_FEATURES
from .visibility import RUNTIME_FEATURES

BUFFERS = ("big", "tiles", "counters", "args")


def hardware_masked(batch) -> bool:
    """The batches the compute path hands to the hardware visibility pass: opaque alpha-masked ones."""
    return not batch.blend and FEATURE_ALPHA_MASK in batch.features


class ComputeVisPass:
    """The compute rasterizer over the scene's opaque, unmasked batches -> ``cells``."""

    name = "vis.compute"

    def __init__(self, size, cells: str = "vis.cells", mode: str | None = None):
        self.size = tuple(size)
        self.cells = cells
        self.mode = mode
        self.batches = None  # RasterBatches, made in prepare (the resolve binds its buffer)
        self.names = {k: f"raster.{k}" for k in BUFFERS}

    def add_to(self, graph):
        graph.add_pass(self.name, self.setup, self.execute, kind="compute", prepare=self.prepare)
        return self

    def setup(self, b):
        n = target_bytes(self.size)
        b.write(b.create_buffer(self.cells, BufferDesc(n["cells"], "storage")), "storage")
        for k, name in self.names.items():
            b.write(b.create_buffer(name, BufferDesc(n[k], ("storage", "indirect") if k == "args" else "storage")),
                    "storage")
        b.shader("raster_cs.wgsl", {"MODE": self.mode or "auto"})

    def prepare(self, ctx, _):
        raster = ComputeRasterizer(ctx.device, self.mode, label=self.name)
        self.batches = self.batches or RasterBatches(ctx.device, "raster batches")
        targets = RasterTargets(ctx.buffer(self.cells), *(ctx.buffer(self.names[k]) for k in BUFFERS), size=self.size)
        return raster, targets

    def execute(self, ctx, prepared):
        raster, targets = prepared
        state = ctx.extra
        self.batches.update(state.scene, compute_rasterized)
        cp = ctx.begin_compute_pass()
        raster.record(cp, state.frame_group, state.scene_group, targets, self.batches)
        cp.end()


class CellsResolvePass:
    """``cells`` (+ the hardware pass's ``hw_vis``/``hw_depth`` when given) -> G-buffer + r32float depth."""

    name = "vis.resolve"

    def __init__(self, gbuffer, features, raster: ComputeVisPass, hw_vis: str | None = None,
                 hw_depth: str | None = None, ids: str | None = None):
        self.gbuffer = gbuffer
        self.raster = raster
        self.hw_vis, self.hw_depth = hw_vis, hw_depth
        self.ids = ids  # also write the r32uint draw + 1 texture of that name (the id outputs read it)
        d = {f: 1 for f in features if f in SHADER_FEATURES and f not in RUNTIME_FEATURES}
        self.defines = {**d, **gbuffer.define_dict, "VIS_BUFFER": 1, **({"HW_MERGE": 1} if hw_vis else {}),
                        **({"IDS_OUT": 1} if ids else {})}
        self._group_key = self._group = None
        self.pipeline = MaterialComputePipeline("vis_resolve.wgsl", self.defines, VIS_CELLS_LAYOUT, self.name)

    def add_to(self, graph):
        graph.add_pass(self.name, self.setup, self.execute, kind="compute", prepare=self.prepare)
        return self

    def setup(self, b):
        b.read(self.raster.cells, "storage-read")
        if self.hw_vis:
            b.read(self.hw_vis, "sampled")
            b.read(self.hw_depth, "sampled")
        for name, fmt in self.gbuffer.formats:
            b.write(b.create_texture(name, TextureDesc(fmt)), "storage")
        b.write(b.create_texture(self.gbuffer.depth, TextureDesc(CELLS_DEPTH_FORMAT)), "storage")
        if self.ids:
            b.write(b.create_texture(self.ids, TextureDesc(IDS_FORMAT)), "storage")
        b.shader("vis_resolve.wgsl", self.defines)

    def prepare(self, ctx, _):
        gb = self.gbuffer
        names = {"out_albedo": gb.albedo, "out_normal": gb.normal, "out_material": gb.material,
                 "out_emissive": gb.emissive, "out_ext": gb.ext}
        res = {"vis_cells": ctx.buffer(self.raster.cells), "out_depth": ctx.view(gb.depth),
               **{s: ctx.view(n) for s, n in names.items() if n}}
        if self.hw_vis:
            res.update(hw_vis=ctx.view(self.hw_vis), hw_depth=ctx.view(self.hw_depth))
        if self.ids:
            res["out_vis"] = ctx.view(self.ids)
        return res, ctx.texture(self.gbuffer.depth).size

    def execute(self, ctx, prepared):
        res, size = prepared
        state = ctx.extra
        pipe = self.pipeline.get(ctx, state)
        table = self.raster.batches.buffer  # replaced when the scene's batches change
        if self._group_key is not table:
            self._group = VIS_CELLS_GROUP.bind(ctx.device, {**res, "raster_batches": table}, self.defines,
                                               label=self.name)
            self._group_key = table
        groups = (state.frame_group, state.scene_group, state.textures_group, self._group)
        dispatch_2d(ctx, pipe, groups, size, tile=8)


class DepthAttachmentPass:
    """``src`` (r32float) -> ``target`` (depth32float) by a fullscreen triangle writing frag_depth."""

    name = "depth.attachment"

    def __init__(self, src: str, target: str):
        self.src, self.target = src, target

    def add_to(self, graph):
        graph.add_pass(self.name, self.setup, self.execute, kind="render", prepare=self.prepare)
        return self

    def setup(self, b):
        b.read(self.src, "sampled")
        b.write(b.create_texture(self.target, TextureDesc(DEPTH_FORMAT)), "attachment")
        b.shader("depth_copy.wgsl", {})

    def prepare(self, ctx, _):
        cfg = RenderPipelineConfig(shader="depth_copy.wgsl", fragment_entry="fs_main",
                                   groups=DEPTH_COPY_LAYOUT.groups(), depth_format=DEPTH_FORMAT, depth_write=True,
                                   depth_compare="always", label=self.name)
        group = DEPTH_COPY_GROUP.bind(ctx.device, {"src_depth": ctx.view(self.src)}, label=self.name)
        return ctx.device.pipelines.get(cfg), group

    def execute(self, ctx, prepared):
        pipe, group = prepared
        rp = ctx.begin_render_pass([], ctx.attachment(self.target))
        rp.set_pipeline(pipe)
        rp.set_bind_group(0, group)
        rp.draw(3)
        rp.end()
