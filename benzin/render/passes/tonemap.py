"""Tonemap: HDR ``source`` -> display ``target`` (exposure, operator, sRGB encode).

A fragment variant (any target, sRGB encoded by the target format or by hand) and a compute variant
writing an rgba8unorm storage texture with a hand sRGB encode, used for offscreen targets on adapters
where compute is faster (a fullscreen fragment pass alone costs 0.59 ms on an H100). Source and target
are names given by the caller, so the pass serves any HDR image (Granite's
``setup_hdr_postprocess(graph, input, output)``).
"""

from __future__ import annotations

from ...gpu.formats import is_srgb
from ..bindings import TONEMAP_GROUP, TONEMAP_LAYOUT
from ..gpu_structs import TONEMAPS
from ..graph import TextureDesc
from .common import add_image_pass, image_pass_config, run_image_pass


class TonemapPass:
    """``compute=True`` needs an rgba8unorm ``target`` with STORAGE_BINDING; ``alpha=True`` writes the
    source's alpha (coverage) instead of an opaque 1."""

    name = "tonemap"

    def __init__(self, source: str, target: str, target_format: str, compute: bool, operator: str = "neutral",
                 create_size=None, alpha: bool = False):
        self.source, self.target = source, target
        self.create_size = create_size  # make ``target`` a transient of this size (an intermediate, e.g. for FXAA)
        self.compute = compute
        self.target_format = target_format
        self.defines = {"MANUAL_SRGB": 1} if compute or not is_srgb(target_format) else {}
        # The operator is a define, not the Frame's `tonemap` word: lavapipe (Mesa 22.3) recompiles, and
        # leaks, a shader whose switch reads a uniform at every bind (docs/reliability.md, "Soak").
        self.defines["TONEMAP_OP"] = TONEMAPS.index(operator)
        if compute:
            self.defines["TONEMAP_CS"] = 1
        if alpha:  # a transparent background: the output's alpha is the coverage
            self.defines["TRANSPARENT_BG"] = 1

    def add_to(self, graph):
        return add_image_pass(graph, self)

    def setup(self, b):
        b.read(self.source, "sampled")
        if self.create_size is not None:
            b.create_texture(self.target, TextureDesc(self.target_format, size=tuple(self.create_size)))
        b.write(self.target, "storage" if self.compute else "attachment")
        b.shader("tonemap.wgsl", self.defines)

    def config(self):
        return image_pass_config("tonemap.wgsl", TONEMAP_LAYOUT, self.defines, self.compute, self.target_format,
                                 "tonemap")

    def prepare(self, ctx, _):
        res = {"hdr": ctx.view(self.source), "hdr_sampler": ctx.device.samplers.linear_clamp}
        if self.compute:  # the target is bound only in the compute variant (a swap chain is never rebound here)
            res["ldr_out"] = ctx.view(self.target)
        io = TONEMAP_GROUP.bind(ctx.device, res, self.defines, label="tonemap")
        return ctx.device.pipelines.get(self.config()), [ctx.extra.frame_group, io]

    def execute(self, ctx, prepared):
        run_image_pass(ctx, prepared, self.target, self.compute)
