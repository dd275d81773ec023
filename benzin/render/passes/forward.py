"""Forward opaque pass: the opaque batches shaded in their fragment shader straight into the HDR target.

The geometry mode "forward" (render/forward_mode.py says when a frame runs it): one render pass instead of
the G-buffer's raster, its four target writes and the deferred lighting pass's reads. It is the BLEND pass's
machinery (passes/transparent.py: forward.wgsl, the same material evaluation, BRDF, clustered lights and
shadows) with OPAQUE (alpha 1, the coverage the deferred path writes), depth test and writes, and the
batches recorded once into a render bundle as the G-buffer pass records them. Empty pixels keep the clear:
the frame's pre-exposed background, alpha 0 (the sky pass then draws the environment there). On a CPU
adapter (llvmpipe) this is cheaper because every target write and read is a memory pass of its own there;
the shading differs from the deferred path only by the G-buffer's quantisation (8-bit albedo and material,
16-bit normals), which this path never does.
"""

from __future__ import annotations

from ...gpu.pipelines import defines_tuple
from ..bindings import DEPTH_FORMAT, FORWARD_LAYOUT
from ..graph import TextureDesc
from .common import SceneDraws, scene_draw_config
from .transparent import TransparentPass


class ForwardOpaquePass(TransparentPass):
    """The opaque batches -> ``target`` (HDR, created here) and ``depth`` (created here), shaded forward."""

    name = "forward"
    depth_write = True

    def __init__(self, permutations, lights=None, env=None, target="hdr", depth="depth", lut=None, clusters=None,
                 light_loop: str = "compacted", shadows=None, sheen=None, *, hdr_format: str):
        super().__init__(permutations, lights, env, target, depth, lut, clusters=clusters, light_loop=light_loop,
                         shadows=shadows, sheen=sheen, hdr_format=hdr_format)
        self.defines["OPAQUE"] = 1
        self.draws = SceneDraws("forward", (hdr_format,), DEPTH_FORMAT, self.config, fetch=True)

    @property
    def bundle_recordings(self) -> int:
        return self.draws.recordings

    def setup(self, b):
        b.create_texture(self.target, TextureDesc(self.hdr_format, clear=(0, 0, 0, 0)))  # cleared to the background
        b.create_texture(self.depth, TextureDesc(DEPTH_FORMAT, clear=(0.0,)))
        super().setup(b)

    def config(self, batch, texture_layout):
        defines = defines_tuple(self.batch_defines(batch.features))
        return scene_draw_config(batch, texture_layout, "forward.wgsl", (self.hdr_format,), defines, "forward",
                                 layout=FORWARD_LAYOUT)

    def execute(self, ctx, lights_env):
        state = ctx.extra
        groups = (state.frame_group, state.scene_group, state.textures_group, lights_env)
        color = ctx.attachment(self.target)
        if color["load_op"] == "clear":  # empty pixels: the background (pre-exposed, as the lighting pass writes)
            color["clear_value"] = (*state.background, 0.0)
        self.draws.execute(ctx, state, groups, [color], ctx.attachment(self.depth))
