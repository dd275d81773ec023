"""Every bind group the renderer's shaders use, declared once, and the G-buffer contract.

The shared groups (``FRAME_GROUP``, ``SCENE_GROUP``, ``GBUFFER_GROUP``, ``LIGHTS_ENV_GROUP``) and each shader's
``ShaderLayout`` are declared here; the WGSL ``@group/@binding`` lines are generated from them
(``gen_layout_<shader>.wgsl``, see benzin/gpu/bindings.py), so Python and WGSL cannot drift. A pass
builds its pipeline config from ``LAYOUT.groups(defines)`` and its bind groups with
``GROUP.bind(device, {slot: resource}, defines)``.

The G-buffer contract (``GBuffer``): the names, formats and encodings the geometry passes write and
the passes after them read, for both geometry paths (raster G-buffer, visibility buffer + resolve).
"""

from __future__ import annotations

from dataclasses import dataclass

from ..gpu.bindings import ExternalGroup, Group, ShaderLayout, Slot
from ..gpu.pipelines import COMPUTE, FRAGMENT
from . import gpu_structs  # noqa: F401  (registers gen_structs.wgsl, which every layout includes)
from .gpu_structs import WINDOW_LIGHTS
from .hdr_format import DEFAULT_HDR_FORMAT

# --- shared groups ------------------------------------------------------------------------------
# Frame constants and the view they are drawn from (a shadow pass binds a light's View instead).
FRAME_GROUP = Group("frame", Slot("frame", "uniform", "Frame"), Slot("view", "uniform", "View"))
# The geometry pool, the per-draw records and the materials (vertex pulling; indices for the
# visibility-buffer passes, which pull them themselves); with MATERIAL_WINDOW the one material of the batch
# drawn (a dynamic offset into MaterialTable.windows.buffer: passes/batch_material.py MaterialBinder).
SCENE_GROUP = Group(
    "scene",
    Slot("vertices", "read-only-storage", "array<Vertex>"),
    Slot("draws", "read-only-storage", "array<Draw>"),
    Slot("materials", "read-only-storage", "array<Material>"),
    Slot("indices", "read-only-storage", "array<u32>"),
    Slot("material_ext", "read-only-storage", "array<MaterialExt>"),  # one row per material (extensions)
    Slot("material_window", "uniform", "MaterialWindow", when="MATERIAL_WINDOW", visibility=FRAGMENT, dynamic=True),
)
SCENE_GROUP_INDEX = 1  # the group index of SCENE_GROUP in every layout that has it (the window's rebinding)
# The descriptor tables (bindless texture emulation): layout and WGSL come from the DescriptorManager.
TEXTURE_TABLES = ExternalGroup("textures", "gen_textures.wgsl")
TEXTURE_TABLES_INDEX = 2  # the group index every layout gives it (the generated WGSL is made for this index)
# The G-buffer as the passes after the geometry read it: textureLoad only, so any float format works
# (sRGB targets decode on load); depth as an unfilterable float (GLSL cannot textureLoad a depth texture).
GBUFFER_GROUP = Group(
    "gbuffer",
    Slot("gb_albedo", "unfilterable-texture"),
    Slot("gb_normal", "unfilterable-texture"),
    Slot("gb_material", "unfilterable-texture"),
    Slot("gb_depth", "unfilterable-texture"),
    Slot("gb_emissive", "unfilterable-texture", when="EMISSIVE_TARGET"),
    # KHR_materials_* lobes (common_brdf_ext.wgsl): the packed per-pixel values and the extension rows
    Slot("gb_ext", "uint-texture", when="MATERIAL_EXT"),
    Slot("material_ext", "read-only-storage", "array<MaterialExt>", when="MATERIAL_EXT"),
)
# Punctual lights with their clusters and the environment (specular cube, its sampler, SH irradiance),
# each only when the frame has them; with SKY also the radiance cube the sky is drawn from (common_sky.wgsl);
# with SHADOWS the shadow atlas (compared, and with SHADOW_RAW also read raw, for the PCSS blocker search:
# two views of one depth texture), its views and knobs (common_shadow.wgsl).
LIGHTS_ENV_GROUP = Group(
    "lights_env",
    Slot("lights", "read-only-storage", "array<Light>", when="LIGHTS"),
    Slot("spots", "read-only-storage", "array<Spot>", when="LIGHTS"),
    # The light clusters (render/clusters.py, wgsl/common_clusters.wgsl), built by the cluster passes; CLUSTERS is
    # LIGHTS but for a light-window frame, which builds none (passes/lighting.py lights_env_defines).
    Slot("clusters", "uniform", "ClusterInfo", when="CLUSTERS"),
    Slot("cluster_offsets", "read-only-storage", "array<u32>", when="CLUSTERS"),
    Slot("cluster_indices", "read-only-storage", "array<u32>", when="CLUSTERS"),
    Slot("light_spheres", "read-only-storage", "array<vec4<f32>>", when="CLUSTERS"),
    # A small light set's records in a uniform array (clusters.py WINDOW_LIGHTS, light_loop "window")
    Slot("light_window", "uniform", f"array<Light, {WINDOW_LIGHTS}>", when="LIGHT_WINDOW"),
    Slot("env_cube", "texture", view_dimension="cube", when="ENV"),
    Slot("env_sampler", "sampler", when="ENV"),
    Slot("env_sh", "uniform", "EnvSH", when="ENV"),
    Slot("env_dfg", "texture", when="ENV"),  # the float64 DFG table (environment/dfg.py)
    Slot("sky_cube", "texture", view_dimension="cube", when="SKY"),
    Slot("env_sheen", "texture", view_dimension="cube", when="SHEEN_ENV"),  # environment/sheen_cube.py
    # the BRDF lookup table (brdf_lut.wgsl) and, for the transmission pass, the opaque image behind
    Slot("brdf_lut", "texture", when="BRDF_LUT"),
    Slot("lut_sampler", "sampler", when="BRDF_LUT"),
    Slot("transmission_src", "texture", when="TRANSMISSION"),
    Slot("shadow_atlas", "depth-texture", when="SHADOWS"),
    Slot("shadow_compare", "comparison-sampler", when="SHADOWS"),
    Slot("shadow_info", "uniform", "ShadowInfo", when="SHADOWS"),
    Slot("shadow_views", "read-only-storage", "array<ShadowView>", when="SHADOWS"),
    Slot("shadow_depth", "unfilterable-texture", when="SHADOW_RAW"),
)

# --- pass-private groups --------------------------------------------------------------------------
# The HDR target's storage slots take the frame's format from the HDR_FORMAT define (hdr_format.py hdr_defines)
HDR_FORMAT = DEFAULT_HDR_FORMAT
HDR_OUT_GROUP = Group("hdr_out", Slot("hdr_out", "storage-texture", format=HDR_FORMAT, format_define="HDR_FORMAT",
                                      visibility=COMPUTE))
TONEMAP_GROUP = Group(
    "tonemap_io",
    Slot("hdr", "texture"),
    Slot("hdr_sampler", "sampler"),  # bilinear: upscales when render_scale < 1
    Slot("ldr_out", "storage-texture", format="rgba8unorm", when="TONEMAP_CS", visibility=COMPUTE),
)
# Anti-aliasing (passes/antialias.py): the SSAA resolve reads the supersampled HDR (textureLoad) and writes HDR_OUT;
# FXAA samples the tonemapped image bilinearly and writes the output (by attachment, or as storage with FXAA_CS).
AA_RESOLVE_GROUP = Group("aa_resolve", Slot("hdr_samples", "unfilterable-texture", visibility=COMPUTE))
FXAA_GROUP = Group(
    "fxaa",
    Slot("ldr", "texture"),
    Slot("ldr_sampler", "sampler"),
    Slot("fxaa_out", "storage-texture", format="rgba8unorm", when="FXAA_CS", visibility=COMPUTE),
)
# The deformation pass (passes/deform.py, wgsl/deform.wgsl): the geometry pool it writes, the jobs, this
# frame's list of jobs to redo, the static influences and morph deltas, the palettes and morph weights.
DEFORM_GROUP = Group(
    "deform",
    Slot("vertices", "storage", "array<Vertex>", visibility=COMPUTE),
    Slot("deform_jobs", "read-only-storage", "array<DeformJob>", visibility=COMPUTE),
    Slot("deform_dirty", "read-only-storage", "array<vec2<u32>>", visibility=COMPUTE),
    Slot("deform_influences", "read-only-storage", "array<u32>", visibility=COMPUTE),
    Slot("deform_deltas", "read-only-storage", "array<f32>", visibility=COMPUTE),
    Slot("deform_pose", "read-only-storage", "array<vec4<f32>>", visibility=COMPUTE),
)
# The transmission pass's mip chain of the opaque image (passes/transmission.py, wgsl/transmission_mips.wgsl).
MIPS_GROUP = Group(
    "transmission_mips",
    Slot("mip_src", "texture", visibility=COMPUTE, when="LEVEL0"),
    Slot("mip_prev", "storage-texture", format=HDR_FORMAT, format_define="HDR_FORMAT", access="read-only",
         visibility=COMPUTE, when="LEVELK"),
    Slot("mip_dst", "storage-texture", format=HDR_FORMAT, format_define="HDR_FORMAT", visibility=COMPUTE),
)
# The cluster passes (render/passes/clusters.py): assignment (both phases) and the prefix sum.
CLUSTER_ASSIGN_GROUP = Group(
    "cluster_assign",
    Slot("lights", "read-only-storage", "array<Light>", visibility=COMPUTE),
    Slot("clusters", "uniform", "ClusterInfo", visibility=COMPUTE),
    Slot("phase", "uniform", "vec4<u32>", visibility=COMPUTE),  # x: 0 count, 1 fill
    Slot("cluster_counts", "storage", "array<atomic<u32>>", visibility=COMPUTE),
    Slot("light_spheres", "storage", "array<vec4<f32>>", visibility=COMPUTE),
    Slot("big_lights", "storage", "array<u32>", visibility=COMPUTE),
    Slot("cluster_offsets", "read-only-storage", "array<u32>", visibility=COMPUTE),
    Slot("cluster_indices", "storage", "array<u32>", visibility=COMPUTE),
)
CLUSTER_SCAN_GROUP = Group(
    "cluster_scan",
    Slot("data", "storage", "array<u32>", visibility=COMPUTE),
    Slot("sums", "storage", "array<u32>", visibility=COMPUTE),
    Slot("params", "uniform", "vec4<u32>", visibility=COMPUTE),  # x: values to read, y: values to write
)
# The shadow pass: the culled draw indices of every tile (the vertex shader reads its draw through them).
SHADOW_CASTERS_GROUP = Group("shadow_casters", Slot("shadow_casters", "read-only-storage", "array<u32>"))
SKY_GROUP = Group("sky", Slot("sky_cube", "texture", view_dimension="cube", visibility=FRAGMENT),
                  Slot("env_sampler", "sampler", visibility=FRAGMENT))

# --- the G-buffer contract ------------------------------------------------------------------------
GBUFFER_ALBEDO = "rgba8unorm-srgb"  # base colour (sRGB-encoded), occlusion in alpha
GBUFFER_MATERIAL = "rgba8unorm"  # roughness, metallic, unlit flag, coverage
GBUFFER_EMISSIVE = "rgba16float"  # fallback; see emissive_format()
# The material extensions' per-pixel values, only when an opaque material has a deferred extension
# (clearcoat, sheen, specular, iridescence, ior): packed words, layout in common_brdf_ext.wgsl (16 B/pixel).
GBUFFER_EXT = "rgba32uint"
DEPTH_FORMAT = "depth32float"  # reversed-Z (1 near, 0 far), cleared to 0, compare "greater"
# Normal encodings (a quality/speed knob): name -> (raster G-buffer format, shader defines).
NORMAL_ENCODINGS = {
    "xyz16f": ("rgba16float", {}),
    "oct16f": ("rg16float", {"NORMAL_OCT": 1}),
    "oct8": ("rg8unorm", {"NORMAL_OCT": 1, "NORMAL_UNORM": 1}),
}
# The visibility path writes the G-buffer from compute: storage-capable formats only (rgba8unorm-srgb,
# rg16float, rg8unorm and rg11b10ufloat are not storable), normals oct in xy or xyz of rgba16float.
VIS_FORMAT = "rg32uint"  # (draw + 1, triangle) per pixel
VIS_NAME = "vis"
IDS_FORMAT = "r32uint"  # raster and compute paths: draw + 1 per pixel, only when ids are asked for
IDS_NAME = "gb.ids"
DEPTH_LINEAR_FORMAT = "r32float"  # the depth output: distance along the camera axis
VIS_ALBEDO = "rgba16float"
VIS_NORMAL = "rgba16float"
VIS_MATERIAL = "rgba8unorm"
VIS_EMISSIVE = "rgba16float"


def emissive_format(device) -> str:
    """rg11b10ufloat (4 B/pixel) where it is renderable, else rgba16float (8 B/pixel).

    Emission is non-negative HDR, so the unsigned 11/11/10-bit floats (max 65000) hold it; on the
    H100 the G-buffer pass is bound by bytes written per pixel (~0.06 ms per byte at 1080p).
    """
    return "rg11b10ufloat" if device.has("rg11b10ufloat-renderable") else GBUFFER_EMISSIVE


@dataclass(frozen=True)
class GBuffer:
    """The G-buffer of one frame: resource names, their formats and the defines that decode them.

    ``formats`` maps each name to its format; ``emissive`` is None when no material emits. The
    readers bind ``reads()`` in GBUFFER_GROUP's slot order and compile with ``defines``.
    """

    formats: tuple  # ((name, format), ...) in write order: albedo, normal, material[, emissive]
    depth: str = "depth"
    emissive: str | None = None
    defines: tuple = ()  # sorted (name, value): NORMAL_OCT, NORMAL_UNORM, EMISSIVE_TARGET, MATERIAL_EXT
    albedo: str = "gb.albedo"
    normal: str = "gb.normal"
    material: str = "gb.material"
    ext: str | None = None  # "gb.ext" when MATERIAL_EXT
    ids: str | None = None  # per-pixel draw + 1 (instance/semantic outputs): "gb.ids" (raster, compute) or "vis"

    @property
    def colors(self) -> list:
        """The colour targets in write order (albedo, normal, material[, emissive])."""
        return [n for n, _ in self.formats]

    def format(self, name: str) -> str:
        return dict(self.formats)[name]

    def reads(self) -> list:
        """Names in GBUFFER_GROUP's slot order: albedo, normal, material, depth[, emissive][, ext]."""
        return ([self.albedo, self.normal, self.material, self.depth] + ([self.emissive] if self.emissive else [])
                + ([self.ext] if self.ext else []))

    def resources(self, ctx) -> dict:
        """GBUFFER_GROUP's slots -> this frame's views (for ``GBUFFER_GROUP.bind``)."""
        slots = [s.name for _, s in GBUFFER_GROUP.present(dict(self.defines))]
        res = dict(zip(slots, (ctx.view(n) for n in self.reads())))
        if self.ext:
            res["material_ext"] = ctx.extra.scene.materials.ext_buffer
        return res

    @property
    def define_dict(self) -> dict:
        return dict(self.defines)


def _defines(d: dict) -> tuple:
    return tuple(sorted((k, str(v)) for k, v in d.items()))


def _with_ext(formats: list, d: dict, ext: bool) -> str | None:
    if not ext:
        return None
    d["GB_EXT_LOCATION"] = len(formats)  # its colour attachment location (gbuffer_write.wgsl)
    formats.append(("gb.ext", GBUFFER_EXT))
    d["MATERIAL_EXT"] = 1
    return "gb.ext"


def raster_gbuffer(normal_encoding: str, emissive_fmt: str | None, ext: bool = False,
                   ids: bool = False) -> GBuffer:
    """The raster path's G-buffer (bytes per pixel with oct16f normals: 4 + 4 + 4 + 4 depth, +4 emission,
    +16 material extensions, +4 ids when the frame asks for instance or semantic ids)."""
    fmt, defines = NORMAL_ENCODINGS[normal_encoding]
    formats = [("gb.albedo", GBUFFER_ALBEDO), ("gb.normal", fmt), ("gb.material", GBUFFER_MATERIAL)]
    d = dict(defines)
    if emissive_fmt:
        formats.append(("gb.emissive", emissive_fmt))
        d["EMISSIVE_TARGET"] = 1
    ext_name = _with_ext(formats, d, ext)
    return GBuffer(tuple(formats), emissive="gb.emissive" if emissive_fmt else None, defines=_defines(d),
                   ext=ext_name, ids=IDS_NAME if ids else None)


def visibility_gbuffer(normal_encoding: str, emissive: bool, ext: bool = False) -> GBuffer:
    """The visibility path's G-buffer, written by the resolve kernel (storage formats; rgba32uint is one)."""
    formats = [("gb.albedo", VIS_ALBEDO), ("gb.normal", VIS_NORMAL), ("gb.material", VIS_MATERIAL)]
    d = {"NORMAL_OCT": 1} if normal_encoding != "xyz16f" else {}
    if emissive:
        formats.append(("gb.emissive", VIS_EMISSIVE))
        d["EMISSIVE_TARGET"] = 1
    ext_name = _with_ext(formats, d, ext)
    return GBuffer(tuple(formats), emissive="gb.emissive" if emissive else None, defines=_defines(d),
                   ext=ext_name, ids=VIS_NAME)


# --- shader layouts (one per entry shader; the WGSL includes gen_layout_<name>.wgsl) --------------
# gbuffer.wgsl, vis.wgsl, points_lines.wgsl
GEOMETRY_LAYOUT = ShaderLayout("geometry", FRAME_GROUP, SCENE_GROUP, TEXTURE_TABLES)
SHADOW_LAYOUT = ShaderLayout("shadow", FRAME_GROUP, SCENE_GROUP, TEXTURE_TABLES, SHADOW_CASTERS_GROUP)
FORWARD_LAYOUT = ShaderLayout("forward", FRAME_GROUP, SCENE_GROUP, TEXTURE_TABLES, LIGHTS_ENV_GROUP)
VIS_RESOLVE_GROUP = Group(
    "resolve_out",
    Slot("vis", "uint-texture", visibility=COMPUTE),
    Slot("out_albedo", "storage-texture", format=VIS_ALBEDO, visibility=COMPUTE),
    Slot("out_normal", "storage-texture", format=VIS_NORMAL, visibility=COMPUTE),
    Slot("out_material", "storage-texture", format=VIS_MATERIAL, visibility=COMPUTE),
    Slot("out_emissive", "storage-texture", format=VIS_EMISSIVE, when="EMISSIVE_TARGET", visibility=COMPUTE),
    Slot("out_ext", "storage-texture", format=GBUFFER_EXT, when="MATERIAL_EXT", visibility=COMPUTE),
)
VIS_RESOLVE_LAYOUT = ShaderLayout("vis_resolve", FRAME_GROUP, SCENE_GROUP, TEXTURE_TABLES, VIS_RESOLVE_GROUP)
LIGHTING_FS_LAYOUT = ShaderLayout("lighting_fs", FRAME_GROUP, GBUFFER_GROUP, LIGHTS_ENV_GROUP)
LIGHTING_CS_LAYOUT = ShaderLayout("lighting_cs", FRAME_GROUP, GBUFFER_GROUP, LIGHTS_ENV_GROUP, HDR_OUT_GROUP)
DEBUG_VIEW_LAYOUT = ShaderLayout("debug_view", FRAME_GROUP, GBUFFER_GROUP)
CLUSTER_ASSIGN_LAYOUT = ShaderLayout("cluster_assign", FRAME_GROUP, CLUSTER_ASSIGN_GROUP)
CLUSTER_SCAN_LAYOUT = ShaderLayout("cluster_scan", CLUSTER_SCAN_GROUP)
CLUSTER_STATS_GROUP = Group("cluster_stats", Slot("stats", "storage", "array<atomic<u32>>", visibility=COMPUTE,
                                                 when="STATS"))
CLUSTER_DEBUG_LAYOUT = ShaderLayout("cluster_debug", FRAME_GROUP, GBUFFER_GROUP, LIGHTS_ENV_GROUP, CLUSTER_STATS_GROUP)
SHADOW_DEBUG_LAYOUT = ShaderLayout("shadow_debug", FRAME_GROUP, GBUFFER_GROUP, LIGHTS_ENV_GROUP)
TONEMAP_LAYOUT = ShaderLayout("tonemap", FRAME_GROUP, TONEMAP_GROUP)
SKY_LAYOUT = ShaderLayout("sky", FRAME_GROUP, SKY_GROUP)
DEFORM_LAYOUT = ShaderLayout("deform", DEFORM_GROUP)
AA_RESOLVE_LAYOUT = ShaderLayout("aa_resolve", AA_RESOLVE_GROUP, HDR_OUT_GROUP)
FXAA_LAYOUT = ShaderLayout("aa_fxaa", FXAA_GROUP)
MIPS_LAYOUT = ShaderLayout("transmission_mips", MIPS_GROUP)
# The depth output: the depth buffer -> metric distance along the camera axis (passes/depth_output.py).
DEPTH_LINEAR_GROUP = Group("depth_linear", Slot("depth", "unfilterable-texture", visibility=COMPUTE),
                           Slot("out_depth", "storage-texture", format=DEPTH_LINEAR_FORMAT, visibility=COMPUTE))
DEPTH_LINEAR_LAYOUT = ShaderLayout("depth_linear", FRAME_GROUP, DEPTH_LINEAR_GROUP)

for _layout in (GEOMETRY_LAYOUT, FORWARD_LAYOUT, VIS_RESOLVE_LAYOUT, SHADOW_LAYOUT):
    assert _layout.index("textures") == TEXTURE_TABLES_INDEX, _layout.name
    assert _layout.index("scene") == SCENE_GROUP_INDEX, _layout.name
