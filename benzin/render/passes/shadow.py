"""The shadow pass: the scene's opaque and MASK casters drawn depth-only into the shadow atlas.

Per tile (a sun cascade, a spot light, a cube face), ``render_shadow_views`` sets the tile as
viewport and scissor, binds the tile's View (from ``ShadowSystem.view_buffer``) in place of the
camera's, and draws each batch's culled instances (``ShadowSystem.render_views``) with one
instanced draw reading its draw records through the caster list. That function is the whole
rasterisation of shadow maps: a compute rasteriser (issue #19) can take its place without touching
anything else. MASK batches run a fragment shader that cuts out below the alpha cutoff; BLEND
batches the same shader with ALPHA_HASH: an ordered dither casts a share alpha of the texels, which
the shadow filter averages into a shadow of opacity alpha (Filament's transparent shadows do the
same). Culling and winding are the material's and the instance's, as in the G-buffer pass
(double-sided casters cast from both sides; mirrored instances wind clockwise).

``ShadowInputs`` names what the lighting reads: the atlas and the two record buffers.
"""

from __future__ import annotations

from dataclasses import dataclass

from ...gpu.pipelines import defines_tuple
from ..bindings import DEPTH_FORMAT, FRAME_GROUP, SHADOW_CASTERS_GROUP, SHADOW_LAYOUT
from ..graph import TextureDesc
from ..gpu_structs import VIEW
from ..shadows.system import VIEW_STRIDE
from ..vertex_fetch import with_vertex_fetch
from .common import scene_draw_config
from .visibility import MASK_FEATURES, mask_defines

ATLAS = "shadow.atlas"
SHADOW_INFO = "shadow.info"  # imported uniform buffer (ShadowSystem.info)
SHADOW_VIEWS = "shadow.views"  # imported storage buffer (ShadowSystem.views)


@dataclass(frozen=True)
class ShadowInputs:
    """The shadow resources a lighting pass reads (graph names) and the permutation they add."""

    defines: tuple  # sorted (name, value): SHADOWS[, SHADOW_PCSS, SHADOW_RAW]
    atlas: str = ATLAS
    info: str = SHADOW_INFO
    views: str = SHADOW_VIEWS

    def declare(self, b):
        b.read(self.atlas, "sampled")
        b.read(self.info, "uniform")
        b.read(self.views, "storage-buffer")

    def resources(self, ctx) -> dict:
        # shadow_depth (the same texture, read raw) is bound only by permutations with SHADOW_RAW.
        return {"shadow_atlas": ctx.view(self.atlas), "shadow_compare": ctx.device.samplers.shadow_compare,
                "shadow_info": ctx.buffer(self.info), "shadow_views": ctx.buffer(self.views),
                "shadow_depth": ctx.view(self.atlas)}


class ShadowPass:
    """Casters -> ``atlas`` (depth32float, reversed-Z, cleared to 0 = nothing in the way)."""

    name = "shadow"

    def __init__(self, size, casters, atlas: str = ATLAS):
        self.size, self.atlas = tuple(size), atlas
        self.casters = casters  # ShadowFeatures.casters: (material features, BLEND) of the caster batches
        self._pipelines = {}
        self._groups = {}

    def add_to(self, graph):
        graph.add_pass(self.name, self.setup, self.execute, kind="render")
        return self

    def setup(self, b):
        b.write(b.create_texture(self.atlas, TextureDesc(DEPTH_FORMAT, size=self.size, clear=(0.0,))), "attachment")
        for perm in sorted({caster_defines(features, blend) for features, blend in self.casters}):
            b.shader("shadow.wgsl", dict(perm))

    def config(self, batch, texture_layout):
        defines = caster_defines(batch.features, batch.blend)
        return scene_draw_config(batch, texture_layout, "shadow.wgsl", (), defines, "shadow", layout=SHADOW_LAYOUT,
                                 vertex_entry="vs_shadow", fragment_entry="fs_shadow" if defines else None)

    def pipeline(self, device, batch, layout, fetch: bool = False):
        key = (batch.features, batch.blend, batch.mirrored, id(layout), fetch)
        pipe = self._pipelines.get(key)
        if pipe is None:
            config = self.config(batch, layout)
            pipe = self._pipelines[key] = device.pipelines.get(with_vertex_fetch(config) if fetch else config)
        return pipe

    def groups(self, state, system):
        """(per-tile frame groups, the caster group), rebuilt when a buffer behind them was replaced."""
        key = (id(state.uniform_buffer), id(system.view_buffer), id(system.caster_buffer), len(system.render_views))
        if self._groups.get("key") != key:
            dev, vb = state.device, system.view_buffer
            views = [FRAME_GROUP.bind(dev, {"frame": state.frame_binding, "view": vb.binding(rv.slot * VIEW_STRIDE,
                                                                                                 VIEW.size)},
                                      label=f"shadow view {k}") for k, rv in enumerate(system.render_views)]
            casters = SHADOW_CASTERS_GROUP.bind(dev, {"shadow_casters": system.caster_buffer}, label="shadow casters")
            self._groups = {"key": key, "views": views, "casters": casters}
        return self._groups["views"], self._groups["casters"]

    def execute(self, ctx, _):
        render_shadow_views(ctx, self, ctx.extra, ctx.attachment(self.atlas))


def render_shadow_views(ctx, shadow_pass, state, depth_attachment):
    """Rasterise every tile of the frame's shadow atlas (the one seam for another rasteriser)."""
    system = state.shadows
    view_groups, casters = shadow_pass.groups(state, system)
    rp = ctx.begin_render_pass([], depth_attachment)
    rp.set_bind_group(1, state.scene_group)
    rp.set_bind_group(2, state.textures_group)
    rp.set_bind_group(3, casters)
    rp.set_index_buffer(state.scene.geometry.indices.wgpu, "uint32")
    fetch = system.records_fetched
    if fetch:  # the pool per vertex, the casters' records per instance (render/vertex_fetch.py)
        rp.set_vertex_buffer(0, state.scene.geometry.vertices.wgpu)
        rp.set_vertex_buffer(1, system.caster_records.wgpu)
    layout, current = state.textures_layout, None
    for rv, group in zip(system.render_views, view_groups):
        if not rv.ranges:
            continue
        x, y, w, h = rv.rect
        rp.set_viewport(x, y, w, h, 0.0, 1.0)
        rp.set_scissor_rect(x, y, w, h)
        rp.set_bind_group(0, group)
        for batch, first, count in rv.ranges:
            pipe = shadow_pass.pipeline(state.device, batch, layout, fetch)
            if pipe is not current:
                rp.set_pipeline(pipe)
                current = pipe
            rp.draw_indexed(batch.index_count, count, batch.first_index, batch.base_vertex, first)
    rp.end()


def caster_defines(features, blend: bool) -> tuple:
    """The shadow shader's defines for a caster batch: MASK's alpha test, or for BLEND its dither."""
    if not blend:
        return mask_defines(features)
    dither = {("ALPHA_MASK", "1"), ("ALPHA_HASH", "1")}
    return tuple(sorted(dither | {(f, "1") for f in features if f in MASK_FEATURES}))


def shadow_defines(features) -> tuple:
    """ShadowInputs.defines from the frame's ShadowFeatures."""
    return defines_tuple(features.defines())
