"""G-buffer debug views (albedo, normal, roughness, depth...) straight into a display target.

Reads only the G-buffer, so while a debug view is shown the lighting and everything after it are
not in the plan.
"""

from __future__ import annotations

from ...gpu.formats import is_srgb
from ...gpu.pipelines import ColorTarget, RenderPipelineConfig, defines_tuple
from ..bindings import DEBUG_VIEW_LAYOUT, GBUFFER_GROUP
from .common import draw_fullscreen


class DebugViewPass:
    """``gbuffer`` -> ``target`` (the mode comes from Frame.view_mode)."""

    name = "debug_view"

    def __init__(self, gbuffer, target: str, target_format: str):
        self.gbuffer, self.target, self.target_format = gbuffer, target, target_format
        self.defines = gbuffer.define_dict
        if not is_srgb(target_format):
            self.defines["MANUAL_SRGB"] = 1

    def add_to(self, graph):
        graph.add_pass(self.name, self.setup, self.execute, kind="render", prepare=self.prepare)
        return self

    def setup(self, b):
        for n in self.gbuffer.reads():
            b.read(n, "sampled")
        b.write(self.target, "attachment")
        b.shader("debug_view.wgsl", self.defines)

    def prepare(self, ctx, _):
        cfg = RenderPipelineConfig("debug_view.wgsl", (ColorTarget(self.target_format),),
                                   defines=defines_tuple(self.defines), groups=DEBUG_VIEW_LAYOUT.groups(self.defines),
                                   label="debug_view")
        gb = GBUFFER_GROUP.bind(ctx.device, self.gbuffer.resources(ctx), self.defines, label="debug_view gbuffer")
        return ctx.device.pipelines.get(cfg), [ctx.extra.frame_group, gb]

    def execute(self, ctx, prepared):
        pipe, groups = prepared
        draw_fullscreen(ctx, pipe, groups, ctx.attachment(self.target, load_op="clear"))
