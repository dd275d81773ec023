"""Forward opaque pass: the opaque batches shaded in their fragment shader straight into the HDR target.

The geometry mode "forward" (render/forward_mode.py says when a frame runs it): one render pass instead of
the G-buffer's raster, its four target writes and the deferred lighting pass's reads. It is the BLEND pass's
machinery (passes/transparent.py: forward.wgsl, the same material evaluation, BRDF, clustered lights and
shadows) with OPAQUE (alpha 1, the coverage the deferred path writes), depth test and writes, and the
batches recorded once into a render bundle as the G-buffer pass records them. Empty pixels keep the clear:
the frame's pre-exposed background, alpha 0 (the sky pass then draws the environment there). On a CPU
adapter (llvmpipe) this is cheaper because every target write and read is a memory pass of its own there;
the shading differs from the deferred path only by the G-buffer's quantisation (8-bit albedo and material,
16-bit normals), which this path never does.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ...color import linear_to_srgb
from ...gpu.formats import is_srgb
from ...gpu.pipelines import defines_tuple
from ..api.tonemap_cpu import tonemap
from ..bindings import DEPTH_FORMAT, FORWARD_LAYOUT
from ..gpu_structs import TONEMAPS
from ..graph import TextureDesc
from ..hdr_format import DEFAULT_HDR_FORMAT
from .common import SceneDraws, scene_draw_config
from .sky import sky_group, sky_pipeline_config
from .transparent import TransparentPass


@dataclass(frozen=True)
class ForwardDisplay:
    """The forward pass writing the display target itself (FrameFeatures.forward_display): the tonemap pass's
    operator and encode run in its fragment shader, so no HDR target is written and read again.

    lavapipe (llvmpipe 15, 2 cores; the orbit job, fresh processes interleaved, CPU ms per frame and wall frames/s,
    docs/benchmarks.md, CPU adapters, sixth round): the tonemap pass and the HDR target's writes and reads are
    saved. Empty pixels get the background through the attachment's clear: the background as the HDR target
    would hold it (rounded to its format), tonemapped (float64, api/tonemap_cpu.py; the tonemap pass computes it in
    float32: at most one 8-bit level apart), or colour 0 and alpha 0 for a transparent background, as the tonemap
    pass writes them. Under an environment the sky is the pass's last draw (sky.wgsl with DISPLAY_OUT: the sky
    pass's triangle, tonemapped and encoded as the tonemap pass would), so the sky pass goes too."""

    format: str
    operator: str = "neutral"
    transparent: bool = False
    hdr_format: str = DEFAULT_HDR_FORMAT  # the HDR target this pass stands in for (its rounding of the background)

    def defines(self) -> dict:
        d = {"DISPLAY_OUT": 1, "TONEMAP_OP": TONEMAPS.index(self.operator)}
        if not is_srgb(self.format):
            d["MANUAL_SRGB"] = 1
        return d

    def clear_value(self, background) -> tuple:
        """The display value of an empty pixel for the pre-exposed ``background`` (linear for an sRGB target,
        whose clear the GPU encodes)."""
        if self.transparent:
            return (0.0, 0.0, 0.0, 0.0)
        stored = np.float16 if self.hdr_format == "rgba16float" else np.float32
        with np.errstate(over="ignore"):  # (past f16's range: Inf, which the tonemap clamps as the GPU's does)
            c = np.asarray(background, np.float64).astype(stored).astype(np.float64)
        c = tonemap(c, 0.0, self.operator)
        c = c if is_srgb(self.format) else linear_to_srgb(c)
        return (*(float(x) for x in c), 1.0)


class ForwardOpaquePass(TransparentPass):
    """The opaque batches -> ``target`` (HDR, created here) and ``depth`` (created here), shaded forward."""

    name = "forward"
    depth_write = True

    def __init__(self, permutations, lights=None, env=None, target="hdr", depth="depth", lut=None, clusters=None,
                 light_loop: str = "compacted", shadows=None, sheen=None, *, hdr_format: str,
                 display: ForwardDisplay | None = None, sky: str | None = None):
        super().__init__(permutations, lights, env, target, depth, lut, clusters=clusters, light_loop=light_loop,
                         shadows=shadows, sheen=sheen, hdr_format=hdr_format)
        self.defines["OPAQUE"] = 1
        self.display = display  # None: ``target`` is the HDR image (created here); else the display target
        self.sky = sky if display else None  # the radiance cube the display pass draws the sky from, or None
        if display:
            self.defines.update(display.defines())
        self.target_format = display.format if display else hdr_format
        self._clear = None  # (background, its display value): computed again only when the background changes
        self.draws = SceneDraws("forward", (self.target_format,), DEPTH_FORMAT, self.config, fetch=True,
                                material_window=True)

    @property
    def bundle_recordings(self) -> int:
        return self.draws.recordings

    def setup(self, b):
        if not self.display:  # (the display target is imported; its clear is set in execute)
            b.create_texture(self.target, TextureDesc(self.hdr_format, clear=(0, 0, 0, 0)))  # cleared to the background
        b.create_texture(self.depth, TextureDesc(DEPTH_FORMAT, clear=(0.0,)))
        super().setup(b)
        if self.sky:
            b.read(self.sky, "sampled")
            b.shader("sky.wgsl", dict(sky_pipeline_config(self.hdr_format, DEPTH_FORMAT, self.display).defines))

    def config(self, batch, texture_layout):
        defines = defines_tuple(self.batch_defines(batch.features))
        return scene_draw_config(batch, texture_layout, "forward.wgsl", (self.target_format,), defines, "forward",
                                 layout=FORWARD_LAYOUT)

    def prepare(self, ctx, data):
        lights_env = super().prepare(ctx, data)
        if not self.sky:
            return lights_env, None
        sky = ctx.device.pipelines.get(sky_pipeline_config(self.hdr_format, DEPTH_FORMAT, self.display))
        return lights_env, (sky, (ctx.extra.frame_group, sky_group(ctx.device, ctx.view(self.sky))))

    def execute(self, ctx, prepared):
        lights_env, sky = prepared
        state = ctx.extra
        groups = (state.frame_group, state.scene_group, state.textures_group, lights_env)
        if self.display:  # the display value of the background (a new background is a new value, not a new plan)
            background = tuple(state.background)
            if self._clear is None or self._clear[0] != background:
                self._clear = (background, self.display.clear_value(background))
            color = ctx.attachment(self.target, load_op="clear", clear_value=self._clear[1])
        else:
            color = ctx.attachment(self.target)
            if color["load_op"] == "clear":  # empty pixels: the background (pre-exposed, as the lighting pass writes)
                color["clear_value"] = (*state.background, 0.0)
        self.draws.execute(ctx, state, groups, [color], ctx.attachment(self.depth),
                           after=(lambda rp: draw_sky(rp, *sky)) if sky else None)


def draw_sky(rp, pipeline, groups):
    """The sky's fullscreen triangle, recorded into an open render pass."""
    rp.set_pipeline(pipeline)
    for i, g in enumerate(groups):
        rp.set_bind_group(i, g)
    rp.draw(3)
