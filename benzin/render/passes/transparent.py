"""Transparent pass: BLEND materials forward-shaded over the lit HDR image, sorted back to front.

Sorting is per batch (by its first instance's world-space centre) every frame; the draw calls are
recorded directly (transparent surfaces are few, and their order changes with the camera). Each
fragment shades the lights of its pixel's clusters at its own depth (clustered forward shading). With
``check`` (the "cluster_error" view) every layer adds its clustered-vs-brute-force error instead.
"""

from __future__ import annotations

from ...gpu.pipelines import ColorTarget, defines_tuple
from ..bindings import FORWARD_LAYOUT, LIGHTS_ENV_GROUP
from ..hdr_format import hdr_defines
from .batch_material import MaterialBinder, with_material_window
from .common import draw_indexed, scene_draw_config
from ...scene.model import EXT_FEATURES, FEATURE_SHEEN
from .gbuffer import material_defines, shade_ext_defines
from .lighting import declare_lights_env, lights_env_defines, lights_env_resources


class TransparentPass:
    """BLEND batches over ``target`` (HDR), depth-tested against ``depth`` without writing it."""

    name = "transparent"

    def __init__(self, permutations, lights: str | None = None, env: str | None = None, target: str = "hdr",
                 depth: str = "depth", lut: str | None = None, clusters=None, check: bool = False,
                 light_loop: str = "compacted", shadows=None, sheen: str | None = None,
                 *, hdr_format: str):
        self.permutations, self.hdr_format = permutations, hdr_format
        self.lights, self.env, self.target, self.depth, self.shadows = lights, env, target, depth, shadows
        self.clusters = clusters if lights else None
        self.check = check and bool(lights)
        ext = any(f in EXT_FEATURES for p in permutations for f in p)
        self.lut = lut if ext else None  # KHR_materials_* lobes: the LUT, bound for every batch of the pass
        self.sheen = sheen if env and any(FEATURE_SHEEN in p for p in permutations) else None  # the sheen cube
        self.defines = lights_env_defines(bool(lights), bool(env), check=self.check, lut=bool(self.lut),
                                          light_loop=light_loop, shadows=shadows, sheen=bool(self.sheen),
                                          spots=self.clusters is None or self.clusters.has_spots)
        self.defines.update(hdr_defines(hdr_format))
        self._configs = {}  # batch pipeline key -> pipeline, filled as batches appear

    def add_to(self, graph):
        graph.add_pass(self.name, self.setup, self.execute, kind="render", prepare=self.prepare)
        return self

    depth_write = False  # depth-tested against the opaque depth, never written

    def setup(self, b):
        if self.depth_write:
            b.write(self.depth, "attachment")
        else:
            b.read(self.depth, "attachment-read")
        declare_lights_env(b, self.clusters, self.env, lut=self.lut, shadows=self.shadows, sheen=self.sheen)
        b.write(self.target, "attachment")
        for perm in self.permutations:
            b.shader("forward.wgsl", self.batch_defines(perm))

    def batch_defines(self, features) -> dict:
        return {**self.defines, **material_defines(features), **shade_ext_defines(features)}

    def config(self, batch, texture_layout):
        defines = defines_tuple(self.batch_defines(batch.features))
        blend = "additive" if self.check else "alpha"  # check: every layer adds its error
        return scene_draw_config(batch, texture_layout, "forward.wgsl", (), defines, "transparent",
                                 layout=FORWARD_LAYOUT, targets=(ColorTarget(self.hdr_format, blend=blend),),
                                 depth_write=False)

    def prepare(self, ctx, _):
        return LIGHTS_ENV_GROUP.bind(ctx.device, lights_env_resources(ctx, self.clusters, self.env, lut=self.lut,
                                                                      shadows=self.shadows, sheen=self.sheen),
                                     self.defines, label="transparent lights+env")

    def _pipeline(self, device, batch, layout):
        # (blend: the transmission pass's blend state and depth writes follow it, no shader feature does)
        key = (batch.features, batch.mirrored, batch.blend, batch.material_row is None)
        pipe = self._configs.get(key)
        if pipe is None:
            pipe = self._configs[key] = device.pipelines.get(with_material_window(self.config(batch, layout), batch))
        return pipe

    def batches(self, scene, state):
        return scene.blend_batches_sorted(state.transforms, state.camera_position)

    def execute(self, ctx, lights_env):
        state = ctx.extra
        scene = state.scene
        rp = ctx.begin_render_pass([ctx.attachment(self.target)], ctx.attachment(self.depth))
        for i, g in enumerate((state.frame_group, state.scene_group, state.textures_group, lights_env)):
            rp.set_bind_group(i, g)
        rp.set_index_buffer(scene.geometry.indices.wgpu, "uint32")
        binder = MaterialBinder(rp, state)
        for batch in self.batches(scene, state):
            rp.set_pipeline(self._pipeline(state.device, batch, state.textures_layout))
            binder.bind(batch)
            draw_indexed(rp, batch)
        rp.end()
