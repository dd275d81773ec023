"""The depth output: the depth buffer -> ``depth.linear`` (r32float distance along the camera axis).

A depth32float texture cannot be copied to a buffer on wgpu's GL backend, and reversed-Z depth is
not what users want anyway, so one small compute pass writes the metric depth into a plain
texture any read-back can take. It exists in the plan only when a depth or range output is asked for.
"""

from __future__ import annotations

from ...gpu.pipelines import ComputePipelineConfig
from ..bindings import DEPTH_LINEAR_FORMAT, DEPTH_LINEAR_GROUP, DEPTH_LINEAR_LAYOUT
from ..graph import TextureDesc
from .common import dispatch_2d


class DepthOutputPass:
    """``depth`` (reversed-Z depth buffer) -> ``target`` (r32float, +inf for background)."""

    name = "depth.linear"

    def __init__(self, depth: str, target: str):
        self.depth, self.target = depth, target

    def add_to(self, graph):
        graph.add_pass(self.name, self.setup, self.execute, kind="compute", prepare=self.prepare)
        return self

    def setup(self, b):
        b.read(self.depth, "sampled")
        b.write(b.create_texture(self.target, TextureDesc(DEPTH_LINEAR_FORMAT)), "storage")
        b.shader("depth_linear.wgsl", {})

    def prepare(self, ctx, _):
        pipe = ctx.device.pipelines.get(ComputePipelineConfig("depth_linear.wgsl", "main", (),
                                                              DEPTH_LINEAR_LAYOUT.groups(), label="depth.linear"))
        io = DEPTH_LINEAR_GROUP.bind(ctx.device, {"depth": ctx.view(self.depth), "out_depth": ctx.view(self.target)},
                                     label="depth.linear")
        return pipe, [ctx.extra.frame_group, io], ctx.texture(self.target).size

    def execute(self, ctx, prepared):
        pipe, groups, size = prepared
        dispatch_2d(ctx, pipe, groups, size, tile=8)
