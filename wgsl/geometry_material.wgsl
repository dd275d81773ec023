// glTF metallic-roughness material evaluation for one fragment (shared by G-buffer and forward passes).
// Material permutations (defines, compiled only when a scene's material uses them):
//   BASE_COLOR_MAP METAL_ROUGH_MAP NORMAL_MAP TANGENTS OCCLUSION_MAP EMISSIVE ALPHA_MASK
//   VERTEX_COLOR TEXTURE_TRANSFORM UV1 DOUBLE_SIDED UNLIT SAMPLER_STATE (a texture's glTF sampler is not
//   repeat + trilinear: its wrap and filters emulated below) OCCLUSION_IN_MR (occlusion in metal-rough's R)
// MATERIAL_WINDOW (a raster batch whose draws have one material): the material and its core slots' table
//   entries come from the scene group's uniform window at the batch's row (passes/batch_material.py).
// IMPLICIT_LOD (MATERIAL_WINDOW, no SAMPLER_STATE or ALPHA_MASK): pinned core samples take implicit derivatives.
#include "common_specular_aa.wgsl"
// A texture slot's uv set, transform and gradients; gradients are taken once, in uniform control
// flow, then every sample uses textureSampleGrad (trilinear through the pools; no anisotropic
// filtering, which the reference renderer uses: 16x made lavapipe take minutes on ToyCar).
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

// glTF sampler state per texture slot (Material.textures1.w, 6 bits a slot): wrap S (2 bits), wrap T
// (2 bits): 0 repeat, 1 clamp-to-edge, 2 mirrored-repeat; bit 4: magFilter NEAREST; bit 5: a minFilter
// without mipmaps (NEAREST or LINEAR). The pools are sampled through one repeat/trilinear sampler, so
// clamp and mirror are applied to the coordinates here (clamp to the outermost texel centres of the
// sampled mip; mirror by folding), which is exact away from the seams, and the filters are chosen here
// as a GPU sampler would: magnified (rho <= 1 texel per pixel) uses magFilter, minified minFilter.
fn slot_sampler(m: Material, slot: u32) -> u32 {
    return (m.textures1.w >> (slot * 6u)) & 63u;
}

fn wrap_coord(u: f32, mode: u32, half_texel: f32) -> f32 {
    if (mode == 1u) {
        return clamp(u, half_texel, 1.0 - half_texel);
    }
    if (mode == 2u) {
        let t = fract(u * 0.5) * 2.0;
        return select(t, 2.0 - t, t > 1.0);
    }
    return u;
}

fn sample_slot(id: u32, g: UvGrad, sampler_bits: u32) -> vec4<f32> {
    if (id == NO_TEXTURE) {
        return vec4<f32>(1.0);
    }
    let e = bz_texture_table[id];
    let c = sampled_coords(e, g, sampler_bits);
    return sample_texture_grad_entry(e, c.uv, c.ddx, c.ddy);
}

// A core slot's index-table entry (pool slot, layer): with MATERIAL_WINDOW the batch's material window holds
// it (passes/batch_material.py; a uniform read at a constant offset), else the table at the texture's id.
fn core_entry(site: u32, id: u32) -> vec2<u32> {
#ifdef MATERIAL_WINDOW
    return material_window.entries[site].xy;
#else
    return bz_texture_table[id];
#endif
}

// A core material slot's sample through its pinned call site (gpu/texture_pins.py: compiled against the one
// pool its textures live in where the renderer pins, else the switch). ``site`` is a constant at every call,
// so only its case is compiled in.
// With MATERIAL_WINDOW the texture ids (new values with every model loaded) reach no branch: lavapipe (Mesa 22.3)
// compiles a variant of a shader for every value of a uniform that a branch reads alone, at its binds, and never
// frees one (the soak test grew ~6 MB a model load); the sample is taken and a missing texture's replaced by 1.
// (The pool switch of an unpinned site, UV1's and SAMPLER_STATE's branches read window values of a few values
// each: a bounded number of variants.)
fn sample_core(site: u32, id: u32, g: UvGrad, sampler_bits: u32) -> vec4<f32> {
#ifndef MATERIAL_WINDOW
    if (id == NO_TEXTURE) {
        return vec4<f32>(1.0);
    }
#endif
    let e = core_entry(site, id);
    let c = sampled_coords(e, g, sampler_bits);
    var s: vec4<f32>;
    switch site {
        case 0u: { s = sample_texture_pin0(e, c.uv, c.ddx, c.ddy); }
        case 1u: { s = sample_texture_pin1(e, c.uv, c.ddx, c.ddy); }
        case 2u: { s = sample_texture_pin2(e, c.uv, c.ddx, c.ddy); }
        case 3u: { s = sample_texture_pin3(e, c.uv, c.ddx, c.ddy); }
        default: { s = sample_texture_pin4(e, c.uv, c.ddx, c.ddy); }
    }
    return select(s, vec4<f32>(1.0), id == NO_TEXTURE);
}

// The coordinates and gradients a slot's sample uses, after its glTF sampler state (``e``: its table entry).
fn sampled_coords(e: vec2<u32>, g: UvGrad, sampler_bits: u32) -> UvGrad {
    // One texture sample per slot, whatever the sampler state: the state only changes its coordinates and
    // gradients. CPU rasterizers (llvmpipe) pay for every sample in a shader's branches whether or not a
    // pixel takes them: three sample calls here (repeat, wrap emulated, nearest) made DamagedHelmet's
    // G-buffer ~1.9x slower on lavapipe than this one (docs/benchmarks.md, CPU adapters).
    var uv = g.uv;
    var ddx = g.ddx;
    var ddy = g.ddy;
#ifdef SAMPLER_STATE
    if (sampler_bits != 0u) {  // 0: repeat, trilinear, the pools' own sampler
        let size = vec2<f32>(max(texture_size_entry(e), vec2<u32>(1u)));
        let rho = max(length(g.ddx * size), length(g.ddy * size));  // mip-0 texels per pixel
        let no_mips = (sampler_bits & 32u) != 0u;
        // Keep the filter footprint off the far edge: one texel of the mip the gradients select
        // (rho texels of mip 0; half a texel of mip 0 when only mip 0 is sampled).
        let half = vec2<f32>(select(max(rho, 0.5), 0.5, no_mips)) / size;
        uv = vec2<f32>(wrap_coord(g.uv.x, sampler_bits & 3u, half.x),
                       wrap_coord(g.uv.y, (sampler_bits >> 2u) & 3u, half.y));
        let magnified = rho <= 1.0;
        if ((sampler_bits & 16u) != 0u && (magnified || no_mips)) {
            // Nearest: bilinear at the centre of the texel the point falls in is that texel exactly (its
            // weights are 0 and 1). Minified without mipmaps this stands for minFilter NEAREST and LINEAR alike.
            let texel = clamp(floor(fract(uv) * size), vec2<f32>(0.0), size - vec2<f32>(1.0));
            uv = (texel + vec2<f32>(0.5)) / size;
        }
        if (no_mips || ((sampler_bits & 16u) != 0u && magnified)) {
            ddx = vec2<f32>(0.0);  // mip 0 (bilinear, or the nearest texel's centre)
            ddy = vec2<f32>(0.0);
        }
    }
#endif
    return UvGrad(uv, ddx, ddy);
}

struct MaterialSample {
    base: vec4<f32>,       // linear base colour and alpha
    roughness: f32,
    metallic: f32,
    occlusion: f32,
    normal: vec3<f32>,     // unit world normal (normal-mapped, flipped on back faces of double-sided)
    emissive: vec3<f32>,
    unlit: f32,
#ifdef MATERIAL_EXT
    ext: ExtSample,        // KHR_materials_* texture values (geometry_material_ext.wgsl)
#endif
};

#ifndef UBER
// Everything the glTF material says about this fragment (discards below an alpha-MASK cutoff).
fn evaluate_material(in: VsOut, front: bool) -> MaterialSample {
    // Derivatives first: uniform control flow.
    let uv0 = UvGrad(in.uv0, dpdx(in.uv0), dpdy(in.uv0));
#ifdef UV1
    let uv1 = UvGrad(in.uv1, dpdx(in.uv1), dpdy(in.uv1));
#else
    let uv1 = uv0;
#endif
    let n_vertex = safe_normalize(in.normal, vec3<f32>(0.0));  // the specular AA's normal (common_specular_aa)
    return evaluate_material_grad(in, front, uv0, uv1, dpdx(in.pos_rel), dpdy(in.pos_rel), dpdx(n_vertex),
                                  dpdy(n_vertex));
}
#endif

// The material with explicit screen-space derivatives (the fragment path takes them from dpdx/dpdy,
// the visibility-buffer resolve computes them analytically from neighbouring pixel rays); dn_dx, dn_dy: those
// of the unit interpolated vertex normal, for the geometric specular anti-aliasing.
// UBER (the resolve's single kernel for every material of a scene): the features that change the
// result for materials that do not use them are decided per material at run time instead.
fn evaluate_material_grad(in: VsOut, front: bool, uv0: UvGrad, uv1: UvGrad, dp_dx: vec3<f32>, dp_dy: vec3<f32>,
                          dn_dx: vec3<f32>, dn_dy: vec3<f32>) -> MaterialSample {
    let d = draws[in.draw];
#ifdef MATERIAL_WINDOW
    let m = material_of_window(material_window);  // the batch's one material (passes/batch_material.py)
#else
    let m = materials[d.material];
#endif
#ifdef UBER
    let double_sided = (m.textures1.z & MATERIAL_FLAG_DOUBLE_SIDED) != 0u;
    let has_normal_map = m.textures0.z != NO_TEXTURE;
#else
#ifdef DOUBLE_SIDED
    let double_sided = true;
#else
    let double_sided = false;
#endif
    let has_normal_map = true;
#endif

    var base = m.base_color;
#ifdef BASE_COLOR_MAP
    base = base * sample_core(0u, m.textures0.x, slot_uv(m, 0u, uv0, uv1), slot_sampler(m, 0u));
#endif
#ifdef VERTEX_COLOR
    base = base * in.color;
#endif
#ifdef ALPHA_MASK
#ifndef UBER
    if (base.a < m.alpha_cutoff) {
        discard;
    }
#endif
#endif

    var roughness = m.roughness;
    var metallic = m.metallic;
#ifdef METAL_ROUGH_MAP
    let mr = sample_core(1u, m.textures0.y, slot_uv(m, 1u, uv0, uv1), slot_sampler(m, 1u));
    roughness = roughness * mr.g;
    metallic = metallic * mr.b;
#endif

    var occlusion = 1.0;
#ifdef OCCLUSION_MAP
#ifdef OCCLUSION_IN_MR
    let ao = mr.r;  // the metal-rough texture's red channel is the occlusion (render/extraction/orm_pack.py)
#else
    let ao = sample_core(3u, m.textures0.w, slot_uv(m, 3u, uv0, uv1), slot_sampler(m, 3u)).r;
#endif
    occlusion = 1.0 + m.occlusion_strength * (ao - 1.0);
#endif

    // Geometric normal: interpolated, re-normalised; back faces of double-sided materials shade with the
    // flipped normal. A zero, NaN or infinite one (degenerate data, a singular node scale) falls back to
    // the face normal from the position derivatives, which faces the viewer: screen x runs right and y
    // down, so cross(dp/dy, dp/dx) points towards the eye on every visible surface; then to the
    // direction towards the eye itself (the camera-relative position's reverse).
    let facing = select(-1.0, 1.0, front || !double_sided);
    var n = safe_normalize(in.normal * facing, vec3<f32>(0.0));
    if (all(n == vec3<f32>(0.0))) {  // rare: only degenerate data pays for the fallback
        let towards_eye = safe_normalize(-in.pos_rel, vec3<f32>(0.0, 1.0, 0.0));
        n = safe_normalize(cross(dp_dy, dp_dx), towards_eye);
    }
    let n_geo = n;  // before normal mapping: the clearcoat's normal without its own texture

#ifdef NORMAL_MAP
    if (has_normal_map) {
    let ng = slot_uv(m, 2u, uv0, uv1);
    var tn = sample_core(2u, m.textures0.z, ng, slot_sampler(m, 2u)).xyz * 2.0 - vec3<f32>(1.0);
    tn = vec3<f32>(tn.xy * m.normal_scale, tn.z);
#ifdef TANGENTS
    var t = safe_normalize(in.tangent.xyz - n * dot(n, in.tangent.xyz), vec3<f32>(1.0, 0.0, 0.0));
    let mirror = select(1.0, -1.0, (d.flags & 1u) == 1u);
    var b = cross(n, t) * (in.tangent.w * mirror);
    t = t * facing;
    b = b * facing;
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
    }
#endif

    var ms: MaterialSample;
    ms.base = base;
    ms.roughness = specular_aa_roughness(clamp(roughness, 0.0, 1.0), dn_dx, dn_dy, frame.specular_aa_variance);
    ms.metallic = clamp(metallic, 0.0, 1.0);
    ms.occlusion = clamp(occlusion, 0.0, 1.0);
    ms.normal = n;
    var unlit = 0.0;
#ifdef UBER
    unlit = select(0.0, 1.0, (m.textures1.z & MATERIAL_FLAG_UNLIT) != 0u);
#else
#ifdef UNLIT
    unlit = 1.0;
#endif
#endif
    ms.unlit = unlit;
    var emissive = vec3<f32>(0.0);
#ifdef EMISSIVE
    emissive = m.emissive;
    let emissive_tex = m.textures1.x;
#ifdef MATERIAL_WINDOW
    emissive = emissive * sample_core(4u, emissive_tex, slot_uv(m, 4u, uv0, uv1), slot_sampler(m, 4u)).rgb;
#else
    if (emissive_tex != NO_TEXTURE) {
        emissive = emissive * sample_core(4u, emissive_tex, slot_uv(m, 4u, uv0, uv1), slot_sampler(m, 4u)).rgb;
    }
#endif
#endif
    // pre-exposed, as the HDR target (gpu_structs.py Frame), clamped to the HDR format's range: the forward passes
    // write it to the HDR target; the G-buffer's half/11-bit emissive target clamps again to f16 (clamp_f16)
    ms.emissive = clamp_hdr(emissive * frame.exposure);
#ifdef MATERIAL_EXT
    ms.ext = evaluate_material_ext(in, d.material, n_geo, facing, uv0, uv1, dp_dx, dp_dy);
#endif
    return ms;
}

#ifdef MATERIAL_EXT
#include "geometry_material_ext.wgsl"
#endif
