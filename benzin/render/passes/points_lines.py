"""Points and lines: the scene's point and line primitives drawn into the G-buffer as screen-space quads.

Runs after the geometry pass of every path (raster G-buffer, visibility buffer + resolve, compute
rasterizer + resolve), so points and lines are lit like surfaces, depth-tested against them, and
appear in every output. A point is a ``size`` x ``size`` pixel square, a line segment a quad ``size``
pixels wide (the draw record's ``size``, from ``Primitive.size``); primitives without normals are
unlit. Ids go where the path keeps them (``ids_format``): the raster G-buffer's r32uint ids target
when the frame asks for ids, the rg32uint visibility texture on the visibility paths. The compute
path's depth is r32float (compute cannot write depth32float), so there the pass tests and writes the
depth32float copy (``depth``), which the passes after it read as the G-buffer's depth.
"""

from __future__ import annotations

from ...gpu.pipelines import defines_tuple
from ...scene.model import MODE_POINTS
from ..bindings import DEPTH_FORMAT, IDS_FORMAT, VIS_FORMAT
from .common import scene_draw_config
from .gbuffer import material_defines

VERTICES_PER_ELEMENT = 6  # two triangles per point or segment


def element_draw(batch):
    """(vertex_count, first_vertex) of a batch's quads: vertex_index / 6 is the point (segment) index."""
    per = 1 if batch.mode == MODE_POINTS else 2  # indices per element
    return batch.index_count // per * VERTICES_PER_ELEMENT, batch.first_index // per * VERTICES_PER_ELEMENT


class PointsLinesPass:
    """The scene's point and line batches -> ``gbuffer`` colours, its ids target and ``gbuffer.depth``."""

    name = "points_lines"

    def __init__(self, gbuffer, permutations, ids_format: str | None, depth: str | None = None):
        self.gbuffer = gbuffer
        self.permutations = permutations  # ((mode, sorted features), ...)
        self.ids_format = ids_format  # VIS_FORMAT, IDS_FORMAT or None (no ids written)
        self.depth = depth or gbuffer.depth  # a depth32float attachment
        ids = {VIS_FORMAT: {"IDS_VIS": 1}, IDS_FORMAT: {"IDS_TARGET": 1}}.get(ids_format, {})
        if ids:
            ids["GB_IDS_LOCATION"] = len(gbuffer.formats)  # after every G-buffer target
        self.defines = {**gbuffer.define_dict, **ids}
        self.color_formats = [f for _, f in gbuffer.formats] + ([self.ids_format] if self.ids_format else [])
        self._pipelines = {}

    def add_to(self, graph):
        graph.add_pass(self.name, self.setup, self.execute, kind="render")
        return self

    @property
    def targets(self):
        return self.gbuffer.colors + ([self.gbuffer.ids] if self.ids_format else [])

    def setup(self, b):
        for name in self.targets:
            b.write(name, "attachment")
        b.write(self.depth, "attachment")
        for mode, features in self.permutations:
            b.shader(f"points_lines.wgsl:vs_{mode}", {**self.defines, **material_defines(features)})

    def config(self, batch, texture_layout):
        defines = defines_tuple({**self.defines, **material_defines(batch.features)})
        return scene_draw_config(batch, texture_layout, "points_lines.wgsl", self.color_formats, defines,
                                 "points_lines", vertex_entry=f"vs_{batch.mode}", fragment_entry="fs_main",
                                 cull_mode="none", front_face="ccw", depth_format=DEPTH_FORMAT)

    def _pipeline(self, device, batch, layout):
        key = (batch.mode, batch.features, id(layout))
        pipe = self._pipelines.get(key)
        if pipe is None:
            pipe = self._pipelines[key] = device.pipelines.get(self.config(batch, layout))
        return pipe

    def execute(self, ctx, _):
        state = ctx.extra
        rp = ctx.begin_render_pass([ctx.attachment(n) for n in self.targets], ctx.attachment(self.depth))
        for i, g in enumerate((state.frame_group, state.scene_group, state.textures_group)):
            rp.set_bind_group(i, g)
        for batch in state.scene.point_line_batches():
            rp.set_pipeline(self._pipeline(state.device, batch, state.textures_layout))
            count, first = element_draw(batch)
            rp.draw(count, batch.count, first, batch.first_draw)
        rp.end()
