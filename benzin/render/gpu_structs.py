"""The renderer's GPU structs, declared once here; WGSL gets them from the generated ``gen_structs.wgsl``.

Naming: matrices are target_from_source (``clip_from_rel``), so ``clip_from_rel * p`` reads right; "rel"
is camera-relative world space (world axes, origin at the eye: benzin/render/camera_relative.py).
All matrices are stored as WGSL column-major: a numpy (row-major) matrix ``M`` is written as ``M.T``.
"""

from __future__ import annotations

from ..gpu.bindings import register_generated
from ..gpu.layout import WgslStruct

# One view of the scene (the camera; later a light's view for shadows, a jittered view for TAA): its own
# uniform buffer, bound beside Frame, so a pass draws from another view by binding another View.
# Camera-relative (benzin/render/camera_relative.py): no matrix holds the eye's position; "rel" space
# has the world's axes and its origin at this view's eye; absolute positions reach the shaders as
# hi/lo pairs and are made relative with eye_hi/eye_lo (common_camera_relative.wgsl).
VIEW = WgslStruct("View", [
    ("clip_from_rel", "mat4x4<f32>"),  # projection x rotation: camera-relative world -> clip
    ("rel_from_clip", "mat4x4<f32>"),  # its inverse: pixel rays, depth -> position, sky directions
    ("view_from_clip", "mat4x4<f32>"),  # for depth -> view-space reconstruction
    ("rel_from_view", "mat4x4<f32>"),  # the camera's rotation (no translation)
    ("view_from_rel", "mat4x4<f32>"),
    ("eye_hi", "vec3<f32>"),  # the eye in world space: float32(eye) ...
    ("near", "f32"),
    ("eye_lo", "vec3<f32>"),  # ... and float32(eye - eye_hi)
    ("perspective", "u32"),  # 1: pixel rays start at the eye (rel origin); 0: parallel rays (orthographic)
    ("viewport", "vec4<f32>"),  # width, height, 1/width, 1/height of the targets drawn from this view
    ("jitter", "vec2<f32>"),  # sub-pixel offset in pixels already applied to clip_from_rel (0: none)
    ("pad0", "vec2<f32>"),
])

# Per-frame constants that do not depend on the view (one uniform buffer). Pre-exposed: every radiance
# term here (sun, ambient, background, environment) is already multiplied by ``exposure`` (in float64
# on the CPU), the shaders multiply the punctual lights and emission by it, so the HDR target holds
# radiance x 2^EV: values near 1 whatever the scene's absolute brightness, and rgba16float loses
# nothing to its 6e-5..65504 range (docs/rendering.md, "Numerical guards").
FRAME = WgslStruct("Frame", [
    ("output_viewport", "vec4<f32>"),  # output target width, height, 1/width, 1/height (render_scale)
    ("sun_direction", "vec3<f32>"),  # direction the sun light travels (world)
    ("sun_intensity", "f32"),  # lux x exposure
    ("sun_color", "vec3<f32>"),
    ("ambient", "f32"),  # constant ambient radiance factor (x albedo x occlusion) x exposure
    ("background", "vec3<f32>"),  # x exposure
    ("exposure", "f32"),  # linear multiplier = 2^EV (the tonemap does not apply it again)
    ("light_count", "u32"),
    ("env_intensity", "f32"),  # RenderSettings.env_intensity x Environment.intensity x exposure
    ("env_mips", "f32"),
    ("view_mode", "u32"),  # debug view (see debug_view.wgsl)
    ("tonemap", "u32"),
    ("light_cutoff", "f32"),  # irradiance below which an unranged light is culled (0 = exact)
    ("frame_index", "u32"),
    ("specular_aa_variance", "f32"),  # the pixel filter's variance of the specular AA, 0 = off (common_specular_aa)
])

# The environment's 9 SH irradiance coefficients (rgb in xyz), a uniform of its own.
ENV_SH = WgslStruct("EnvSH", [(f"c{i}", "vec4<f32>") for i in range(9)])

# One vertex of the geometry pool (vertex pulling): scalars only, so the stride is exactly 64 bytes.
VERTEX = WgslStruct("Vertex", [
    ("px", "f32"), ("py", "f32"), ("pz", "f32"),
    ("nx", "f32"), ("ny", "f32"), ("nz", "f32"),
    ("u0", "f32"), ("v0", "f32"),
    ("tx", "f32"), ("ty", "f32"), ("tz", "f32"), ("tw", "f32"),
    ("u1", "f32"), ("v1", "f32"),
    ("color_rg", "u32"), ("color_ba", "u32"),  # COLOR_0 as pack2x16float pairs
])

# One record per drawn instance: indexed by @builtin(instance_index). world_from_model as three rows
# (xyz: its 3x3, w: the translation's float32 part) and the translation's remainder: camera-independent,
# so a moving camera rewrites nothing; the shaders read it through draw_point_rel / draw_vector
# (common_camera_relative.wgsl).
DRAW = WgslStruct("Draw", [
    ("model_x", "vec4<f32>"),
    ("model_y", "vec4<f32>"),
    ("model_z", "vec4<f32>"),
    ("translation_lo", "vec3<f32>"),  # float64 translation - its float32 part (model_*.w)
    ("material", "u32"),
    ("normal_from_model", "mat3x3<f32>"),  # inverse-transpose of the upper 3x3
    ("flags", "u32"),  # bit 0: mirrored (negative determinant)
    ("base_vertex", "u32"),  # the primitive's first vertex in the pool (visibility-buffer vertex pulling)
    ("size", "f32"),  # points and lines: diameter / width in output pixels (Primitive.size)
    ("pad1", "u32"),
])

NO_TEXTURE = 0xFFFFFFFF

MATERIAL = WgslStruct("Material", [
    ("base_color", "vec4<f32>"),  # linear RGBA factor
    ("emissive", "vec3<f32>"),  # emissiveFactor x KHR_materials_emissive_strength
    ("alpha_cutoff", "f32"),
    ("metallic", "f32"),
    ("roughness", "f32"),
    ("normal_scale", "f32"),
    ("occlusion_strength", "f32"),
    ("textures0", "vec4<u32>"),  # base colour, metallic-roughness, normal, occlusion (texture ids)
    ("textures1", "vec4<u32>"),  # emissive, texcoord-set bits (bit i: texture i uses TEXCOORD_1), flags,
                                 # glTF sampler bits (6 a slot: wraps, mag nearest, no mips; geometry_material.wgsl)
    # KHR_texture_transform per texture slot, as the two rows of a 2x3 affine matrix.
    *[(f"uv{i}_{r}", "vec4<f32>") for i in range(5) for r in (0, 1)],
])

# One material as the raster passes read it when every draw of a batch has it (MATERIAL_WINDOW; the batch's
# row of MaterialTable.windows.buffer, bound by a dynamic offset: passes/batch_material.py): its
# Material fields at their Material offsets, then the index-table entries (pool slot, layer) of its five core
# texture slots (why: render/extraction/material_window.py).
MATERIAL_WINDOW = WgslStruct("MaterialWindow", [*MATERIAL.fields, ("entries", "array<vec4<u32>, 5>")])


def material_of_window_wgsl() -> str:
    """``fn material_of_window(w: MaterialWindow) -> Material``, generated from MATERIAL's fields."""
    args = ", ".join(f"w.{name}" for name, _ in MATERIAL.fields)
    return f"fn material_of_window(w: MaterialWindow) -> Material {{\n    return Material({args});\n}}\n"


# The PBR extensions of a material (KHR_materials_*; benzin.scene.material_ext), one row per Material row
# (row 0 and every material without extensions: flags 0). Texture slots are scene.material_ext.EXT_SLOTS.
EXT_SLOT_COUNT = 14
MATERIAL_EXT = WgslStruct("MaterialExt", [
    ("info", "vec4<u32>"),  # flags (EXT_*), texcoord-set bits (bit i: slot i uses TEXCOORD_1), sampler bits
                            # of slots 0-4 and 5-9 (6 a slot, as Material.textures1.w)
    ("info2", "vec4<u32>"),  # sampler bits of slots 10-13, -, -, -
    ("tex", "array<vec4<u32>, 4>"),  # texture ids of the 14 slots (slot i: tex[i / 4][i % 4])
    ("clearcoat", "vec4<f32>"),  # factor, roughness, normal scale, F0 of the coat (from the ior)
    ("sheen", "vec4<f32>"),  # colour factor, roughness factor
    ("specular", "vec4<f32>"),  # colour factor (may exceed 1), specular factor
    ("ior", "vec4<f32>"),  # ior, its dielectric F0 ((ior - 1) / (ior + 1))^2, dispersion, -
    ("transmission", "vec4<f32>"),  # factor, thickness factor (0: thin-walled), attenuation distance (0: none), -
    ("attenuation", "vec4<f32>"),  # attenuation colour, -
    ("iridescence", "vec4<f32>"),  # factor, ior, thickness minimum, thickness maximum (nm)
    ("anisotropy", "vec4<f32>"),  # cos(rotation), sin(rotation), strength, -
    ("diffuse_transmission", "vec4<f32>"),  # colour factor, factor
    ("xuv", f"array<vec4<f32>, {2 * EXT_SLOT_COUNT}>"),  # KHR_texture_transform: slot i's rows 2i, 2i + 1
])
EXT_FLAGS = {"CLEARCOAT": 1, "SHEEN": 2, "SPECULAR": 4, "TRANSMISSION": 8, "VOLUME": 16, "IRIDESCENCE": 32,
             "DISPERSION": 64, "ANISOTROPY": 128,
             "DIFFUSE_TRANSMISSION": 256}

MATERIAL_FLAG_DOUBLE_SIDED = 1
MATERIAL_FLAG_UNLIT = 2
MATERIAL_FLAG_MASK = 4
MATERIAL_FLAG_BLEND = 8

# A punctual light (point or spot), camera-independent, world space: 48 bytes, so a million lights are 48 MB
# to pack and upload. Its position is a hi/lo pair: shaders read it as light_position_rel(l), relative to the
# eye (common_camera_relative.wgsl). Spot cones live in their own array (spots are few; PointLightArray has
# none); the light's cull radius is computed where it is needed (light_cull_radius, common_clusters.wgsl).
LIGHT = WgslStruct("Light", [
    ("position_hi", "vec3<f32>"),
    ("range", "f32"),  # <= 0: infinite (KHR_lights_punctual without range)
    ("position_lo", "vec3<f32>"),  # float32(position - position_hi)
    ("spot", "u32"),  # NO_SPOT, or the index of its cone in the spots array
    ("color", "vec3<f32>"),  # linear colour x intensity (candela)
    ("shadow", "u32"),  # NO_SHADOW, or the light's shadow (reserved for the shadow passes; none write it yet)
])
NO_SPOT = 0xFFFFFFFF
# the light window's records (LIGHTS_ENV_GROUP light_window, 12 KB; clusters.py resolve_light_loop: measured there)
WINDOW_LIGHTS = 256
NO_SHADOW = 0xFFFFFFFF

# A spot light's cone: KHR_lights_punctual's smooth cone exactly, in u = 1 - cos(angle) (extraction/lights.py
# spot_cone; spot_attenuation in common_brdf.wgsl).
SPOT = WgslStruct("Spot", [
    ("direction", "vec3<f32>"),  # the direction the light points (world)
    ("scale", "f32"),  # 1 / (u_outer - u_inner)
    ("offset", "f32"),  # u_outer * scale
    ("pad0", "f32"),
    ("pad1", "f32"),
    ("pad2", "f32"),
])

# One deformation job of the skinning/morph pass (wgsl/deform.wgsl): a primitive of one pose, its rest
# vertices at ``src`` in the geometry pool morphed then skinned into ``dst`` (docs/animation.md).
DEFORM_JOB = WgslStruct("DeformJob", [
    ("src", "u32"),  # first rest vertex in the pool
    ("dst", "u32"),  # first deformed vertex in the pool (the draw's base_vertex)
    ("count", "u32"),  # vertices
    ("flags", "u32"),  # bit 0: flat normals (recomputed per deformed triangle)
    ("influences", "u32"),  # first word of the vertices' influences (deform_influences), K * 3/2 words each
    ("k", "u32"),  # influences per vertex: 0 (morph only), 4 or 8
    ("palette", "u32"),  # first joint of the skin in deform_pose (3 vec4 rows per joint)
    ("targets", "u32"),  # morph targets T (0: none)
    ("weights", "u32"),  # first of the T morph weights in deform_pose (a float index)
    ("dpos", "u32"),  # first float of the (T, N, 3) position deltas in deform_deltas
    ("dnrm", "u32"),  # ... normal deltas, DEFORM_NONE when absent
    ("dtan", "u32"),  # ... tangent deltas, DEFORM_NONE when absent
])
DEFORM_NONE = 0xFFFFFFFF

# The light clusters of one frame (render/clusters.py): a pyramid of view-space froxel grids. Level 0 has
# tiles of 2^tile_log2 pixels and `slices` depth slices; each level above halves every axis, the top one
# is a single cell holding the lights that reach everywhere.
CLUSTER_INFO = WgslStruct("ClusterInfo", [
    ("pixel_map", "vec4<f32>"),  # pixel x = a.x * tx + a.y, pixel y = a.z * ty + a.w (t: x/depth, or x orthographic)
    ("depth_map", "vec4<f32>"),  # d0, slice scale, visible near depth, 1 = orthographic (linear slices)
    ("grid", "vec4<u32>"),  # level-0 tiles x, tiles y, slices, tile_log2
    ("counts", "vec4<u32>"),  # levels, cells, small-light cell budget, big-light cell budget
    ("screen", "vec4<f32>"),  # width, height, radius padding (relative), radius padding (absolute)
    ("level_base0", "vec4<u32>"),  # first cell of each level (levels 0..15)
    ("level_base1", "vec4<u32>"),
    ("level_base2", "vec4<u32>"),
    ("level_base3", "vec4<u32>"),
])
# Words after the cell counts (wgsl/cluster_assign.wgsl): the mask of occupied levels, the big-light count,
# and the indirect dispatch (x, y, z) of the big-light pass.
CLUSTER_META_WORDS = 8
CLUSTER_META_MASK = 0
CLUSTER_META_BIG = 1
CLUSTER_META_DISPATCH = 4  # 16-byte aligned

# Debug views (Frame.view_mode): the thesis's list.
VIEW_MODES = ("final", "albedo", "normal", "emissive", "roughness", "metalness", "occlusion", "depth", "position",
              "lights", "clusters", "cluster_error",
              "cascades", "shadow_atlas")  # the last two: shadow debug views (passes/shadow_debug.py)
# Views of the light clusters (render/passes/cluster_debug.py): heat maps of the lights that reach each pixel
# and of the candidates its clusters hold; "cluster_error" is the lit frame's punctual-light sum against brute
# force (relative difference per channel, in the HDR image).
CLUSTER_VIEWS = ("lights", "clusters")
LIT_VIEWS = ("final", "cluster_error")  # the views that run the lighting (and write the HDR image)
# One shadow-map view (a sun cascade, a spot light, a cube face of a point light): a tile of the shadow atlas.
# Matrices go from the *camera's* view space (composed in float64 on the CPU: camera-relative, precise far
# from the origin); light space looks down -Z like every benzin view.
SHADOW_VIEW = WgslStruct("ShadowView", [
    ("light_from_view", "mat4x4<f32>"),  # camera view space -> light space (point lights: world-aligned axes)
    ("rect", "vec4<f32>"),  # the tile in atlas uv: offset xy, size zw
    ("scale", "vec2<f32>"),  # NDC xy per light-space unit (ortho) or per unit of x/z (perspective)
    ("near", "f32"),  # ortho: light depth of NDC depth 1; perspective: near plane (NDC depth = near / z)
    ("far", "f32"),  # ortho: light depth of NDC depth 0 (perspective: infinite)
    ("texel", "f32"),  # world size of one texel (ortho), or per metre of depth (perspective)
    ("kind", "u32"),  # 0 ortho (sun cascade), 1 perspective (spot), 2 cube (point: 6 views from here)
    ("tile", "f32"),  # tile side in texels
    ("pad0", "f32"),
])

# What every shadowed pixel needs: the sun's cascades, the bias and filter knobs, the atlas size.
SHADOW_INFO = WgslStruct("ShadowInfo", [
    ("splits", "vec4<f32>"),  # far view depth (metres in front of the camera) of sun cascades 0..3
    ("sun_dir", "vec3<f32>"),  # towards the sun, in camera view space
    ("cascades", "u32"),  # sun cascades in views[0..cascades) (0: the sun casts no shadow)
    ("bias", "vec4<f32>"),  # constant (texels), slope (texels x tan), normal offset (texels x sin), max tan
    ("kernel", "vec4<f32>"),  # PCF radius (texels), taps, PCSS sun tan(angular radius), PCSS light radius (m)
    ("atlas", "vec4<f32>"),  # atlas width, height, 1 / width, 1 / height
    ("fade", "vec4<f32>"),  # sun shadows fade out between view depths x and y; z: max PCSS radius (texels)
])
TONEMAPS = ("none", "reinhard", "aces", "neutral")


def structs_wgsl() -> str:
    """The text of the generated ``gen_structs.wgsl``."""
    consts = [
        f"const NO_TEXTURE: u32 = {NO_TEXTURE}u;",
        f"const MATERIAL_FLAG_DOUBLE_SIDED: u32 = {MATERIAL_FLAG_DOUBLE_SIDED}u;",
        f"const MATERIAL_FLAG_UNLIT: u32 = {MATERIAL_FLAG_UNLIT}u;",
        f"const MATERIAL_FLAG_MASK: u32 = {MATERIAL_FLAG_MASK}u;",
        f"const MATERIAL_FLAG_BLEND: u32 = {MATERIAL_FLAG_BLEND}u;",
        f"const DEFORM_NONE: u32 = {DEFORM_NONE}u;",
        *[f"const EXT_{name}: u32 = {bit}u;" for name, bit in EXT_FLAGS.items()],
        f"const NO_SPOT: u32 = {NO_SPOT}u;",
        f"const NO_SHADOW: u32 = {NO_SHADOW}u;",
        f"const META_MASK: u32 = {CLUSTER_META_MASK}u;",
        f"const META_BIG: u32 = {CLUSTER_META_BIG}u;",
        f"const META_DISPATCH: u32 = {CLUSTER_META_DISPATCH}u;",
        *[f"const VIEW_{name.upper()}: u32 = {i}u;" for i, name in enumerate(VIEW_MODES)],
        *[f"const TONEMAP_{name.upper()}: u32 = {i}u;" for i, name in enumerate(TONEMAPS)],
    ]
    return "// Generated by benzin/render/gpu_structs.py: edit there, not here.\n" + "\n".join(
        [s.wgsl for s in (FRAME, VIEW, ENV_SH, VERTEX, DRAW, MATERIAL, MATERIAL_WINDOW, MATERIAL_EXT, LIGHT, SPOT,
                          CLUSTER_INFO, DEFORM_JOB, SHADOW_VIEW, SHADOW_INFO)]
        + [material_of_window_wgsl()] + consts) + "\n"


register_generated("gen_structs.wgsl", structs_wgsl)
