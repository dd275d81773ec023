"""The raster sky: the environment behind the scene, for the fragment lighting path.

A fullscreen triangle at the far plane (reversed-Z: clip z = 0) with depth compare "equal" against
a depth buffer cleared to 0 and no depth writes, so only pixels no geometry covered get sky. The
colour is ``sky_radiance`` of common_sky.wgsl, the very function the compute lighting kernel calls
for its empty pixels: the same cube (the radiance cube, mip 0), the same ``Frame.env_intensity``
(settings x Environment.intensity), the same ray through the pixel.
"""

from __future__ import annotations

from ...gpu.pipelines import ColorTarget, RenderPipelineConfig, defines_tuple
from ..bindings import DEPTH_FORMAT, SKY_GROUP, SKY_LAYOUT
from ..hdr_format import hdr_defines
from .common import draw_fullscreen


def sky_pipeline_config(hdr_format: str, depth_format: str = DEPTH_FORMAT, display=None) -> RenderPipelineConfig:
    """Into the HDR target, or with ``display`` (passes/forward.py ForwardDisplay) into its display target."""
    defines = hdr_defines(hdr_format) if display is None else {**hdr_defines(hdr_format), **display.defines()}
    target = hdr_format if display is None else display.format
    return RenderPipelineConfig(shader="sky.wgsl", targets=(ColorTarget(target),), groups=SKY_LAYOUT.groups(),
                                defines=defines_tuple(defines),
                                depth_format=depth_format, depth_write=False, depth_compare="equal", label="sky")


def sky_group(device, env_view):
    """The sky's own group: the environment cube (a cube view) and its sampler."""
    return SKY_GROUP.bind(device, {"sky_cube": env_view, "env_sampler": device.samplers.linear_clamp}, label="sky")


class SkyPass:
    """``env`` (a cube) -> ``target`` (HDR) where ``depth`` still holds the clear value."""

    name = "sky"

    def __init__(self, env: str, target: str = "hdr", depth: str = "depth", *, hdr_format: str):
        self.env, self.target, self.depth, self.hdr_format = env, target, depth, hdr_format

    def add_to(self, graph):
        graph.add_pass(self.name, self.setup, self.execute, kind="render", prepare=self.prepare)
        return self

    def setup(self, b):
        b.read(self.depth, "attachment-read")
        b.read(self.env, "sampled")
        b.write(self.target, "attachment")
        b.shader("sky.wgsl", hdr_defines(self.hdr_format))

    def prepare(self, ctx, _):
        pipe = ctx.device.pipelines.get(sky_pipeline_config(self.hdr_format, DEPTH_FORMAT))
        return pipe, [ctx.extra.frame_group, sky_group(ctx.device, ctx.view(self.env))]

    def execute(self, ctx, prepared):
        pipe, groups = prepared
        draw_fullscreen(ctx, pipe, groups, ctx.attachment(self.target), ctx.attachment(self.depth))
