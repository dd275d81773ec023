"""Geometry pass -> G-buffer, recorded once into a render bundle.

Per frame this pass costs a begin/execute_bundles/end regardless of the number of draws: the bundle is
re-recorded only when the batches, the bind groups or the permutation set change. Transforms and
material edits reach the GPU as buffer writes, which bundles see without re-recording.

G-buffer layout (bytes per pixel with the default oct16f normals: 4 + 4 + 4 + 4 depth = 16, +4 with
emission):
  gb.albedo   rgba8unorm-srgb  base colour (sRGB-encoded), occlusion in alpha
  gb.normal   rg16float        octahedral world normal (or rgba16float xyz / rg8unorm oct: the knob)
  gb.material rgba8unorm       roughness, metallic, unlit flag, coverage
  gb.emissive rg11b10ufloat    linear HDR emission (only when a material emits; rgba16float where
                               rg11b10ufloat is not renderable)
  depth       depth32float     reversed-Z (1 near, 0 far), cleared to 0, compare "greater"
"""

from __future__ import annotations

from ...gpu.pipelines import ColorTarget, RenderPipelineConfig, defines_tuple
from ...scene.model import FEATURE_DOUBLE_SIDED
from ..graph import TextureDesc
from .common import DEPTH_FORMAT, FRAME_GROUP, GBUFFER_ALBEDO, GBUFFER_MATERIAL, SCENE_GROUP, emissive_format
from ..settings import NORMAL_ENCODINGS

# Material features that change the G-buffer shader (others, e.g. DOUBLE_SIDED, change pipeline state too).
SHADER_FEATURES = ("BASE_COLOR_MAP", "METAL_ROUGH_MAP", "NORMAL_MAP", "TANGENTS", "OCCLUSION_MAP", "EMISSIVE",
                   "ALPHA_MASK", "VERTEX_COLOR", "TEXTURE_TRANSFORM", "UV1", "DOUBLE_SIDED", "UNLIT")


def gbuffer_formats(normal_encoding: str, emissive_fmt: str | None):
    fmts = [GBUFFER_ALBEDO, NORMAL_ENCODINGS[normal_encoding][0], GBUFFER_MATERIAL]
    if emissive_fmt:
        fmts.append(emissive_fmt)
    return fmts


def pass_defines(normal_encoding: str, emissive: bool) -> dict:
    d = dict(NORMAL_ENCODINGS[normal_encoding][1])
    if emissive:
        d["EMISSIVE_TARGET"] = 1
    return d


def batch_pipeline_config(batch, formats, base_defines, texture_layout):
    defines = dict(base_defines)
    for f in batch.features:
        if f in SHADER_FEATURES:
            defines[f] = 1
    double = FEATURE_DOUBLE_SIDED in batch.features
    return RenderPipelineConfig(
        shader="gbuffer.wgsl", targets=tuple(ColorTarget(f) for f in formats), defines=defines_tuple(defines),
        groups=(FRAME_GROUP, SCENE_GROUP, texture_layout), cull_mode="none" if double else "back",
        front_face="cw" if batch.mirrored else "ccw", depth_format=DEPTH_FORMAT, depth_write=True,
        depth_compare="greater", label="gbuffer",
    )


class GBufferPass:
    def __init__(self, device, normal_encoding: str, emissive: bool):
        self.device = device
        self.formats = gbuffer_formats(normal_encoding, emissive_format(device) if emissive else None)
        self.defines = pass_defines(normal_encoding, emissive)
        self.emissive = emissive
        self._bundle = None
        self._bundle_key = None
        self.bundle_recordings = 0

    def add_to(self, graph, permutations):
        def setup(b):
            b.create_texture("gb.albedo", TextureDesc(GBUFFER_ALBEDO, clear=(0, 0, 0, 0)))
            b.create_texture("gb.normal", TextureDesc(self.formats[1], clear=(0, 0, 0, 0)))
            b.create_texture("gb.material", TextureDesc(GBUFFER_MATERIAL, clear=(0, 0, 0, 0)))
            b.create_texture("depth", TextureDesc(DEPTH_FORMAT, clear=(0.0,)))
            names = ["gb.albedo", "gb.normal", "gb.material"]
            if self.emissive:
                b.create_texture("gb.emissive", TextureDesc(self.formats[3], clear=(0, 0, 0, 0)))
                names.append("gb.emissive")
            for n in names + ["depth"]:
                b.write(n, "attachment")
            for perm in permutations:
                b.shader("gbuffer.wgsl", {**self.defines, **{f: 1 for f in perm if f in SHADER_FEATURES}})
            return names

        graph.add_pass("gbuffer", setup, self.execute, kind="render")

    def pipeline_config(self, batch, texture_layout):
        return batch_pipeline_config(batch, self.formats, self.defines, texture_layout)

    def draw(self, enc, batch):
        enc.draw_indexed(batch.index_count, batch.count, batch.first_index, batch.base_vertex, batch.first_draw)

    def _record_bundle(self, state):
        scene = state.scene
        descriptors = scene.materials.descriptors
        tex_layout = descriptors.layout
        groups = (state.frame_group(False), state.scene_group(), descriptors.bind_group)
        key = (scene.structure_version, tuple(id(g) for g in groups), id(scene.geometry.indices.wgpu))
        if key == self._bundle_key:
            return self._bundle
        enc = self.device.wgpu.create_render_bundle_encoder(
            label="gbuffer bundle", color_formats=self.formats, depth_stencil_format=DEPTH_FORMAT, sample_count=1)
        for i, g in enumerate(groups):
            enc.set_bind_group(i, g)
        enc.set_index_buffer(scene.geometry.indices.wgpu, "uint32")
        current = None
        for batch in scene.opaque_batches():
            pipe = self.device.pipelines.get(self.pipeline_config(batch, tex_layout))
            if pipe is not current:
                enc.set_pipeline(pipe)
                current = pipe
            self.draw(enc, batch)
        with self.device.guard("record gbuffer bundle"):
            self._bundle = enc.finish()
        self._bundle_key = key
        self.bundle_recordings += 1
        return self._bundle

    def execute(self, ctx, names):
        state = ctx.extra
        bundle = self._record_bundle(state)
        rp = ctx.encoder.begin_render_pass(
            label=ctx.pass_name,
            color_attachments=[ctx.attachment(n) for n in names],
            depth_stencil_attachment=ctx.attachment("depth"),
            timestamp_writes=ctx.timestamp_writes(),
        )
        rp.execute_bundles([bundle])
        rp.end()
