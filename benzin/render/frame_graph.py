"""What a frame needs (``FrameFeatures``) and the pass graph built from it (``build_frame_graph``).

``FrameFeatures`` is computed once per frame by the renderer. It is frozen and hashable: it is the
plan cache key (the graph is rebuilt and compiled only when it changes) and the only input of
``build_frame_graph``, so "what the frame needs" is written once. A new pass is one line here,
deciding from a feature (its knob in settings.py, its field below).

External resources are imported into the graph by the renderer under the names below before
``build_frame_graph`` runs; passes get every name they read or write as an argument.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

from ..errors import ConfigError
from ..scene.model import DEFERRED_EXT_FEATURES, EXT_FEATURES, FEATURE_ALPHA_MASK, FEATURE_SHEEN
from .bindings import IDS_FORMAT, IDS_NAME, VIS_FORMAT, raster_gbuffer, visibility_gbuffer
from .clusters import reads_clusters
from .gpu_structs import CLUSTER_VIEWS, LIT_VIEWS
from .forward_mode import forward_fallback
from .hdr_format import DEFAULT_HDR_FORMAT
from .outputs import DEPTH_LINEAR, HDR, ID_OUTPUTS, OUTPUT, plan_outputs
from .passes.antialias import add_antialiased_output
from .passes.cluster_debug import ClusterHeatPass, ClusterStatsPass
from .passes.clusters import ClusterNames, ClusterPasses
from .passes.compute_raster import CellsResolvePass, ComputeVisPass, DepthAttachmentPass, hardware_masked
from .passes.debug_view import DebugViewPass
from .passes.deform import DeformPass
from .passes.depth_output import DepthOutputPass
from .passes.env_build import EnvBuildPass
from .passes.env_sheen import SheenEnvPass
from .passes.forward import ForwardDisplay, ForwardOpaquePass
from .passes.gbuffer import GBufferPass
from .passes.lighting import LightingPass
from .passes.points_lines import PointsLinesPass
from .passes.shadow import SHADOW_INFO, SHADOW_VIEWS, ShadowInputs, ShadowPass, shadow_defines
from .passes.shadow_debug import SHADOW_DEBUG_VIEWS, ShadowDebugPass
from .passes.sky import SkyPass
from .passes.tonemap import TonemapPass
from .passes.transmission import TransmissionCopyPass, TransmissionPass
from .passes.transparent import TransparentPass
from .passes.visibility import ResolvePass, VisibilityPass

# Names of the resources the renderer imports (the plan rebinds them when their objects change);
# OUTPUT (the display target) and HDR come from outputs.py, with every other output's texture.
LIGHTS = "lights"
SPOTS = "spots"  # the spot lights' cones (LightBuffer.spots)
ENV_CUBE = "env.cube"  # radiance cube: the sky (mip 0)
ENV_SPECULAR = "env.specular"  # GGX-prefiltered cube: specular IBL
ENV_SHEEN = "env.sheen"  # Charlie-prefiltered cube: sheen IBL (only frames with sheen and an environment)
BRDF_LUT = "brdf_lut"  # the BRDF lookup table (render/brdf_lut.py): only frames with material extensions
VERTICES = "scene.vertices"  # the geometry pool's vertex buffer (the deformation pass writes its deformed region)
__all__ = ["DEPTH_LINEAR", "ENV_CUBE", "ENV_SHEEN", "ENV_SPECULAR", "HDR", "LIGHTS", "OUTPUT", "VERTICES",
           "FrameFeatures", "build_frame_graph"]
SHADOW_IMPORTS = (SHADOW_INFO, SHADOW_VIEWS)  # the shadow system's records (render/shadows/system.py)
DISPLAY_OUTPUTS = frozenset({"color", "depth", "range"})  # what a forward frame can give without its HDR image


@dataclass(frozen=True)
class FrameFeatures:
    """Everything that decides a frame's passes, resources and shader permutations."""

    size: tuple  # internal (G-buffer) size: output size x render_scale
    output_size: tuple
    output_format: str
    output_storage: bool  # the output can be written by a compute pass (rgba8unorm + STORAGE_BINDING)
    want_hdr: bool  # keep the HDR image readable after the frame
    view: str  # "final" or a debug view
    geometry: str  # "raster" | "visibility" | "compute" | "forward" (resolved from "auto" per adapter; forward
    #                only where the frame needs no G-buffer: forward_mode.py)
    lighting: str  # "compute" | "fragment" (resolved from "auto" per adapter)
    normal_encoding: str
    emissive_format: str | None  # None: no material emits
    lights: bool  # punctual lights exist
    env: int | None  # identity of the frame's EnvironmentMaps (a new one is a new plan), None without
    env_built: bool
    opaque_permutations: tuple  # sorted material feature sets of the opaque batches
    blend_permutations: tuple  # ... and of the BLEND batches
    keep_gbuffer: bool  # mark the G-buffer as outputs (never aliased, readable after the frame)
    deform: bool = False  # skinned / morphed draws: their vertices are deformed in compute first
    raster_mode: str = "atomic64"  # geometry "compute": "atomic64" or "two-pass" (no 64-bit atomics)
    tonemap: str = "neutral"  # the operator: a shader define of the tonemap pass (see passes/tonemap.py)
    antialias: str = "none"  # settings.ANTIALIAS_MODES; the renderer passes "none" for debug views
    outputs: frozenset = frozenset({"color"})  # outputs.py names the frame must keep readable
    point_line_permutations: tuple = ()  # (mode, sorted features) of the point and line batches
    transparent_background: bool = False  # empty pixels: colour 0, alpha 0 (no sky, no background colour)
    transmission_permutations: tuple = ()  # ... of the KHR_materials_transmission batches
    light_capacity: int = 0  # lights the cluster buffers hold (clusters.light_capacity: a power of two)
    cluster_stats: bool = False  # lights-per-pixel statistics into "clusters.stats" (the benchmark's)
    light_loop: str = "compacted"  # "compacted" | "direct" | "window" (resolved from "auto": clusters.py)
    spots: bool = True  # any punctual light is a spot (LightBuffer.has_spots): the shaders test spot cones
    shadows: object = None  # shadows.ShadowFeatures (atlas size, filter), None when no light casts
    sheen_built: bool = False  # the environment's sheen cube is built (no env.sheen pass in the plan)
    dfg: str = "table"  # the IBL's DFG source bound as env_dfg (environment/dfg.py DFG_MODES)
    hdr_format: str = DEFAULT_HDR_FORMAT  # the HDR target's (hdr_format.py): every pass that reads or writes it

    @property
    def ext_features(self) -> frozenset:
        """The deferred KHR_materials_* lobes of the opaque batches (the G-buffer's extension target)."""
        return frozenset().union(*self.opaque_permutations) & DEFERRED_EXT_FEATURES

    @property
    def needs_lut(self) -> bool:
        perms = self.opaque_permutations + self.blend_permutations + self.transmission_permutations
        return bool(self.transmission_permutations) or any(f in EXT_FEATURES for p in perms for f in p)

    @property
    def sheen_env(self) -> bool:
        """An environment lights a sheen material: the frame builds and binds the sheen cube."""
        perms = self.opaque_permutations + self.blend_permutations + self.transmission_permutations
        return self.env is not None and any(FEATURE_SHEEN in p for p in perms)

    @property
    def blend(self) -> bool:
        return bool(self.blend_permutations)

    @property
    def forward_display(self) -> bool:
        """The forward pass writes the display image itself (tonemap and encode in its fragment shader, the sky
        as its last draw; no HDR target, no sky or tonemap pass): a forward frame whose HDR image nothing else reads
        or draws into (no BLEND, transmission, anti-aliasing, render scale, HDR output) and whose output the tonemap
        would write as an attachment (a storage output, written by the compute tonemap, may have no
        render-attachment usage). Measured on llvmpipe (passes/forward.py)."""
        return (self.geometry == "forward" and self.antialias == "none" and not self.want_hdr and not self.blend
                and not self.transmission_permutations and tuple(self.size) == tuple(self.output_size)
                and not set(self.outputs) - DISPLAY_OUTPUTS and not self.tonemap_compute)

    @property
    def tonemap_compute(self) -> bool:
        return self.output_storage and self.lighting == "compute"

    def gbuffer(self):
        """The G-buffer contract of this frame (bindings.GBuffer)."""
        ext = bool(self.ext_features)
        if self.geometry == "compute":  # ids (draw + 1, r32uint: GL stores no rg32uint) only when asked for
            gb = visibility_gbuffer(self.normal_encoding, self.emissive_format is not None, ext)
            return replace(gb, ids=IDS_NAME if self.outputs & ID_OUTPUTS else None)
        if self.geometry == "visibility":
            return visibility_gbuffer(self.normal_encoding, self.emissive_format is not None, ext)
        return raster_gbuffer(self.normal_encoding, self.emissive_format, ext, ids=bool(self.outputs & ID_OUTPUTS))


def build_frame_graph(graph, f: FrameFeatures) -> dict:
    """Add the passes ``f`` needs to ``graph`` (whose imports the renderer made); returns name -> pass."""
    if f.geometry == "forward":  # the renderer falls back first (forward_mode.resolve_geometry); features made
        why = forward_fallback(f.view, f.outputs, f.keep_gbuffer, f.cluster_stats,  # otherwise get the reason,
                               bool(f.point_line_permutations))  # not a graph missing the G-buffer it reads
        if why:
            raise ConfigError(f"geometry 'forward' cannot build this frame: {why}")
    passes = {}

    def add(p):
        passes[p.name] = p.add_to(graph)
        return p

    env = ENV_SPECULAR if f.env is not None else None
    lights = LIGHTS if f.lights else None
    if f.deform:
        add(DeformPass(VERTICES))
    if f.env is not None and not f.env_built:
        add(EnvBuildPass(ENV_CUBE, ENV_SPECULAR))
    sheen = ENV_SHEEN if f.sheen_env else None
    if f.sheen_env and not f.sheen_built:  # built once per environment; later plans only read it
        add(SheenEnvPass(ENV_CUBE, ENV_SHEEN))
    gb = f.gbuffer()
    depth_attachment = gb.depth  # what hardware depth tests (BLEND, the fragment path's sky) use
    lit = f.view in LIT_VIEWS
    check = f.view == "cluster_error"  # clustered minus brute-force lighting, no sky
    sky = ENV_CUBE if env and not check and not f.transparent_background else None
    if f.geometry == "visibility":
        add(VisibilityPass(f.opaque_permutations, depth=gb.depth))
        add(ResolvePass(gb, frozenset().union(*f.opaque_permutations)))
    elif f.geometry == "compute":
        raster = add(ComputeVisPass(f.size, mode=f.raster_mode))
        masked = tuple(p for p in f.opaque_permutations if FEATURE_ALPHA_MASK in p)
        if masked:
            add(VisibilityPass(masked, vis="vis.hw", depth="depth.hw", select=hardware_masked, name="vis.masked"))
        add(CellsResolvePass(gb, frozenset().union(*f.opaque_permutations), raster,
                             *(("vis.hw", "depth.hw") if masked else ()), ids=gb.ids))
        if f.point_line_permutations or (lit and (f.blend or f.transmission_permutations
                                                  or (sky and f.lighting == "fragment"))):
            depth_attachment = add(DepthAttachmentPass(gb.depth, "depth.attachment")).target
    elif f.geometry != "forward":  # forward: the opaque batches are shaded where the lighting would run
        add(GBufferPass(gb, f.opaque_permutations))
    if f.point_line_permutations:
        ids_format = VIS_FORMAT if f.geometry == "visibility" else (IDS_FORMAT if gb.ids else None)
        add(PointsLinesPass(gb, f.point_line_permutations, ids_format, depth=depth_attachment))
        gb = replace(gb, depth=depth_attachment)  # the compute path: later passes read the points' depth too
    clusters = None
    if lights and (lit or f.view in CLUSTER_VIEWS):
        # A light-window frame shades every light from its uniform window: no clusters to build, unless a pass
        # here reads them (the heat views, the statistics; the renderer then resolves no window: clusters.py).
        built = f.light_loop != "window" or reads_clusters(f.view, f.cluster_stats)
        clusters = ClusterNames(lights=LIGHTS, spots=SPOTS, built=built, has_spots=f.spots)
        if built:
            passes["clusters"] = ClusterPasses(f.size, f.light_capacity, clusters).add_to(graph)
    shadows = None
    if f.shadows is not None and (f.view == "final" or f.view in SHADOW_DEBUG_VIEWS):
        shadows = ShadowInputs(shadow_defines(f.shadows), add(ShadowPass(f.shadows.atlas, f.shadows.casters)).atlas)
    if f.view in SHADOW_DEBUG_VIEWS:
        add(ShadowDebugPass(f.view, gb, shadows, OUTPUT, f.output_format))
    elif f.view in CLUSTER_VIEWS:
        add(ClusterHeatPass(gb, clusters, OUTPUT, f.output_format))
    elif not lit:
        add(DebugViewPass(gb, OUTPUT, f.output_format))
    else:
        hdr = HDR if f.antialias in ("none", "fxaa") else "hdr.samples"  # SSAA: resolved into HDR below
        lut = BRDF_LUT if f.needs_lut else None
        if f.geometry == "forward":
            display = (ForwardDisplay(f.output_format, f.tonemap, f.transparent_background, f.hdr_format)
                       if f.forward_display else None)
            add(ForwardOpaquePass(f.opaque_permutations, lights, env, OUTPUT if display else hdr, gb.depth, lut,
                                  clusters=clusters, light_loop=f.light_loop, shadows=shadows, sheen=sheen,
                                  hdr_format=f.hdr_format, display=display, sky=sky))
        else:
            add(LightingPass(f.lighting, gb, lights, env, output=hdr, sky=sky, lut=lut,
                             ext_features=f.ext_features, clusters=clusters, check=check, light_loop=f.light_loop,
                             shadows=shadows, sheen=sheen, hdr_format=f.hdr_format))
        if sky and (f.lighting == "fragment" or f.geometry == "forward") and not f.forward_display:
            # (the compute lighting shades empty pixels itself; the forward pass into the display draws its sky)
            add(SkyPass(sky, hdr, depth_attachment, hdr_format=f.hdr_format))
        if f.transmission_permutations and not check:  # (cluster_error: the error of the other passes)
            add(TransmissionCopyPass(hdr, hdr_format=f.hdr_format))
            add(TransmissionPass(f.transmission_permutations, lights, env, hdr, depth_attachment, lut,
                                 clusters=clusters, light_loop=f.light_loop, shadows=shadows, sheen=sheen,
                                 hdr_format=f.hdr_format))
        if f.blend:
            add(TransparentPass(f.blend_permutations, lights, env, hdr, depth_attachment, lut, clusters=clusters,
                                check=check, light_loop=f.light_loop, shadows=shadows, sheen=sheen,
                                hdr_format=f.hdr_format))
        if f.cluster_stats and clusters is not None:
            add(ClusterStatsPass(gb, clusters))
        if f.forward_display:
            pass  # the forward pass wrote OUTPUT
        elif f.antialias == "none":
            add(TonemapPass(HDR, OUTPUT, f.output_format, compute=f.tonemap_compute, operator=f.tonemap,
                            alpha=f.transparent_background))
        else:  # the SSAA resolve, the tonemap, FXAA (passes/antialias.py)
            add_antialiased_output(add, f, hdr, HDR, OUTPUT)
        if f.want_hdr:
            graph.mark_output(HDR)
    if f.outputs & {"depth", "range"}:
        add(DepthOutputPass(gb.depth, DEPTH_LINEAR))
    # What the frame hands back: only these are kept; passes nobody reads from are culled (a depth-only
    # frame runs no lighting or tonemap).
    for name in plan_outputs(f.outputs, gb):
        graph.mark_output(name)
    if f.keep_gbuffer:
        for name in gb.reads():
            graph.mark_output(name)
    return passes
