// The BRDF of the glTF 2.0 specification, Appendix B (metallic-roughness), as the Khronos Sample
// Viewer evaluates it: material = mix(dielectric_brdf, metal_brdf, metallic) with
//   dielectric_brdf = mix(f_diffuse, f_specular, F(0.04)),  metal_brdf = F(base) * f_specular
//   F(f0) = f0 + (1 - f0) (1 - |V.H|)^5,  f_diffuse = base / pi,  alpha = roughness^2
//   f_specular = D(alpha) * Vis(alpha)        (Vis = G / (4 |N.L| |N.V|), height-correlated Smith)
//   D = alpha^2 / (pi ((N.H)^2 (alpha^2 - 1) + 1)^2)
//   Vis = 0.5 / (N.L sqrt((N.V)^2 (1 - alpha^2) + alpha^2) + N.V sqrt((N.L)^2 (1 - alpha^2) + alpha^2))
// The two Fresnel-weighted specular terms add up to F(mix(0.04, base, metallic)) exactly; the diffuse
// weight is (1 - metallic)(1 - F(0.04)), not the appendix's shortcut (1 - F(mix(..))) (c_diff), which
// darkens partly metallic materials (by 29 % at metallic 0.5, base 0.6).
// Roughness 0 is a perfect mirror: its lobe is a delta that a punctual light (itself a delta) hits on
// a set of measure zero, so D is 0 there, as in the reference renderer (no "minimum alpha" floor,
// whose long GGX tail lit whole smooth-metal surfaces and their rims).
// Guards: N.V clamped to >= 1e-4 (grazing and back-facing views); denominators never reach 0; no guard
// is an absolute length (safe_normalize is scale-free, the light distance guard relative: docs/rendering.md
// lists each guard with the figure it holds and the test that measures it).

const PI: f32 = 3.14159265358979;
const MIN_DOT: f32 = 1e-4;

struct Surface {
    base_color: vec3<f32>,
    metallic: f32,
    roughness: f32,   // perceptual roughness in [0, 1]
    occlusion: f32,
    normal: vec3<f32>, // unit length (safe_normalize'd)
    emissive: vec3<f32>,
#ifdef SHADE_EXT
    ext: SurfaceExt,   // KHR_materials_* lobes (common_brdf_ext.wgsl)
#endif
};

// Unit vector along v, or `fallback` when v is zero, NaN or infinite. Scale-free: v is first divided by
// its largest component, so a 1e-20-long vector (a 1e-8 m scene's derivatives) normalises as well as
// a 1e20-long one; no absolute length threshold.
fn safe_normalize(v: vec3<f32>, fallback: vec3<f32>) -> vec3<f32> {
    let m = max(abs(v.x), max(abs(v.y), abs(v.z)));
    if (m >= 1.2e-38 && m <= 3.4e38) {  // normal float32s only (1 / m finite); NaN fails, Inf too
        let u = v * (1.0 / m);
        return u * inverseSqrt(dot(u, u));
    }
    return fallback;
}

fn f_schlick(f0: vec3<f32>, v_dot_h: f32) -> vec3<f32> {
    let m = clamp(1.0 - v_dot_h, 0.0, 1.0);
    let m2 = m * m;
    return f0 + (vec3<f32>(1.0) - f0) * (m2 * m2 * m);
}

// GGX D with 1 - (N.H)^2 taken as |N x H|^2 (Filament's form): in float32 the direct formula loses
// alpha^2 next to 1 for alpha below ~2e-4 and then divides by a cancelled difference.
fn d_ggx(n: vec3<f32>, h: vec3<f32>, n_dot_h: f32, alpha: f32) -> f32 {
    let a2 = alpha * alpha;
    let nxh = cross(n, h);
    let f = dot(nxh, nxh) + n_dot_h * n_dot_h * a2;
    return a2 / (PI * max(f * f, 1e-30));
}

fn vis_smith_ggx_correlated(n_dot_l: f32, n_dot_v: f32, alpha: f32) -> f32 {
    let a2 = alpha * alpha;
    let gv = n_dot_l * sqrt(n_dot_v * n_dot_v * (1.0 - a2) + a2);
    let gl = n_dot_v * sqrt(n_dot_l * n_dot_l * (1.0 - a2) + a2);
    return 0.5 / max(gv + gl, 1e-12);
}

// Outgoing radiance towards `v` from one light arriving along `l` (unit, towards the light) with
// radiance-scale `light` (intensity x colour x attenuation; units per KHR_lights_punctual).
fn brdf_direct(s: Surface, v: vec3<f32>, l: vec3<f32>, light: vec3<f32>) -> vec3<f32> {
#ifdef SHADE_EXT
    return brdf_direct_ext(s, v, l, light);
#else
    let n = s.normal;
    let n_dot_l = dot(n, l);
    if (n_dot_l <= 0.0) {
        return vec3<f32>(0.0);
    }
    let n_dot_v = max(dot(n, v), MIN_DOT);
    let hv = l + v;  // a sum of unit vectors: length 0..2, so a fixed threshold is scale-free here
    let hv2 = dot(hv, hv);
    let h = select(n, hv * inverseSqrt(hv2), hv2 > 1e-12);
    let n_dot_h = clamp(dot(n, h), 0.0, 1.0);
    let v_dot_h = clamp(dot(v, h), 0.0, 1.0);
    let alpha = s.roughness * s.roughness;
    let f0 = mix(vec3<f32>(0.04), s.base_color, s.metallic);
    let f = f_schlick(f0, v_dot_h);
    let f_dielectric = f_schlick(vec3<f32>(0.04), v_dot_h).x;
    let diffuse = s.base_color * ((1.0 - s.metallic) * (1.0 - f_dielectric) / PI);
    let specular = f * (d_ggx(n, h, n_dot_h, alpha) * vis_smith_ggx_correlated(n_dot_l, n_dot_v, alpha));
    return (diffuse + specular) * light * n_dot_l;
#endif
}

// KHR_lights_punctual range falloff (the spec's recommended smooth window) over inverse square:
//   attenuation = clamp(1 - (d / range)^4, 0, 1) / d^2; range <= 0 means infinite.
// d^2 is bounded below by `min_dist2` so a light touching the surface stays finite; the caller makes
// it relative to the scene's scale (shade_light: 1e-12 x the squared distance to the eye), so no
// scene is too small for it.
fn range_attenuation(dist2: f32, range: f32, min_dist2: f32) -> f32 {
    let d2 = max(dist2, min_dist2);
    if (range <= 0.0) {
        return 1.0 / d2;
    }
    let r = d2 / (range * range);
    return clamp(1.0 - r * r, 0.0, 1.0) / d2;
}

// KHR_lights_punctual spot cone: t = clamp((cos a - cos outer) / (cos inner - cos outer)), t^2, with
// a the angle between the spot's axis and the direction to the surface (both unit). Written in
// u = 1 - cos a (t = offset - u * scale, extraction/lights.py spot_cone), and u taken from the cross
// product (u = sin^2 a / (1 + cos a)) instead of 1 - dot: no float32 cosine near 1 is subtracted, so
// cones from 1e-4 rad to pi/2 keep the spec's energy.
fn spot_attenuation(light_dir: vec3<f32>, to_surface: vec3<f32>, scale: f32, offset: f32) -> f32 {
    let c = dot(light_dir, to_surface);
    let s = cross(light_dir, to_surface);
    let u = select(1.0 - c, dot(s, s) / (1.0 + c), c > 0.0);
    let t = clamp(offset - u * scale, 0.0, 1.0);
    return t * t;
}

// Keep HDR values inside the HDR target's range (overflow would turn into +Inf), NaN mapped to 0. HDR_MAX
// comes with the target's format (render/hdr_format.py: 65000 for rgba16float, 1e36 for rgba32float).
#ifndef HDR_MAX
#define HDR_MAX 65000.0
#endif
fn clamp_hdr(c: vec3<f32>) -> vec3<f32> {
    let finite = select(c, vec3<f32>(0.0), c != c);
    return clamp(finite, vec3<f32>(0.0), vec3<f32>(HDR_MAX));
}

// The same for values stored in half-float (or 11-bit float) targets whatever the HDR format: G-buffer emission.
fn clamp_f16(c: vec3<f32>) -> vec3<f32> {
    let finite = select(c, vec3<f32>(0.0), c != c);
    return clamp(finite, vec3<f32>(0.0), vec3<f32>(65000.0));
}

#ifdef SHADE_EXT
#include "common_brdf_ext.wgsl"
#endif
