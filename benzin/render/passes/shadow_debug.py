"""Shadow debug views: ``cascades`` (each pixel tinted by the sun cascade that shadows it, darkened
where it is in shadow; local-light shadows darken too) and ``shadow_atlas`` (the atlas's depth, near
the light white, with every tile outlined in its light's colour). ``RenderSettings.view`` picks them.
"""

from __future__ import annotations

from ...gpu.formats import is_srgb
from ...gpu.pipelines import ColorTarget, RenderPipelineConfig, defines_tuple
from ..bindings import GBUFFER_GROUP, LIGHTS_ENV_GROUP, SHADOW_DEBUG_LAYOUT
from .common import draw_fullscreen
from .lighting import declare_lights_env, lights_env_defines, lights_env_resources

SHADOW_DEBUG_VIEWS = ("cascades", "shadow_atlas")


class ShadowDebugPass:
    """``gbuffer`` + ``shadows`` (ShadowInputs or None) -> ``target``."""

    name = "shadow_debug"

    def __init__(self, view: str, gbuffer, shadows, target: str, target_format: str):
        self.gbuffer, self.shadows, self.target, self.target_format = gbuffer, shadows, target, target_format
        self.defines = {**gbuffer.define_dict, **lights_env_defines(False, False, shadows=shadows),
                        "ATLAS_VIEW" if view == "shadow_atlas" else "CASCADE_VIEW": 1}
        if shadows and view == "shadow_atlas":
            self.defines["SHADOW_RAW"] = 1  # the atlas read as plain depth values
        if not is_srgb(target_format):
            self.defines["MANUAL_SRGB"] = 1

    def add_to(self, graph):
        graph.add_pass(self.name, self.setup, self.execute, kind="render", prepare=self.prepare)
        return self

    def setup(self, b):
        for n in self.gbuffer.reads():
            b.read(n, "sampled")
        declare_lights_env(b, None, None, shadows=self.shadows)
        b.write(self.target, "attachment")
        b.shader("shadow_debug.wgsl", self.defines)

    def prepare(self, ctx, _):
        dev = ctx.device
        cfg = RenderPipelineConfig("shadow_debug.wgsl", (ColorTarget(self.target_format),),
                                   defines=defines_tuple(self.defines), groups=SHADOW_DEBUG_LAYOUT.groups(self.defines),
                                   label="shadow_debug")
        groups = [ctx.extra.frame_group,
                  GBUFFER_GROUP.bind(dev, self.gbuffer.resources(ctx), self.defines, label="shadow_debug gbuffer"),
                  LIGHTS_ENV_GROUP.bind(dev, lights_env_resources(ctx, None, None, shadows=self.shadows), self.defines,
                                        label="shadow_debug shadows")]
        return dev.pipelines.get(cfg), groups

    def execute(self, ctx, prepared):
        pipe, groups = prepared
        draw_fullscreen(ctx, pipe, groups, ctx.attachment(self.target, load_op="clear"))
