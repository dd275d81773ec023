"""Output passes: tonemap (HDR -> display), the G-buffer debug views, and the raster sky.

The tonemap has a fragment variant (any target, sRGB encoded by the target format or by hand) and a
compute variant writing an rgba8unorm storage texture with a hand sRGB encode, used for offscreen
targets on adapters where compute is faster (a fullscreen fragment pass alone costs 0.59 ms on an H100).
"""

from __future__ import annotations

from ...gpu.formats import is_srgb
from ...gpu.pipelines import ALL_STAGES, COMPUTE, Binding, ColorTarget, ComputePipelineConfig, RenderPipelineConfig, defines_tuple
from ..environment.maps import SkyPass
from .common import DEPTH_FORMAT, FRAME_GROUP, HDR_FORMAT, dispatch_2d, draw_fullscreen
from .lighting import gbuffer_group, gbuffer_names

HDR_GROUP = (Binding(0, "texture", ALL_STAGES), Binding(1, "sampler", ALL_STAGES))
HDR_CS_GROUP = HDR_GROUP + (Binding(2, "storage-texture", COMPUTE, format="rgba8unorm", access="write-only"),)


class TonemapPass:
    """HDR -> ``output``. ``compute=True`` needs an rgba8unorm output with STORAGE_BINDING."""

    def __init__(self, device, output_format: str, compute: bool):
        self.device = device
        self.compute = compute
        self.output_format = output_format
        self.defines = {"MANUAL_SRGB": 1} if compute or not is_srgb(output_format) else {}
        if compute:
            self.defines["TONEMAP_CS"] = 1

    def config(self):
        if self.compute:
            return ComputePipelineConfig("tonemap.wgsl", "main", defines_tuple(self.defines), (FRAME_GROUP, HDR_CS_GROUP), label="tonemap")
        return RenderPipelineConfig("tonemap.wgsl", (ColorTarget(self.output_format),), defines=defines_tuple(self.defines),
                                    groups=(FRAME_GROUP, HDR_GROUP), label="tonemap")

    def add_to(self, graph):
        def setup(b):
            b.read("hdr", "sampled")
            b.write("output", "storage" if self.compute else "attachment")
            b.shader("tonemap.wgsl", self.defines)

        graph.add_pass("tonemap", setup, self.execute, kind="compute" if self.compute else "render")

    def execute(self, ctx, _):
        state = ctx.extra
        pipe = self.device.pipelines.get(self.config())
        hdr = ctx.view("hdr")
        if self.compute:
            out = ctx.view("output")
            g1 = state.bind_group(("tonemap-cs", id(hdr), id(out)), HDR_CS_GROUP,
                                  [{"binding": 0, "resource": hdr}, {"binding": 1, "resource": self.device.samplers.linear_clamp},
                                   {"binding": 2, "resource": out}])
            dispatch_2d(ctx, "tonemap", pipe, (state.frame_group(False), g1), ctx.texture("output").size)
            return
        g1 = state.bind_group(("tonemap", id(hdr)), HDR_GROUP, [{"binding": 0, "resource": hdr},
                                                                {"binding": 1, "resource": self.device.samplers.linear_clamp}])
        draw_fullscreen(ctx, "tonemap", pipe, (state.frame_group(False), g1), ctx.attachment("output", load_op="clear"))


class DebugViewPass:
    """A G-buffer debug view straight into ``output`` (lighting is culled while it is shown)."""

    def __init__(self, device, output_format: str, base_defines: dict, emissive: bool):
        self.device = device
        self.output_format = output_format
        self.emissive = emissive
        self.defines = dict(base_defines)
        if emissive:
            self.defines["EMISSIVE_TARGET"] = 1
        if not is_srgb(output_format):
            self.defines["MANUAL_SRGB"] = 1
        self.group = gbuffer_group(emissive)

    def add_to(self, graph):
        def setup(b):
            for n in gbuffer_names(self.emissive):
                b.read(n, "sampled")
            b.write("output", "attachment")
            b.shader("debug_view.wgsl", self.defines)

        graph.add_pass("debug_view", setup, self.execute, kind="render")

    def execute(self, ctx, _):
        state = ctx.extra
        cfg = RenderPipelineConfig("debug_view.wgsl", (ColorTarget(self.output_format),), defines=defines_tuple(self.defines),
                                   groups=(FRAME_GROUP, self.group), label="debug_view")
        pipe = self.device.pipelines.get(cfg)
        views = [ctx.view(n) for n in gbuffer_names(self.emissive)]
        g1 = state.bind_group(("debug",) + tuple(id(v) for v in views), self.group,
                              [{"binding": i, "resource": v} for i, v in enumerate(views)])
        draw_fullscreen(ctx, "debug_view", pipe, (state.frame_group(False), g1), ctx.attachment("output", load_op="clear"))


class SkyRasterPass:
    """The thesis's sky: a fullscreen triangle at the far plane, depth test "equal" against the
    G-buffer depth (reversed-Z: cleared 0 = far), so only empty pixels get sky."""

    def __init__(self, device, env):
        self.device = device
        self.sky = SkyPass(device, env, HDR_FORMAT, DEPTH_FORMAT)

    def add_to(self, graph):
        def setup(b):
            b.read("depth", "attachment-read")
            b.read("env.cube", "sampled")
            b.write("hdr", "attachment")
            b.shader("sky.wgsl", {})

        graph.add_pass("sky", setup, self.execute, kind="render")

    def execute(self, ctx, _):
        state = ctx.extra
        self.sky.update(state.sky_world_from_clip, intensity=state.settings.env_intensity)
        rp = ctx.encoder.begin_render_pass(label="sky", color_attachments=[ctx.attachment("hdr")],
                                           depth_stencil_attachment=ctx.attachment("depth"),
                                           timestamp_writes=ctx.timestamp_writes())
        self.sky.draw(rp)
        rp.end()
