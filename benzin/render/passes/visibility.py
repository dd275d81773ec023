"""Visibility-buffer G-buffer: raster resolves only (draw, triangle) + depth; compute rebuilds the rest.

On GPUs where raster units are a small part of the chip (the H100: 2 of 66 TPCs) the G-buffer pass is
bound by the bytes its fragment shader writes per pixel. Here the raster pass writes 8 bytes (rg32uint
ids) + depth with a trivial fragment shader, and ``vis.resolve`` — a compute kernel on the whole chip —
re-fetches each pixel's triangle, finds perspective-correct barycentrics and their screen derivatives
from the pixel's camera ray and its neighbours', evaluates the material with the same WGSL as the
fragment path (``geometry_material.wgsl``) and writes the same G-buffer names the lighting reads:

  gb.albedo rgba16float (linear base colour, occlusion), gb.normal rgba16float (oct in xy, or xyz),
  gb.material rgba8unorm, gb.emissive rgba16float (storage-capable formats, unlike rgba8unorm-srgb /
  rg16float / rg11b10ufloat).
"""

from __future__ import annotations

from ...gpu.pipelines import COMPUTE, Binding, ColorTarget, ComputePipelineConfig, RenderPipelineConfig, defines_tuple
from ...scene.model import FEATURE_ALPHA_MASK, FEATURE_DOUBLE_SIDED, FEATURE_UNLIT
from ..graph import TextureDesc
from .common import DEPTH_FORMAT, FRAME_GROUP, SCENE_GROUP, dispatch_2d
from .gbuffer import SHADER_FEATURES, GBufferPass

VIS_FORMAT = "rg32uint"
ALBEDO_FORMAT = "rgba16float"
NORMAL_FORMAT = "rgba16float"
MATERIAL_FORMAT = "rgba8unorm"
EMISSIVE_FORMAT = "rgba16float"
# Features the resolve's UBER kernel decides per material at run time (or, for MASK, the raster pass did).
RUNTIME_FEATURES = {FEATURE_ALPHA_MASK, FEATURE_DOUBLE_SIDED, FEATURE_UNLIT}
# Features that change the vis pass's own shader: only the alpha test.
MASK_FEATURES = ("ALPHA_MASK", "BASE_COLOR_MAP", "VERTEX_COLOR", "TEXTURE_TRANSFORM", "UV1")


def output_group(emissive: bool):
    g = [Binding(0, "uint-texture", COMPUTE),
         Binding(1, "storage-texture", COMPUTE, format=ALBEDO_FORMAT),
         Binding(2, "storage-texture", COMPUTE, format=NORMAL_FORMAT),
         Binding(3, "storage-texture", COMPUTE, format=MATERIAL_FORMAT)]
    if emissive:
        g.append(Binding(4, "storage-texture", COMPUTE, format=EMISSIVE_FORMAT))
    return tuple(g)


def gbuffer_names(emissive: bool):
    return ["gb.albedo", "gb.normal", "gb.material"] + (["gb.emissive"] if emissive else [])


class VisibilityPass(GBufferPass):
    """The raster half: one render bundle of non-indexed draws over the index buffer."""

    def __init__(self, device):
        super().__init__(device, "xyz16f", emissive=False)
        self.formats = [VIS_FORMAT]
        self.defines = {}

    def add_to(self, graph, permutations):
        def setup(b):
            b.create_texture("vis", TextureDesc(VIS_FORMAT, clear=(0, 0, 0, 0)))
            b.create_texture("depth", TextureDesc(DEPTH_FORMAT, clear=(0.0,)))
            b.write("vis", "attachment")
            b.write("depth", "attachment")
            for perm in {self._mask_defines(p) for p in permutations}:
                b.shader("vis.wgsl", dict(perm))
            return ["vis"]

        graph.add_pass("vis.raster", setup, self.execute, kind="render")

    @staticmethod
    def _mask_defines(features) -> tuple:
        if FEATURE_ALPHA_MASK not in features:
            return ()
        return tuple(sorted((f, "1") for f in features if f in MASK_FEATURES))

    def pipeline_config(self, batch, texture_layout):
        return RenderPipelineConfig(
            shader="vis.wgsl", targets=(ColorTarget(VIS_FORMAT),), vertex_entry="vs_vis", fragment_entry="fs_vis",
            defines=self._mask_defines(batch.features), groups=(FRAME_GROUP, SCENE_GROUP, texture_layout),
            cull_mode="none" if FEATURE_DOUBLE_SIDED in batch.features else "back",
            front_face="cw" if batch.mirrored else "ccw", depth_format=DEPTH_FORMAT, depth_write=True,
            depth_compare="greater", label="vis.raster")

    def draw(self, enc, batch):
        # Non-indexed: vertex_index walks the index buffer (the shader fetches indices itself).
        enc.draw(batch.index_count, batch.count, batch.first_index, batch.first_draw)


class ResolvePass:
    """The compute half: visibility -> G-buffer, one UBER permutation for the scene's materials."""

    def __init__(self, device, normal_oct: bool, emissive: bool, features):
        self.device = device
        self.emissive = emissive
        d = {f: 1 for f in features if f in SHADER_FEATURES and f not in RUNTIME_FEATURES}
        if normal_oct:
            d["NORMAL_OCT"] = 1
        if emissive:
            d["EMISSIVE_TARGET"] = 1
        self.defines = d
        self.group3 = output_group(emissive)

    def add_to(self, graph):
        def setup(b):
            b.read("vis", "sampled")
            fmts = [ALBEDO_FORMAT, NORMAL_FORMAT, MATERIAL_FORMAT] + ([EMISSIVE_FORMAT] if self.emissive else [])
            for name, fmt in zip(gbuffer_names(self.emissive), fmts):
                b.create_texture(name, TextureDesc(fmt))
                b.write(name, "storage")
            b.shader("vis_resolve.wgsl", self.defines)

        graph.add_pass("vis.resolve", setup, self.execute, kind="compute")

    def execute(self, ctx, _):
        state = ctx.extra
        descriptors = state.scene.materials.descriptors
        cfg = ComputePipelineConfig("vis_resolve.wgsl", "main", defines_tuple(self.defines),
                                    (FRAME_GROUP, SCENE_GROUP, descriptors.layout, self.group3), label="vis.resolve")
        pipe = self.device.pipelines.get(cfg)
        views = [ctx.view("vis")] + [ctx.view(n) for n in gbuffer_names(self.emissive)]
        g3 = state.bind_group(("resolve",) + tuple(id(v) for v in views), self.group3,
                              [{"binding": i, "resource": v} for i, v in enumerate(views)])
        groups = (state.frame_group(False), state.scene_group(), descriptors.bind_group, g3)
        dispatch_2d(ctx, "vis.resolve", pipe, groups, ctx.texture("vis").size, tile=8)
