"""Deferred lighting: a compute kernel, or the thesis's fullscreen triangle, both over the light clusters.

Both read the same G-buffer (``bindings.GBuffer``) and share ``lighting_common.wgsl``; each pixel shades
the lights of its clusters (render/passes/clusters.py; lighting_clustered.wgsl). The compute variant
also shades the sky/background of empty pixels (so no separate raster sky pass runs on that path).
Lights, their clusters and the environment come in as graph resources named by the caller. With
``check`` the pass writes the relative difference between the clustered and the brute-force sum of
the punctual lights instead of the image (the "cluster_error" view, for tests and debugging).
"""

from __future__ import annotations

from ...gpu.pipelines import ColorTarget, ComputePipelineConfig, RenderPipelineConfig, defines_tuple
from ..environment.dfg import dfg_view
from ..bindings import (GBUFFER_GROUP, HDR_OUT_GROUP, LIGHTING_CS_LAYOUT, LIGHTING_FS_LAYOUT,
                        LIGHTS_ENV_GROUP)
from ..gpu_structs import WINDOW_LIGHTS
from ..graph import TextureDesc
from ..hdr_format import hdr_defines
from .clusters import cluster_resources
from .common import dispatch_2d, draw_fullscreen
from ...scene.model import FEATURE_SHEEN
from .gbuffer import shade_ext_defines

TILE = 8  # compute lighting: 8x8 pixels per workgroup, so each 32-wide subgroup covers 8x4 pixels


def lights_env_defines(lights: bool, env: bool, sky: bool = False, check: bool = False, lut: bool = False,
                       light_loop: str = "compacted", shadows=None, sheen: bool = False, spots: bool = True) -> dict:
    """LIGHTS_ENV_GROUP's defines; ``shadows`` is the frame's ShadowInputs (or None); ``sheen``: the sheen cube;
    ``spots``: whether any light is a spot (ClusterNames.has_spots)."""
    d = dict(shadows.defines) if shadows else {}
    if sheen and env:
        d["SHEEN_ENV"] = 1
    if lut:
        d["BRDF_LUT"] = 1
    if lights:
        d["LIGHTS"] = 1
        if check:
            d["CLUSTER_CHECK"] = 1
        if light_loop == "direct":
            d["LIGHT_LOOP_DIRECT"] = 1
        if spots:
            d["SPOTS"] = 1
        if light_loop == "window":
            d["LIGHT_WINDOW"] = WINDOW_LIGHTS  # (the loop's bound in the shader too; no clusters are built)
        else:
            d["CLUSTERS"] = 1
    if env:
        d["ENV"] = 1
    if sky:
        d["SKY"] = 1
    return d


def lights_env_resources(ctx, clusters, env: str | None, sky: str | None = None, lut: str | None = None,
                         transmission: str | None = None, shadows=None, sheen: str | None = None) -> dict:
    """LIGHTS_ENV_GROUP's slots from the graph resources: the lights and their ``clusters`` (ClusterNames),
    ``env`` (specular cube), ``sky`` (radiance cube), ``lut`` (brdf_lut), ``transmission`` (the opaque
    image behind), ``shadows`` (ShadowInputs: the atlas and its records) and ``sheen`` (the sheen cube)."""
    res = shadows.resources(ctx) if shadows else {}
    if lut:
        res["brdf_lut"] = ctx.view(lut)
        res["lut_sampler"] = ctx.device.samplers.linear_clamp
    if transmission:
        res["transmission_src"] = ctx.view(transmission)
    if clusters is not None:
        res.update(cluster_resources(ctx, clusters))
        res["light_window"] = ctx.extra.light_window_buffer  # (bound with LIGHT_WINDOW only)
    if env:
        res["env_cube"] = ctx.view(env)
        res["env_sampler"] = ctx.device.samplers.linear_clamp
        res["env_sh"] = ctx.extra.env_sh_buffer
        res["env_dfg"] = dfg_view(ctx.device, ctx.extra.settings.dfg)  # FrameFeatures.dfg: a new one re-plans
    if sky:
        res["sky_cube"] = ctx.view(sky)
    if sheen and env:
        res["env_sheen"] = ctx.view(sheen)
    return res


def declare_lights_env(b, clusters, env: str | None, sky: str | None = None, lut: str | None = None,
                       shadows=None, sheen: str | None = None):
    if shadows:
        shadows.declare(b)
    for name, usage in clusters.reads() if clusters is not None else ():
        b.read(name, usage)
    for cube in (env, sky, lut, sheen if env else None):
        if cube:
            b.read(cube, "sampled")


class LightingPass:
    """``gbuffer`` (+ ``lights``, ``env``) -> ``output`` (HDR), by compute or a fullscreen triangle.

    ``sky`` (the radiance cube; compute only) makes the kernel shade empty pixels with the sky.
    ``clusters`` (ClusterNames) must be given with ``lights``; ``shadows`` (ShadowInputs) shadows the sun
    and the local lights that cast.
    """

    name = "lighting"

    def __init__(self, mode: str, gbuffer, lights: str | None = None, env: str | None = None, output: str = "hdr",
                 sky: str | None = None, lut: str | None = None, ext_features=frozenset(), clusters=None,
                 check: bool = False, light_loop: str = "compacted", shadows=None, sheen: str | None = None,
                 *, hdr_format: str):
        self.mode = mode  # "compute" | "fragment"
        self.hdr_format = hdr_format
        self.gbuffer, self.lights, self.env, self.output, self.shadows = gbuffer, lights, env, output, shadows
        self.clusters = clusters if lights else None
        self.sky = sky if mode == "compute" else None
        self.lut = lut if gbuffer.ext else None  # the KHR_materials_* lobes (ext_features) need the LUT
        self.sheen = sheen if env and self.lut and FEATURE_SHEEN in ext_features else None  # the sheen cube
        self.defines = {**gbuffer.define_dict,
                        **lights_env_defines(bool(lights), bool(env), bool(self.sky), check, light_loop=light_loop,
                                             shadows=shadows, sheen=bool(self.sheen),
                                             spots=self.clusters is None or self.clusters.has_spots),
                        **(shade_ext_defines(ext_features) if self.lut else {}), **hdr_defines(hdr_format)}

    @property
    def shader(self):
        return "lighting_cs.wgsl" if self.mode == "compute" else "lighting_fs.wgsl"

    def add_to(self, graph):
        graph.add_pass(self.name, self.setup, self.execute, kind="compute" if self.mode == "compute" else "render",
                       prepare=self.prepare)
        return self

    def setup(self, b):
        for n in self.gbuffer.reads():
            b.read(n, "sampled")
        declare_lights_env(b, self.clusters, self.env, self.sky, self.lut, self.shadows, self.sheen)
        b.create_texture(self.output, TextureDesc(self.hdr_format, clear=(0, 0, 0, 0)))
        b.write(self.output, "storage" if self.mode == "compute" else "attachment")
        b.shader(self.shader, self.defines)

    def config(self):
        d = defines_tuple(self.defines)
        if self.mode == "compute":
            return ComputePipelineConfig(self.shader, "main", d, LIGHTING_CS_LAYOUT.groups(self.defines),
                                         label="lighting")
        return RenderPipelineConfig(self.shader, (ColorTarget(self.hdr_format),), defines=d,
                                    groups=LIGHTING_FS_LAYOUT.groups(self.defines), label="lighting")

    def prepare(self, ctx, _):
        dev, state = ctx.device, ctx.extra
        groups = [state.frame_group,
                  GBUFFER_GROUP.bind(dev, self.gbuffer.resources(ctx), self.defines, label="lighting gbuffer"),
                  LIGHTS_ENV_GROUP.bind(dev, lights_env_resources(ctx, self.clusters, self.env, self.sky, self.lut,
                                                                  shadows=self.shadows, sheen=self.sheen),
                                        self.defines, label="lighting lights+env")]
        if self.mode == "compute":
            groups.append(HDR_OUT_GROUP.bind(dev, {"hdr_out": ctx.view(self.output)}, self.defines,
                                             label="lighting output"))
        return dev.pipelines.get(self.config()), groups, ctx.texture(self.output).size

    def execute(self, ctx, prepared):
        pipe, groups, size = prepared
        if self.mode == "compute":
            dispatch_2d(ctx, pipe, groups, size, tile=TILE)
        else:
            draw_fullscreen(ctx, pipe, groups, ctx.attachment(self.output))
