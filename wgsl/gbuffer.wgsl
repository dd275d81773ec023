// Geometry pass -> G-buffer. Vertex pulling (as in the thesis): no vertex buffers; the vertex shader
// reads the geometry pool by vertex index and the per-draw record by instance index.
//
// Material permutations (defines, compiled only when a scene's material uses them):
//   BASE_COLOR_MAP METAL_ROUGH_MAP NORMAL_MAP TANGENTS OCCLUSION_MAP EMISSIVE ALPHA_MASK
//   VERTEX_COLOR TEXTURE_TRANSFORM UV1 DOUBLE_SIDED UNLIT
// Pass-level defines: NORMAL_OCT (octahedral normal target; NORMAL_UNORM: stored *0.5+0.5 in rg8unorm),
// EMISSIVE_TARGET (the scene has emission).
#include "gen_structs.wgsl"
#include "common_brdf.wgsl"
#include "common_normal.wgsl"

@group(0) @binding(0) var<uniform> frame: Frame;
@group(1) @binding(0) var<storage, read> vertices: array<Vertex>;
@group(1) @binding(1) var<storage, read> draws: array<Draw>;
@group(1) @binding(2) var<storage, read> materials: array<Material>;
#include "gen_textures.wgsl"

struct VsOut {
    @builtin(position) position: vec4<f32>,
    @location(0) world_pos: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) uv0: vec2<f32>,
    @location(3) @interpolate(flat) draw: u32,
#ifdef TANGENTS
    @location(4) tangent: vec4<f32>,
#endif
#ifdef UV1
    @location(5) uv1: vec2<f32>,
#endif
#ifdef VERTEX_COLOR
    @location(6) color: vec4<f32>,
#endif
};

@vertex
fn vs_main(@builtin(vertex_index) vi: u32, @builtin(instance_index) ii: u32) -> VsOut {
    let v = vertices[vi];
    let d = draws[ii];
    let world = d.world_from_model * vec4<f32>(v.px, v.py, v.pz, 1.0);
    var out: VsOut;
    out.position = frame.clip_from_world * world;
    out.world_pos = world.xyz;
    out.normal = d.normal_from_model * vec3<f32>(v.nx, v.ny, v.nz);
    out.uv0 = vec2<f32>(v.u0, v.v0);
    out.draw = ii;
#ifdef TANGENTS
    // Tangents transform with the model matrix (they lie in the surface), bitangent sign in w.
    out.tangent = vec4<f32>((d.world_from_model * vec4<f32>(v.tx, v.ty, v.tz, 0.0)).xyz, v.tw);
#endif
#ifdef UV1
    out.uv1 = vec2<f32>(v.u1, v.v1);
#endif
#ifdef VERTEX_COLOR
    out.color = vec4<f32>(unpack2x16float(v.color_rg), unpack2x16float(v.color_ba));
#endif
    return out;
}

struct GBufferOut {
    @location(0) albedo: vec4<f32>,    // rgb base colour (sRGB-encoded target), a occlusion
    @location(1) normal: vec4<f32>,    // oct.xy, or xyz
    @location(2) material: vec4<f32>,  // roughness, metallic, unlit, coverage (1)
#ifdef EMISSIVE_TARGET
    @location(3) emissive: vec4<f32>,  // linear HDR emission (strength > 1 survives: float target)
#endif
};

// A texture slot's uv set, transform and gradients; gradients are taken once, in uniform control
// flow, then every sample uses textureSampleGrad (trilinear + anisotropic through the pools).
struct UvGrad {
    uv: vec2<f32>,
    ddx: vec2<f32>,
    ddy: vec2<f32>,
};

fn slot_uv(m: Material, slot: u32, uv0: UvGrad, uv1: UvGrad) -> UvGrad {
    var g = uv0;
#ifdef UV1
    if (((m.textures1.y >> slot) & 1u) == 1u) {
        g = uv1;
    }
#endif
#ifdef TEXTURE_TRANSFORM
    var r0 = m.uv0_0; var r1 = m.uv0_1;
    switch slot {
        case 1u: { r0 = m.uv1_0; r1 = m.uv1_1; }
        case 2u: { r0 = m.uv2_0; r1 = m.uv2_1; }
        case 3u: { r0 = m.uv3_0; r1 = m.uv3_1; }
        case 4u: { r0 = m.uv4_0; r1 = m.uv4_1; }
        default: {}
    }
    g.uv = vec2<f32>(dot(r0.xyz, vec3<f32>(g.uv, 1.0)), dot(r1.xyz, vec3<f32>(g.uv, 1.0)));
    g.ddx = vec2<f32>(dot(r0.xy, g.ddx), dot(r1.xy, g.ddx));
    g.ddy = vec2<f32>(dot(r0.xy, g.ddy), dot(r1.xy, g.ddy));
#endif
    return g;
}

fn sample_slot(id: u32, g: UvGrad) -> vec4<f32> {
    if (id == NO_TEXTURE) {
        return vec4<f32>(1.0);
    }
    return sample_texture_grad(id, g.uv, g.ddx, g.ddy);
}

@fragment
fn fs_main(in: VsOut, @builtin(front_facing) front: bool) -> GBufferOut {
    let d = draws[in.draw];
    let m = materials[d.material];
    // Derivatives first: uniform control flow.
    let uv0 = UvGrad(in.uv0, dpdx(in.uv0), dpdy(in.uv0));
#ifdef UV1
    let uv1 = UvGrad(in.uv1, dpdx(in.uv1), dpdy(in.uv1));
#else
    let uv1 = uv0;
#endif
    let dp_dx = dpdx(in.world_pos);
    let dp_dy = dpdy(in.world_pos);

    var base = m.base_color;
#ifdef BASE_COLOR_MAP
    base = base * sample_slot(m.textures0.x, slot_uv(m, 0u, uv0, uv1));
#endif
#ifdef VERTEX_COLOR
    base = base * in.color;
#endif
#ifdef ALPHA_MASK
    if (base.a < m.alpha_cutoff) {
        discard;
    }
#endif

    var roughness = m.roughness;
    var metallic = m.metallic;
#ifdef METAL_ROUGH_MAP
    let mr = sample_slot(m.textures0.y, slot_uv(m, 1u, uv0, uv1));
    roughness = roughness * mr.g;
    metallic = metallic * mr.b;
#endif

    var occlusion = 1.0;
#ifdef OCCLUSION_MAP
    let ao = sample_slot(m.textures0.w, slot_uv(m, 3u, uv0, uv1)).r;
    occlusion = 1.0 + m.occlusion_strength * (ao - 1.0);
#endif

    // Geometric normal: interpolated, re-normalised, never zero-length (fallback: face normal).
    let face_n = safe_normalize(cross(dp_dx, dp_dy), vec3<f32>(0.0, 1.0, 0.0));
    var n = safe_normalize(in.normal, face_n);
    let facing = select(-1.0, 1.0, front);
#ifdef DOUBLE_SIDED
    n = n * facing;  // back faces of double-sided materials shade with the flipped normal
#endif

#ifdef NORMAL_MAP
    let ng = slot_uv(m, 2u, uv0, uv1);
    var tn = sample_slot(m.textures0.z, ng).xyz * 2.0 - vec3<f32>(1.0);
    tn = vec3<f32>(tn.xy * m.normal_scale, tn.z);
#ifdef TANGENTS
    var t = safe_normalize(in.tangent.xyz - n * dot(n, in.tangent.xyz), vec3<f32>(1.0, 0.0, 0.0));
    let mirror = select(1.0, -1.0, (d.flags & 1u) == 1u);
    var b = cross(n, t) * (in.tangent.w * mirror);
#ifdef DOUBLE_SIDED
    t = t * facing;
    b = b * facing;
#endif
#else
    // Derivative TBN (Schueler 2006): tangent frame from screen-space derivatives of position and uv.
    let duv_dx = ng.ddx;
    let duv_dy = ng.ddy;
    let dp2perp = cross(dp_dy, n);
    let dp1perp = cross(n, dp_dx);
    var t = dp2perp * duv_dx.x + dp1perp * duv_dy.x;
    var b = dp2perp * duv_dx.y + dp1perp * duv_dy.y;
    let inv_max = inverseSqrt(max(max(dot(t, t), dot(b, b)), 1e-30));
    t = t * inv_max;
    b = b * inv_max;
#endif
    n = safe_normalize(t * tn.x + b * tn.y + n * tn.z, n);
#endif

    var out: GBufferOut;
    out.albedo = vec4<f32>(clamp(base.rgb, vec3<f32>(0.0), vec3<f32>(1.0)), clamp(occlusion, 0.0, 1.0));
#ifdef NORMAL_OCT
    var e = oct_encode(n);
#ifdef NORMAL_UNORM
    e = e * 0.5 + vec2<f32>(0.5);
#endif
    out.normal = vec4<f32>(e, 0.0, 0.0);
#else
    out.normal = vec4<f32>(n, 0.0);
#endif
    var unlit = 0.0;
#ifdef UNLIT
    unlit = 1.0;
#endif
    out.material = vec4<f32>(clamp(roughness, 0.0, 1.0), clamp(metallic, 0.0, 1.0), unlit, 1.0);
#ifdef EMISSIVE_TARGET
    var emissive = vec3<f32>(0.0);
#ifdef EMISSIVE
    emissive = m.emissive;
    let emissive_tex = m.textures1.x;
    if (emissive_tex != NO_TEXTURE) {
        emissive = emissive * sample_slot(emissive_tex, slot_uv(m, 4u, uv0, uv1)).rgb;
    }
#endif
    out.emissive = vec4<f32>(clamp_hdr(emissive), 1.0);
#endif
    return out;
}
