"""G-buffer debug views (albedo, normal, roughness, depth...) straight into a display target.

Reads only the G-buffer, so while a debug view is shown the lighting and everything after it are
not in the plan.
"""

from __future__ import annotations

from ..bindings import DEBUG_VIEW_LAYOUT
from .common import GBufferView


class DebugViewPass:
    """``gbuffer`` -> ``target`` (the mode comes from Frame.view_mode)."""

    name = "debug_view"

    def __init__(self, gbuffer, target: str, target_format: str):
        self.view = GBufferView(self.name, "debug_view.wgsl", DEBUG_VIEW_LAYOUT, gbuffer, target, target_format,
                                gbuffer.define_dict)
        self.defines = self.view.defines

    def add_to(self, graph):
        self.view.add_to(graph)
        return self
