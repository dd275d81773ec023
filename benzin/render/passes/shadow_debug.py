"""Shadow debug views: ``cascades`` (each pixel tinted by the sun cascade that shadows it, darkened
where it is in shadow; local-light shadows darken too) and ``shadow_atlas`` (the atlas's depth, near
the light white, with every tile outlined in its light's colour). ``RenderSettings.view`` picks them.
"""

from __future__ import annotations

from ..bindings import LIGHTS_ENV_GROUP, SHADOW_DEBUG_LAYOUT
from .common import GBufferView
from .lighting import declare_lights_env, lights_env_defines, lights_env_resources

SHADOW_DEBUG_VIEWS = ("cascades", "shadow_atlas")


class ShadowDebugPass:
    """``gbuffer`` + ``shadows`` (ShadowInputs or None) -> ``target``."""

    name = "shadow_debug"

    def __init__(self, view: str, gbuffer, shadows, target: str, target_format: str):
        defines = {**gbuffer.define_dict, **lights_env_defines(False, False, shadows=shadows),
                   "ATLAS_VIEW" if view == "shadow_atlas" else "CASCADE_VIEW": 1}
        if shadows and view == "shadow_atlas":
            defines["SHADOW_RAW"] = 1  # the atlas read as plain depth values

        def shadow_group(ctx, view_defines):
            return [LIGHTS_ENV_GROUP.bind(ctx.device, lights_env_resources(ctx, None, None, shadows=shadows),
                                          view_defines, label="shadow_debug shadows")]

        self.view = GBufferView(self.name, "shadow_debug.wgsl", SHADOW_DEBUG_LAYOUT, gbuffer, target, target_format,
                                defines, declare=lambda b: declare_lights_env(b, None, None, shadows=shadows),
                                groups=shadow_group)
        self.defines = self.view.defines

    def add_to(self, graph):
        self.view.add_to(graph)
        return self
