"""Anti-aliasing of the final colour: the SSAA resolve (before the tonemap) and FXAA (after it).

SSAA (``ssaa4`` / ``ssaa16``): the renderer draws the whole frame at 2x2 / 4x4 the size (``Renderer.
internal_size``), lighting writes ``hdr.samples``, and ``SsaaResolvePass`` filters it down to ``hdr`` at the
output size *in linear HDR*, before the tonemap: what a camera sensor integrates is radiance, and the
64-samples-per-pixel reference of ``benzin bench --scene knobs`` averages radiance too. The filter is a
separable Blackman-Harris window of radius ``RESOLVE_RADIUS`` output pixels (``wgsl/aa_resolve.wgsl``): no
negative lobes, so a highlight of 1000x the background cannot ring into negative or clipped neighbours,
which a Mitchell or Lanczos filter does in HDR. The weights are normalised per pixel, so edges of the
image need no special case. (The HDR's hot pixels are not weighted down by inverse luma: that biases the
average away from the reference's, it is a TAA stabiliser, not a resolve.)

FXAA: the tonemap writes an rgba8unorm ``ldr`` (sRGB-encoded values), and ``FxaaPass`` finds luma edges
there and blends along them into the output (``wgsl/aa_fxaa.wgsl``): FXAA's thresholds are perceptual, so
it runs on display values, after the tonemap.

Non-colour outputs (depth, normals, ids, debug views) are never filtered: the renderer keeps debug views at
one sample per pixel (``supersampling`` 1) and a G-buffer read at SSAA size takes one sample per pixel.
"""

from __future__ import annotations

from ...gpu.formats import is_srgb
from ...gpu.pipelines import ComputePipelineConfig, defines_tuple
from ..bindings import (AA_RESOLVE_GROUP, AA_RESOLVE_LAYOUT, FXAA_GROUP, FXAA_LAYOUT, HDR_OUT_GROUP)
from ..graph import TextureDesc
from ..hdr_format import hdr_defines
from .common import add_image_pass, dispatch_2d, image_pass_config, run_image_pass
from .tonemap import TonemapPass

RESOLVE_RADIUS = 1.0  # Blackman-Harris half-width in output pixels (a 2-pixel-wide window, Cycles' default is 1.5)
LDR_FORMAT = "rgba8unorm"  # FXAA's input: the tonemapped, sRGB-encoded image (storable, filterable everywhere)


def add_antialiased_output(add, f, hdr_in: str, hdr: str, output: str):
    """The passes after lighting for ``f.antialias`` != "none": ``hdr_in`` -> [resolve ->] ``hdr`` -> output.

    A transparent background's alpha (the HDR coverage) goes through as colour: resolved with RGB, kept
    in ``ldr``'s alpha and blended by FXAA like RGB."""
    if f.antialias == "fxaa":
        ldr = "ldr"
        add(TonemapPass(hdr, ldr, LDR_FORMAT, compute=f.lighting == "compute", operator=f.tonemap,
                        create_size=f.output_size, alpha=f.transparent_background))
        add(FxaaPass(ldr, output, f.output_format, compute=f.tonemap_compute))
        return
    add(SsaaResolvePass(hdr_in, hdr, f.output_size, hdr_format=f.hdr_format))
    add(TonemapPass(hdr, output, f.output_format, compute=f.tonemap_compute, operator=f.tonemap,
                    alpha=f.transparent_background))


class SsaaResolvePass:
    """``source`` (supersampled HDR) -> ``target`` (HDR at ``size``), filtered in linear light (compute)."""

    name = "aa.resolve"

    def __init__(self, source: str, target: str, size, radius: float = RESOLVE_RADIUS, *, hdr_format: str):
        self.source, self.target, self.size, self.hdr_format = source, target, tuple(size), hdr_format
        self.defines = {"RESOLVE_RADIUS": f"{float(radius):.6f}", **hdr_defines(hdr_format)}

    def add_to(self, graph):
        graph.add_pass(self.name, self.setup, self.execute, kind="compute", prepare=self.prepare)
        return self

    def setup(self, b):
        b.read(self.source, "sampled")
        b.create_texture(self.target, TextureDesc(self.hdr_format, size=self.size))
        b.write(self.target, "storage")
        b.shader("aa_resolve.wgsl", self.defines)

    def prepare(self, ctx, _):
        dev = ctx.device
        config = ComputePipelineConfig("aa_resolve.wgsl", "main", defines_tuple(self.defines),
                                       AA_RESOLVE_LAYOUT.groups(self.defines), label="aa.resolve")
        groups = [AA_RESOLVE_GROUP.bind(dev, {"hdr_samples": ctx.view(self.source)}, label="aa.resolve source"),
                  HDR_OUT_GROUP.bind(dev, {"hdr_out": ctx.view(self.target)}, self.defines,
                                     label="aa.resolve target")]
        return dev.pipelines.get(config), groups

    def execute(self, ctx, prepared):
        pipe, groups = prepared
        dispatch_2d(ctx, pipe, groups, self.size, tile=8)


class FxaaPass:
    """``source`` (tonemapped, sRGB-encoded rgba8unorm) -> ``target``; ``compute=True`` needs an rgba8unorm
    storage target (as the compute tonemap)."""

    name = "fxaa"

    def __init__(self, source: str, target: str, target_format: str, compute: bool):
        self.source, self.target, self.target_format, self.compute = source, target, target_format, compute
        self.defines = {"FXAA_CS": 1} if compute else ({"DECODE_SRGB": 1} if is_srgb(target_format) else {})

    def add_to(self, graph):
        return add_image_pass(graph, self)

    def setup(self, b):
        b.read(self.source, "sampled")
        b.write(self.target, "storage" if self.compute else "attachment")
        b.shader("aa_fxaa.wgsl", self.defines)

    def config(self):
        return image_pass_config("aa_fxaa.wgsl", FXAA_LAYOUT, self.defines, self.compute, self.target_format, "fxaa")

    def prepare(self, ctx, _):
        res = {"ldr": ctx.view(self.source), "ldr_sampler": ctx.device.samplers.linear_clamp}
        if self.compute:
            res["fxaa_out"] = ctx.view(self.target)
        group = FXAA_GROUP.bind(ctx.device, res, self.defines, label="fxaa")
        return ctx.device.pipelines.get(self.config()), [group]

    def execute(self, ctx, prepared):
        run_image_pass(ctx, prepared, self.target, self.compute)
