"""Geometry pass -> G-buffer, recorded once into a render bundle (``SceneDraws``).

Per frame this pass costs a begin/execute_bundles/end regardless of the number of draws: the bundle is
re-recorded only when the batches, the bind groups or the permutation set change. Transforms and
material edits reach the GPU as buffer writes, which bundles see without re-recording. The layout
of the targets (names, formats, encodings) is the contract ``bindings.GBuffer``.
"""

from __future__ import annotations

from ...gpu.pipelines import defines_tuple
from ...scene.model import EXT_FEATURES
from ..bindings import DEPTH_FORMAT, IDS_FORMAT
from ..graph import TextureDesc
from .common import SceneDraws, scene_draw_config

# Material features that change the G-buffer shader (others, e.g. DOUBLE_SIDED, change pipeline state too).
SHADER_FEATURES = ("BASE_COLOR_MAP", "METAL_ROUGH_MAP", "NORMAL_MAP", "TANGENTS", "OCCLUSION_MAP", "EMISSIVE",
                   "ALPHA_MASK", "VERTEX_COLOR", "TEXTURE_TRANSFORM", "UV1", "DOUBLE_SIDED", "UNLIT", "SAMPLER_STATE",
                   "OCCLUSION_IN_MR",
                   *sorted(EXT_FEATURES))


def material_defines(features) -> dict:
    """The shader defines of a batch's material features (MATERIAL_EXT: it has a KHR_materials_* lobe)."""
    d = {f: 1 for f in features if f in SHADER_FEATURES}
    if any(f in EXT_FEATURES for f in features):
        d["MATERIAL_EXT"] = 1
    return d


def shade_ext_defines(features) -> dict:
    """Defines of a shading pass (lighting, forward) whose surfaces may have the lobes in ``features``."""
    lobes = {f: 1 for f in features if f in EXT_FEATURES}
    return {**lobes, "SHADE_EXT": 1, "BRDF_LUT": 1} if lobes else {}


class GBufferPass:
    """Writes ``gbuffer`` (a ``bindings.GBuffer``) and its depth from the scene's opaque batches."""

    name = "gbuffer"

    def __init__(self, gbuffer, permutations):
        self.gbuffer = gbuffer
        self.permutations = permutations
        ids = {"IDS_TARGET": 1, "GB_IDS_LOCATION": len(gbuffer.formats)} if gbuffer.ids else {}
        self.defines = {**gbuffer.define_dict, **ids}
        formats = [f for _, f in gbuffer.formats] + ([IDS_FORMAT] if gbuffer.ids else [])
        self.draws = SceneDraws("gbuffer", formats, DEPTH_FORMAT, self.pipeline_config, fetch=True,
                                material_window=True)

    @property
    def bundle_recordings(self) -> int:
        return self.draws.recordings

    def add_to(self, graph):
        graph.add_pass(self.name, self.setup, self.execute, kind="render")
        return self

    def setup(self, b):
        for name, fmt in self.gbuffer.formats:
            b.write(b.create_texture(name, TextureDesc(fmt, clear=(0, 0, 0, 0))), "attachment")
        if self.gbuffer.ids:  # instance/semantic outputs: draw + 1 per pixel, 0 = background
            b.write(b.create_texture(self.gbuffer.ids, TextureDesc(IDS_FORMAT, clear=(0, 0, 0, 0))), "attachment")
        b.write(b.create_texture(self.gbuffer.depth, TextureDesc(DEPTH_FORMAT, clear=(0.0,))), "attachment")
        for perm in self.permutations:
            b.shader("gbuffer.wgsl", {**self.defines, **material_defines(perm)})

    def pipeline_config(self, batch, texture_layout):
        defines = defines_tuple({**self.defines, **material_defines(batch.features)})
        return scene_draw_config(batch, texture_layout, "gbuffer.wgsl", self.draws.color_formats, defines, "gbuffer")

    def execute(self, ctx, _):
        state = ctx.extra
        groups = (state.frame_group, state.scene_group, state.textures_group)
        targets = self.gbuffer.colors + ([self.gbuffer.ids] if self.gbuffer.ids else [])
        self.draws.execute(ctx, state, groups, [ctx.attachment(n) for n in targets], ctx.attachment(self.gbuffer.depth))
