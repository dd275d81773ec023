"""KHR_materials_transmission: the lit opaque image copied with a mip chain, then the transmissive batches
forward-shaded over it (the reference renderer's approach: screen-space refraction of the scene behind).

``TransmissionCopyPass``: ``hdr`` -> ``hdr.opaque`` (the HDR format, full mip chain), one compute dispatch per
level (level 0 copies, level k averages 2x2 texels of level k - 1 read through a read-only storage view:
storage views bind one level each, so this works on the GL backend too, where a sampled view of one level
would disturb the texture's base/max level). ``TransmissionPass``: the transmission batches, far to near,
drawn by forward.wgsl with TRANSMISSION onto ``hdr`` with depth test and depth writes (an opaque
transmissive surface hides what is behind it from the transparent pass that follows); BLEND ones blend.
The refracted image holds only the opaque scene (BLEND surfaces are drawn after; the reference renderer
also shows them through glass).
"""

from __future__ import annotations

from ...gpu.pipelines import ColorTarget, ComputePipelineConfig, defines_tuple
from ..bindings import FORWARD_LAYOUT, MIPS_GROUP, MIPS_LAYOUT
from ..graph import TextureDesc
from ..hdr_format import hdr_defines
from .common import scene_draw_config
from .transparent import TransparentPass

OPAQUE_COPY = "hdr.opaque"
class TransmissionCopyPass:
    """``hdr`` -> ``copy`` with its full mip chain (box-filtered)."""

    name = "transmission.copy"

    def __init__(self, hdr: str = "hdr", copy: str = OPAQUE_COPY, *, hdr_format: str):
        self.hdr, self.copy, self.hdr_format = hdr, copy, hdr_format

    def add_to(self, graph):
        graph.add_pass(self.name, self.setup, self.execute, kind="compute", prepare=self.prepare)
        return self

    def setup(self, b):
        b.read(self.hdr, "sampled")
        b.write(b.create_texture(self.copy, TextureDesc(self.hdr_format, mips=0)), "storage")
        for level in ("LEVEL0", "LEVELK"):
            b.shader("transmission_mips.wgsl", {level: 1, **hdr_defines(self.hdr_format)})

    def prepare(self, ctx, _):
        dev = ctx.device
        tex = ctx.texture(self.copy)
        steps = []
        for level in range(tex.mips):
            d = {("LEVEL0" if level == 0 else "LEVELK"): 1, **hdr_defines(self.hdr_format)}
            pipe = dev.pipelines.get(ComputePipelineConfig("transmission_mips.wgsl", "main", defines_tuple(d),
                                                           MIPS_LAYOUT.groups(d), label="transmission mips"))
            res = {"mip_dst": tex.view(base_mip=level, mip_count=1)}
            if level == 0:
                res["mip_src"] = ctx.view(self.hdr)
            else:
                res["mip_prev"] = tex.view(base_mip=level - 1, mip_count=1)
            w, h = max(1, tex.width >> level), max(1, tex.height >> level)
            steps.append((pipe, MIPS_GROUP.bind(dev, res, d, label=f"transmission mip {level}"), (w, h)))
        return steps

    def execute(self, ctx, steps):
        cp = ctx.begin_compute_pass()
        for pipe, group, (w, h) in steps:
            cp.set_pipeline(pipe)
            cp.set_bind_group(0, group)
            cp.dispatch_workgroups((w + 7) // 8, (h + 7) // 8, 1)
        cp.end()


class TransmissionPass(TransparentPass):
    """The transmission batches over ``target``, refracting ``copy`` (the opaque image behind)."""

    name = "transmission"
    depth_write = True  # an opaque transmissive surface hides what is behind it from the transparent pass

    def __init__(self, permutations, lights=None, env=None, target="hdr", depth="depth", lut=None,
                 copy: str = OPAQUE_COPY, clusters=None, light_loop: str = "compacted", shadows=None, sheen=None,
                 *, hdr_format: str):
        super().__init__(permutations, lights, env, target, depth, lut, clusters=clusters, light_loop=light_loop,
                         shadows=shadows, sheen=sheen, hdr_format=hdr_format)
        self.copy = copy
        self.defines["TRANSMISSION"] = 1

    def setup(self, b):
        super().setup(b)
        b.read(self.copy, "sampled")

    def config(self, batch, texture_layout):
        defines = defines_tuple(self.batch_defines(batch.features))
        target = ColorTarget(self.hdr_format, blend="alpha") if batch.blend else ColorTarget(self.hdr_format)
        return scene_draw_config(batch, texture_layout, "forward.wgsl", (), defines, "transmission",
                                 layout=FORWARD_LAYOUT, targets=(target,), depth_write=not batch.blend)

    def prepare(self, ctx, _):
        from ..bindings import LIGHTS_ENV_GROUP
        from .lighting import lights_env_resources

        res = lights_env_resources(ctx, self.clusters, self.env, lut=self.lut, transmission=self.copy,
                                   shadows=self.shadows, sheen=self.sheen)
        return LIGHTS_ENV_GROUP.bind(ctx.device, res, self.defines, label="transmission lights+env")

    def batches(self, scene, state):
        return scene.transmission_batches_sorted(state.transforms, state.camera_position)
