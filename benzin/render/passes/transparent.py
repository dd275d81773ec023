"""Transparent pass: BLEND materials forward-shaded over the lit HDR image, sorted back to front.

Sorting is per batch (by its first instance's world-space centre) every frame; the draw calls are
recorded directly (transparent surfaces are few, and their order changes with the camera).
"""

from __future__ import annotations

from ...gpu.pipelines import ALL_STAGES, Binding, ColorTarget, RenderPipelineConfig, defines_tuple
from ...scene.model import FEATURE_DOUBLE_SIDED
from .common import DEPTH_FORMAT, FRAME_GROUP, HDR_FORMAT, SCENE_GROUP, lights_env_bind_group
from .gbuffer import SHADER_FEATURES


def forward_group(lights: bool, env: bool):
    g = []
    if lights:
        g.append(Binding(0, "read-only-storage", ALL_STAGES))
    if env:
        g += [Binding(1, "texture", ALL_STAGES, view_dimension="cube"), Binding(2, "sampler", ALL_STAGES),
              Binding(3, "uniform", ALL_STAGES)]
    return tuple(g)


class TransparentPass:
    def __init__(self, device, lights: bool, env: bool):
        self.device = device
        self.lights, self.env = lights, env
        self.defines = {}
        if lights:
            self.defines["LIGHTS"] = 1
        if env:
            self.defines["ENV"] = 1
        self.group3 = forward_group(lights, env)

    def config(self, batch, texture_layout):
        defines = dict(self.defines)
        defines.update({f: 1 for f in batch.features if f in SHADER_FEATURES})
        double = FEATURE_DOUBLE_SIDED in batch.features
        return RenderPipelineConfig(
            shader="forward.wgsl", targets=(ColorTarget(HDR_FORMAT, blend="alpha"),), defines=defines_tuple(defines),
            groups=(FRAME_GROUP, SCENE_GROUP, texture_layout, self.group3), cull_mode="none" if double else "back",
            front_face="cw" if batch.mirrored else "ccw", depth_format=DEPTH_FORMAT, depth_write=False,
            depth_compare="greater", label="transparent")

    def add_to(self, graph, permutations):
        def setup(b):
            b.read("depth", "attachment-read")
            if self.lights:
                b.read("lights", "storage-buffer")
            if self.env:
                b.read("env.specular", "sampled")
            b.write("hdr", "attachment")
            for perm in permutations:
                b.shader("forward.wgsl", {**self.defines, **{f: 1 for f in perm if f in SHADER_FEATURES}})

        graph.add_pass("transparent", setup, self.execute, kind="render")

    def execute(self, ctx, _):
        state = ctx.extra
        scene = state.scene
        descriptors = scene.materials.descriptors
        g3 = lights_env_bind_group(ctx, state, self.group3, "forward", self.lights, self.env, with_sh=True)
        rp = ctx.encoder.begin_render_pass(label="transparent", color_attachments=[ctx.attachment("hdr")],
                                           depth_stencil_attachment=ctx.attachment("depth"),
                                           timestamp_writes=ctx.timestamp_writes())
        for i, g in enumerate((state.frame_group(False), state.scene_group(), descriptors.bind_group, g3)):
            rp.set_bind_group(i, g)
        rp.set_index_buffer(scene.geometry.indices.wgpu, "uint32")
        layout = descriptors.layout
        for batch in scene.blend_batches_sorted(state.transforms, state.camera_position):
            rp.set_pipeline(self.device.pipelines.get(self.config(batch, layout)))
            rp.draw_indexed(batch.index_count, batch.count, batch.first_index, batch.base_vertex, batch.first_draw)
        rp.end()
