"""Visibility-buffer G-buffer: raster resolves only (draw, triangle) + depth; compute rebuilds the rest.

On GPUs where raster units are a small part of the chip (the H100: 2 of 66 TPCs) the G-buffer pass is
bound by the bytes its fragment shader writes per pixel. Here the raster pass writes 8 bytes (rg32uint
ids) + depth with a trivial fragment shader, and ``vis.resolve`` — a compute kernel on the whole chip —
re-fetches each pixel's triangle, finds perspective-correct barycentrics and their screen derivatives
from the pixel's camera ray and its neighbours', evaluates the material with the same WGSL as the
fragment path (``geometry_material.wgsl``) and writes the G-buffer the lighting reads
(``bindings.visibility_gbuffer``: storage-capable formats).
"""

from __future__ import annotations

from ...scene.model import FEATURE_ALPHA_MASK, FEATURE_DOUBLE_SIDED, FEATURE_UNLIT
from ..bindings import DEPTH_FORMAT, VIS_FORMAT, VIS_RESOLVE_GROUP, VIS_RESOLVE_LAYOUT
from ..extraction.orm_pack import FEATURE_OCCLUSION_IN_MR
from ..graph import TextureDesc
from .common import MaterialComputePipeline, SceneDraws, dispatch_2d, scene_draw_config
from .gbuffer import SHADER_FEATURES

# Features the resolve's UBER kernel decides per material at run time (or, for MASK, the raster pass did);
# OCCLUSION_IN_MR holds for some materials only, so the UBER kernel samples the occlusion slot (whose id is the
# merged texture where one was made: the same values).
RUNTIME_FEATURES = {FEATURE_ALPHA_MASK, FEATURE_DOUBLE_SIDED, FEATURE_UNLIT, FEATURE_OCCLUSION_IN_MR}
# Features that change the vis pass's own shader: only the alpha test.
MASK_FEATURES = ("ALPHA_MASK", "BASE_COLOR_MAP", "VERTEX_COLOR", "TEXTURE_TRANSFORM", "UV1", "SAMPLER_STATE")


def mask_defines(features) -> tuple:
    if FEATURE_ALPHA_MASK not in features:
        return ()
    return tuple(sorted((f, "1") for f in features if f in MASK_FEATURES))


def draw_non_indexed(encoder, batch):
    # Non-indexed: vertex_index walks the index buffer (the shader fetches indices itself).
    encoder.draw(batch.index_count, batch.count, batch.first_index, batch.first_draw)


class VisibilityPass:
    """The raster half: one render bundle of non-indexed draws over the index buffer -> ``vis`` + depth."""

    name = "vis.raster"

    def __init__(self, permutations, vis: str = "vis", depth: str = "depth", select=None, name: str = "vis.raster"):
        self.permutations = permutations
        self.vis, self.depth = vis, depth
        self.name = name
        self.draws = SceneDraws(name, [VIS_FORMAT], DEPTH_FORMAT, self.pipeline_config, draw_non_indexed, select)

    def add_to(self, graph):
        graph.add_pass(self.name, self.setup, self.execute, kind="render")
        return self

    def setup(self, b):
        b.write(b.create_texture(self.vis, TextureDesc(VIS_FORMAT, clear=(0, 0, 0, 0))), "attachment")
        b.write(b.create_texture(self.depth, TextureDesc(DEPTH_FORMAT, clear=(0.0,))), "attachment")
        for perm in sorted({mask_defines(p) for p in self.permutations}):
            b.shader("vis.wgsl", dict(perm))

    def pipeline_config(self, batch, texture_layout):
        return scene_draw_config(batch, texture_layout, "vis.wgsl", [VIS_FORMAT], mask_defines(batch.features),
                                 "vis.raster", vertex_entry="vs_vis", fragment_entry="fs_vis")

    def execute(self, ctx, _):
        state = ctx.extra
        groups = (state.frame_group, state.scene_group, state.textures_group)
        self.draws.execute(ctx, state, groups, [ctx.attachment(self.vis)], ctx.attachment(self.depth))


class ResolvePass:
    """The compute half: ``vis`` -> ``gbuffer``, one UBER permutation for the scene's materials."""

    name = "vis.resolve"

    def __init__(self, gbuffer, features, vis: str = "vis"):
        self.gbuffer = gbuffer
        self.vis = vis
        d = {f: 1 for f in features if f in SHADER_FEATURES and f not in RUNTIME_FEATURES}
        self.defines = {**d, **gbuffer.define_dict}
        self.pipeline = MaterialComputePipeline("vis_resolve.wgsl", self.defines, VIS_RESOLVE_LAYOUT, self.name)

    def add_to(self, graph):
        graph.add_pass(self.name, self.setup, self.execute, kind="compute", prepare=self.prepare)
        return self

    def setup(self, b):
        b.read(self.vis, "sampled")
        for name, fmt in self.gbuffer.formats:
            b.write(b.create_texture(name, TextureDesc(fmt)), "storage")
        b.shader("vis_resolve.wgsl", self.defines)

    def prepare(self, ctx, _):
        gb = self.gbuffer
        names = {"out_albedo": gb.albedo, "out_normal": gb.normal, "out_material": gb.material,
                 "out_emissive": gb.emissive, "out_ext": gb.ext}
        res = {"vis": ctx.view(self.vis), **{s: ctx.view(n) for s, n in names.items() if n}}
        return VIS_RESOLVE_GROUP.bind(ctx.device, res, self.defines, label="vis.resolve"), ctx.texture(self.vis).size

    def execute(self, ctx, prepared):
        outputs, size = prepared
        state = ctx.extra
        pipe = self.pipeline.get(ctx, state)
        groups = (state.frame_group, state.scene_group, state.textures_group, outputs)
        dispatch_2d(ctx, pipe, groups, size, tile=8)
