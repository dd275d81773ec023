"""Deferred lighting: a compute kernel with tiled light culling, or the thesis's fullscreen triangle.

Both read the same G-buffer and share ``lighting_common.wgsl``; the compute variant also shades the
sky/background of empty pixels (so no separate raster sky pass runs on that path).
"""

from __future__ import annotations

from ...gpu.pipelines import ALL_STAGES, COMPUTE, Binding, ColorTarget, ComputePipelineConfig, RenderPipelineConfig, defines_tuple
from ..graph import TextureDesc
from .common import FRAME_ENV_GROUP, FRAME_GROUP, HDR_FORMAT, dispatch_2d, draw_fullscreen, lights_env_bind_group


def gbuffer_group(emissive: bool):
    g = [Binding(0, "unfilterable-texture", ALL_STAGES), Binding(1, "unfilterable-texture", ALL_STAGES),
         Binding(2, "unfilterable-texture", ALL_STAGES), Binding(3, "unfilterable-texture", ALL_STAGES)]
    if emissive:
        g.append(Binding(4, "unfilterable-texture", ALL_STAGES))
    return tuple(g)


def lights_env_group(lights: bool, env: bool):
    g = []
    if lights:
        g.append(Binding(0, "read-only-storage", ALL_STAGES))
    if env:
        g += [Binding(1, "texture", ALL_STAGES, view_dimension="cube"), Binding(2, "sampler", ALL_STAGES)]
    return tuple(g)


OUTPUT_GROUP = (Binding(0, "storage-texture", COMPUTE, format=HDR_FORMAT, access="write-only"),)


def gbuffer_names(emissive: bool):
    names = ["gb.albedo", "gb.normal", "gb.material", "depth"]
    return names + ["gb.emissive"] if emissive else names


class LightingPass:
    def __init__(self, device, mode: str, base_defines: dict, emissive: bool, lights: bool, env: bool):
        self.device = device
        self.mode = mode  # "compute" | "fragment"
        self.emissive, self.lights, self.env = emissive, lights, env
        d = dict(base_defines)
        if lights:
            d["LIGHTS"] = 1
        if env:
            d["ENV"] = 1
        if emissive:
            d["EMISSIVE_TARGET"] = 1
        self.defines = d
        self.groups = [FRAME_ENV_GROUP if env else FRAME_GROUP, gbuffer_group(emissive)]
        extra = lights_env_group(lights, env)
        self.groups.append(extra)
        if mode == "compute":
            self.groups.append(OUTPUT_GROUP)
        self.groups = tuple(self.groups)

    @property
    def shader(self):
        return "lighting_cs.wgsl" if self.mode == "compute" else "lighting_fs.wgsl"

    def config(self):
        if self.mode == "compute":
            return ComputePipelineConfig(shader=self.shader, entry="main", defines=defines_tuple(self.defines), groups=self.groups, label="lighting")
        return RenderPipelineConfig(shader=self.shader, targets=(ColorTarget(HDR_FORMAT),), defines=defines_tuple(self.defines),
                                    groups=self.groups, label="lighting")

    def add_to(self, graph):
        def setup(b):
            for n in gbuffer_names(self.emissive):
                b.read(n, "sampled")
            if self.lights:
                b.read("lights", "storage-buffer")
            if self.env:
                b.read("env.specular", "sampled")
            b.create_texture("hdr", TextureDesc(HDR_FORMAT, clear=(0, 0, 0, 1)))
            b.write("hdr", "storage" if self.mode == "compute" else "attachment")
            b.shader(self.shader, self.defines)
            return None

        graph.add_pass("lighting", setup, self.execute, kind=self.mode if self.mode == "compute" else "render")

    def _bind_groups(self, ctx, state):
        views = [ctx.view(n) for n in gbuffer_names(self.emissive)]
        gb = state.bind_group(("gb", self.emissive) + tuple(id(v) for v in views), self.groups[1],
                              [{"binding": i, "resource": v} for i, v in enumerate(views)])
        groups = [state.frame_group(self.env), gb,
                  lights_env_bind_group(ctx, state, self.groups[2], "lighting", self.lights, self.env)]
        if self.mode == "compute":
            out = ctx.view("hdr")
            groups.append(state.bind_group(("hdr-out", id(out)), OUTPUT_GROUP, [{"binding": 0, "resource": out}]))
        return groups

    def execute(self, ctx, _data):
        state = ctx.extra
        pipe = self.device.pipelines.get(self.config())
        groups = self._bind_groups(ctx, state)
        if self.mode == "compute":
            dispatch_2d(ctx, "lighting", pipe, groups, ctx.texture("hdr").size)
        else:
            draw_fullscreen(ctx, "lighting", pipe, groups, ctx.attachment("hdr"))
