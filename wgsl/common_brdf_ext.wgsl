// The KHR_materials_* lobes, layered as the Khronos Sample Viewer layers them (its pbr.frag), so that a
// material without extensions gives exactly common_brdf.wgsl's BRDF:
//   dielectric = mix(diffuse', specular, F(f0_d * w, w))      f0_d: from the ior, times the specular colour,
//   metal = F(base) specular                                   w: the specular weight (KHR_materials_specular)
//   iridescence: dielectric and metal Fresnel replaced by the thin-film Fresnel (Belcour & Barla 2017), by factor
//   base = mix(dielectric, metal, metallic)
//   sheen: base * min(1 - max(sheenColor) E(N.V), 1 - max(sheenColor) E(N.L)) + sheen lobe (Charlie D, V_sheen)
//   clearcoat: mix(base, coat GGX lobe, factor * F_coat(N_coat.V))
//   transmission (forward pass only): diffuse' = mix(Lambert, BTDF, transmission)
//   anisotropy: the specular lobe (dielectric and metal) is anisotropic GGX, alpha_t = mix(alpha, 1, s^2)
//   along the direction, alpha_b = alpha; the environment is sampled along the bent normal
//   diffuse transmission: diffuse' = mix(Lambert(base) N.L, Lambert(colour) max(-N.L, 0), factor) (light from
//   behind a thin surface); the environment's diffuse mixes E(n) base with E(-n) colour likewise
// Included by common_brdf.wgsl under SHADE_EXT; lobe defines CLEARCOAT SHEEN SPECULAR IRIDESCENCE TRANSMISSION
// ANISOTROPY DIFFUSE_TRANSMISSION leave out what no material of the permutation has. E(.) is brdf_lut.wgsl's
// sheen albedo.
#include "brdf_lut.wgsl"
#include "material_ext_sample.wgsl"
#ifdef IRIDESCENCE
#include "common_iridescence.wgsl"
#endif

struct SurfaceExt {
    flags: u32,
    f0: vec3<f32>,            // dielectric F0 (ior x specular colour, <= 1)
    specular_weight: f32,     // specularFactor x texture; also the dielectric F90
    ior: f32,
    clearcoat: f32,
    clearcoat_roughness: f32,
    clearcoat_normal: vec3<f32>,
    clearcoat_f0: f32,
    sheen_color: vec3<f32>,
    sheen_roughness: f32,
    iridescence: f32,
    iridescence_ior: f32,
    iridescence_thickness: f32,  // nm
    transmission: f32,
    thickness: f32,           // world units (thickness factor x texture x the draw's scale)
    attenuation_color: vec3<f32>,
    attenuation_distance: f32,   // 0: no attenuation
    transmitted: vec3<f32>,      // refracted radiance of the scene behind (transmission pass), 0 elsewhere
    dispersion: f32,             // KHR_materials_dispersion (20 / Abbe number)
    anisotropy: f32,             // KHR_materials_anisotropy strength (factor x texture B); 0: isotropic
    aniso_dir: vec3<f32>,        // its direction (world; made orthogonal to the shading normal where used)
    dt_factor: f32,              // KHR_materials_diffuse_transmission factor x texture A; 0: none
    dt_color: vec3<f32>,         // its colour factor x texture RGB
};

fn max3(v: vec3<f32>) -> f32 {
    return max(max(v.x, v.y), v.z);
}

// Factors of the material row combined with the per-pixel texture values.
fn surface_ext(x: ExtSample) -> SurfaceExt {
    let e = material_ext[x.row];
    var t: SurfaceExt;
    t.flags = e.info.x;
    t.ior = e.ior.x;
    t.specular_weight = 1.0;
    t.f0 = vec3<f32>(e.ior.y);
    if (x.row == 0u) {  // the default material: no extensions, the spec's F0 0.04
        t.f0 = vec3<f32>(0.04);
    }
#ifdef SPECULAR
    if ((t.flags & EXT_SPECULAR) != 0u) {
        t.f0 = min(t.f0 * e.specular.rgb * x.specular.rgb, vec3<f32>(1.0));
        t.specular_weight = e.specular.a * x.specular.a;
    }
#endif
    t.clearcoat = 0.0;
    t.clearcoat_normal = x.cc_normal;
#ifdef CLEARCOAT
    if ((t.flags & EXT_CLEARCOAT) != 0u) {
        t.clearcoat = clamp(e.clearcoat.x * x.cc.x, 0.0, 1.0);
        t.clearcoat_roughness = clamp(e.clearcoat.y * x.cc.y, 0.0, 1.0);
        t.clearcoat_f0 = e.clearcoat.w;
    }
#endif
    t.sheen_color = vec3<f32>(0.0);
#ifdef SHEEN
    if ((t.flags & EXT_SHEEN) != 0u) {
        t.sheen_color = e.sheen.rgb * x.sheen.rgb;
        t.sheen_roughness = clamp(e.sheen.a * x.sheen.a, 0.0, 1.0);
    }
#endif
    t.iridescence = 0.0;
#ifdef IRIDESCENCE
    if ((t.flags & EXT_IRIDESCENCE) != 0u) {
        t.iridescence = e.iridescence.x * x.irid.x;
        t.iridescence_ior = e.iridescence.y;
        t.iridescence_thickness = e.iridescence.w;
        if (e.tex[2].z != NO_TEXTURE) {
            t.iridescence_thickness = mix(e.iridescence.z, e.iridescence.w, x.irid.y);
        }
        if (t.iridescence_thickness == 0.0) {
            t.iridescence = 0.0;
        }
    }
#endif
    t.anisotropy = 0.0;
    t.aniso_dir = x.aniso_dir;
#ifdef ANISOTROPY
    if ((t.flags & EXT_ANISOTROPY) != 0u) {
        t.anisotropy = clamp(e.anisotropy.z * x.aniso, 0.0, 1.0);
    }
#endif
    t.dt_factor = 0.0;
    t.dt_color = vec3<f32>(1.0);
#ifdef DIFFUSE_TRANSMISSION
    if ((t.flags & EXT_DIFFUSE_TRANSMISSION) != 0u) {
        t.dt_factor = clamp(e.diffuse_transmission.a * x.dt.a, 0.0, 1.0);
        t.dt_color = e.diffuse_transmission.rgb * x.dt.rgb;
    }
#endif
    t.transmission = 0.0;
    t.thickness = 0.0;
    t.attenuation_distance = 0.0;
    t.attenuation_color = vec3<f32>(1.0);
    t.transmitted = vec3<f32>(0.0);
    t.dispersion = e.ior.z;
#ifdef TRANSMISSION
    if ((t.flags & EXT_TRANSMISSION) != 0u) {
        t.transmission = e.transmission.x * x.tr.x;
        t.thickness = e.transmission.y * x.tr.y;
        t.attenuation_distance = e.transmission.z;
        t.attenuation_color = e.attenuation.rgb;
    }
#endif
    return t;
}

fn f_schlick_f90(f0: vec3<f32>, f90: vec3<f32>, v_dot_h: f32) -> vec3<f32> {
    let m = clamp(1.0 - v_dot_h, 0.0, 1.0);
    let m2 = m * m;
    return f0 + (f90 - f0) * (m2 * m2 * m);
}

// KHR_materials_sheen: Charlie distribution (Estevez & Kulla 2017), roughness clamped to 1e-6 as the viewer.
fn d_charlie(sheen_roughness: f32, n_dot_h: f32) -> f32 {
    let a = max(sheen_roughness, 1e-6);
    let inv = 1.0 / (a * a);
    let sin2 = max(1.0 - n_dot_h * n_dot_h, 0.0);
    return (2.0 + inv) * pow(sin2, inv * 0.5) / (2.0 * PI);
}

fn lambda_sheen_helper(x: f32, alpha: f32) -> f32 {
    let t = (1.0 - alpha) * (1.0 - alpha);
    let a = mix(21.5473, 25.3245, t);
    let b = mix(3.82987, 3.32435, t);
    let c = mix(0.19823, 0.16801, t);
    let d = mix(-1.97760, -1.27393, t);
    let e = mix(-4.32054, -4.85967, t);
    return a / (1.0 + b * pow(x, c)) + d * x + e;
}

fn lambda_sheen(cos_t: f32, alpha: f32) -> f32 {
    if (abs(cos_t) < 0.5) {
        return exp(lambda_sheen_helper(cos_t, alpha));
    }
    return exp(2.0 * lambda_sheen_helper(0.5, alpha) - lambda_sheen_helper(1.0 - cos_t, alpha));
}

fn v_sheen(n_dot_l: f32, n_dot_v: f32, sheen_roughness: f32) -> f32 {
    let a = max(sheen_roughness, 1e-6);
    let alpha = a * a;
    let den = (1.0 + lambda_sheen(n_dot_v, alpha) + lambda_sheen(n_dot_l, alpha)) * (4.0 * n_dot_v * n_dot_l);
    return clamp(1.0 / max(den, 1e-30), 0.0, 1.0);
}

// Fresnel of the base layer for the dielectric (x) and metal (y) mixes, iridescence folded in.
fn ggx_lobe(n: vec3<f32>, l: vec3<f32>, v: vec3<f32>, alpha: f32) -> f32 {
    let n_dot_l = clamp(dot(n, l), 0.0, 1.0);
    let n_dot_v = max(dot(n, v), MIN_DOT);
    let h = safe_normalize(l + v, n);
    let n_dot_h = clamp(dot(n, h), 0.0, 1.0);
    return d_ggx(n, h, n_dot_h, alpha) * vis_smith_ggx_correlated(n_dot_l, n_dot_v, alpha) * n_dot_l;
}

#ifdef ANISOTROPY
// The anisotropy tangent t (unit, orthogonal to n) and bitangent b = n x t of a surface.
fn aniso_frame(n: vec3<f32>, dir: vec3<f32>) -> array<vec3<f32>, 2> {
    let any_t = select(vec3<f32>(1.0, 0.0, 0.0), vec3<f32>(0.0, 1.0, 0.0), abs(n.x) > 0.9);
    let t = safe_normalize(dir - n * dot(n, dir), safe_normalize(cross(n, any_t), any_t));
    return array<vec3<f32>, 2>(t, cross(n, t));
}

// KHR_materials_anisotropy's specular lobe D V (N.L) (the extension's anisotropic GGX and height-correlated
// visibility, Kulla & Conty 2017): alpha_t = mix(alpha, 1, strength^2) along t, alpha_b = alpha along b.
//   D = a^2 w^2 / pi with a = alpha_t alpha_b, f = (alpha_b T.H, alpha_t B.H, a N.H), w = a / |f|^2
//   V = 0.5 / (N.L |(alpha_t T.V, alpha_b B.V, N.V)| + N.V |(alpha_t T.L, alpha_b B.L, N.L)|)
// a w w is evaluated left to right ((a w) stays <= 1 / (N.H)^2), so alpha_b down to ~1e-5 stays finite;
// As the extension's sample code and the Sample Renderer: alpha_b is clamped to >= 1e-3 (a roughness-0
// material keeps a streak of highlight) and V to <= 1 (grazing N.L N.V would exceed the lobe's energy).
fn ggx_aniso_lobe(n: vec3<f32>, tb: array<vec3<f32>, 2>, l: vec3<f32>, v: vec3<f32>, alpha: f32,
                  strength: f32) -> f32 {
    let t = tb[0];
    let b = tb[1];
    let n_dot_l = clamp(dot(n, l), 0.0, 1.0);
    let n_dot_v = max(dot(n, v), MIN_DOT);
    let h = safe_normalize(l + v, n);
    let n_dot_h = clamp(dot(n, h), 0.0, 1.0);
    let at = mix(alpha, 1.0, strength * strength);
    let ab = max(alpha, 1e-3);
    let a2 = at * ab;
    let f = vec3<f32>(ab * dot(t, h), at * dot(b, h), a2 * n_dot_h);
    let w2 = a2 / max(dot(f, f), 1e-30);
    let d = a2 * w2 * w2 / PI;
    // (not "gl": naga's GLSL output renames it into the reserved gl_ prefix)
    let vis_v = n_dot_l * length(vec3<f32>(at * dot(t, v), ab * dot(b, v), n_dot_v));
    let vis_l = n_dot_v * length(vec3<f32>(at * dot(t, l), ab * dot(b, l), n_dot_l));
    return d * min(0.5 / max(vis_v + vis_l, 1e-12), 1.0) * n_dot_l;
}

// The reflection direction for the environment: the viewer's bent normal (its getIBLRadianceAnisotropy),
// the normal turned towards the plane of the grooves by (1 - strength (1 - roughness))^4.
fn aniso_reflect(s: Surface, v: vec3<f32>) -> vec3<f32> {
    let n = s.normal;
    if (s.ext.anisotropy <= 0.0) {
        return reflect(-v, n);
    }
    let b = aniso_frame(n, s.ext.aniso_dir)[1];
    let a_normal = cross(cross(b, v), b);
    let bend = 1.0 - s.ext.anisotropy * (1.0 - s.roughness);
    let b2 = bend * bend;
    return reflect(-v, safe_normalize(mix(a_normal, n, b2 * b2), n));
}
#endif

// Radiance towards v from light `light` along l: common_brdf.wgsl's brdf_direct with the extension lobes.
fn brdf_direct_ext(s: Surface, v: vec3<f32>, l: vec3<f32>, light: vec3<f32>) -> vec3<f32> {
    let x = s.ext;
    let n = s.normal;
    let n_dot_l = clamp(dot(n, l), 0.0, 1.0);
    let n_dot_v = max(dot(n, v), MIN_DOT);
    let h = safe_normalize(l + v, n);
    let v_dot_h = clamp(dot(v, h), 0.0, 1.0);
    let alpha = s.roughness * s.roughness;
    var diffuse = s.base_color * (n_dot_l / PI);
#ifdef DIFFUSE_TRANSMISSION
    if (x.dt_factor > 0.0) {  // the viewer's diffuse_btdf: Lambert of the colour, lit from the other side
        diffuse = mix(diffuse, x.dt_color * (clamp(-dot(n, l), 0.0, 1.0) / PI), x.dt_factor);
    }
#endif
#ifdef TRANSMISSION
    if (x.transmission > 0.0) {
        diffuse = mix(diffuse, transmission_btdf(s, v, l) * attenuation_ext(x, x.thickness), x.transmission);
    }
#endif
    var spec = vec3<f32>(ggx_lobe(n, l, v, alpha));
#ifdef ANISOTROPY
    if (x.anisotropy > 0.0) {  // strength 0 is the isotropic lobe exactly
        spec = vec3<f32>(ggx_aniso_lobe(n, aniso_frame(n, x.aniso_dir), l, v, alpha, x.anisotropy));
    }
#endif
    let f_d = f_schlick_f90(x.f0 * x.specular_weight, vec3<f32>(x.specular_weight), v_dot_h);
    let f_m = f_schlick(s.base_color, v_dot_h);
    var dielectric = mix(diffuse, spec, f_d);
    var metal = f_m * spec;
#ifdef IRIDESCENCE
    if (x.iridescence > 0.0) {
        let nv = clamp(dot(n, v), 0.0, 1.0);
        let fi_d = eval_iridescence(1.0, x.iridescence_ior, nv, x.iridescence_thickness, x.f0);
        let fi_m = eval_iridescence(1.0, x.iridescence_ior, nv, x.iridescence_thickness, s.base_color);
        metal = mix(metal, spec * fi_m, x.iridescence);
        dielectric = mix(dielectric, rgb_mix(diffuse, spec, fi_d), x.iridescence);
    }
#endif
    var c = mix(dielectric, metal, s.metallic);
#ifdef SHEEN
    if (max3(x.sheen_color) > 0.0) {
        let n_dot_h = clamp(dot(n, h), 0.0, 1.0);
        let nl = max(n_dot_l, MIN_DOT);
        let sheen = x.sheen_color * (d_charlie(x.sheen_roughness, n_dot_h) * v_sheen(nl, n_dot_v, x.sheen_roughness)
                                     * n_dot_l);
        let m = max3(x.sheen_color);
        let scale = min(1.0 - m * brdf_lut_sheen(n_dot_v, x.sheen_roughness),
                        1.0 - m * brdf_lut_sheen(n_dot_l, x.sheen_roughness));
        c = sheen + c * scale;
    }
#endif
#ifdef CLEARCOAT
    if (x.clearcoat > 0.0) {
        let cn = x.clearcoat_normal;
        let coat = vec3<f32>(ggx_lobe(cn, l, v, x.clearcoat_roughness * x.clearcoat_roughness));
        c = mix(c, coat, x.clearcoat * clearcoat_fresnel(x, v));
    }
#endif
    return c * light;
}

// The coat's Fresnel at its own N.V (the viewer's F_Schlick(clearcoatF0, 1, N_coat.V)).
fn clearcoat_fresnel(x: SurfaceExt, v: vec3<f32>) -> f32 {
    return f_schlick(vec3<f32>(x.clearcoat_f0), clamp(dot(x.clearcoat_normal, v), 0.0, 1.0)).x;
}

// Emission under a clear coat is dimmed by the coat's reflection (the viewer's f_emissive (1 - cc F_cc)).
fn emission_ext(s: Surface, v: vec3<f32>) -> vec3<f32> {
#ifdef CLEARCOAT
    return s.emissive * (1.0 - s.ext.clearcoat * clearcoat_fresnel(s.ext, v));
#else
    return s.emissive;
#endif
}

fn rgb_mix(base: vec3<f32>, layer: vec3<f32>, rgb_alpha: vec3<f32>) -> vec3<f32> {
    return (1.0 - max3(rgb_alpha)) * base + rgb_alpha * layer;
}

// KHR_materials_volume's Beer-Lambert attenuation over `dist` (world units).
fn attenuation_ext(x: SurfaceExt, dist: f32) -> vec3<f32> {
    if (x.attenuation_distance <= 0.0) {
        return vec3<f32>(1.0);
    }
    return pow(x.attenuation_color, vec3<f32>(dist / x.attenuation_distance));
}

// Split-sum reflectance of the specular lobe from the LUT (f0 A + f90 B, single scattering).
fn ibl_reflectance(f0: vec3<f32>, f90: f32, n_dot_v: f32, roughness: f32) -> vec3<f32> {
    let ab = brdf_lut_ggx(n_dot_v, roughness);
    return clamp(f0 * ab.x + vec3<f32>(f90 * ab.y), vec3<f32>(0.0), vec3<f32>(1.0));
}

// Everything image-based of an extended surface (the viewer's IBL block), before occlusion:
// `irradiance` (diffuse, E/pi) and `specular`(n-reflected, prefiltered at the roughness) and `coat` (the
// clearcoat's prefiltered radiance) are radiance already scaled by the environment intensity (0 without one).
// `irradiance_back` is the diffuse radiance about -n (diffuse transmission; 0 without it).
fn shade_ibl_ext(s: Surface, v: vec3<f32>, irradiance: vec3<f32>, specular: vec3<f32>, coat: vec3<f32>,
                 sheen_light: vec3<f32>, irradiance_back: vec3<f32>) -> vec3<f32> {
    let x = s.ext;
    let n_dot_v = max(dot(s.normal, v), MIN_DOT);
    var diffuse = irradiance * s.base_color;
#ifdef DIFFUSE_TRANSMISSION
    diffuse = mix(diffuse, irradiance_back * x.dt_color, x.dt_factor);
#endif
#ifdef TRANSMISSION
    diffuse = mix(diffuse, x.transmitted, x.transmission);
#endif
    let f_d = ibl_reflectance(x.f0 * x.specular_weight, x.specular_weight, n_dot_v, s.roughness);
    let f_m = ibl_reflectance(s.base_color, 1.0, n_dot_v, s.roughness);
    var dielectric = mix(diffuse, specular, f_d);
    var metal = f_m * specular;
#ifdef IRIDESCENCE
    if (x.iridescence > 0.0) {
        let fi_d = eval_iridescence(1.0, x.iridescence_ior, n_dot_v, x.iridescence_thickness, x.f0);
        let fi_m = eval_iridescence(1.0, x.iridescence_ior, n_dot_v, x.iridescence_thickness, s.base_color);
        metal = mix(metal, specular * fi_m, x.iridescence);
        dielectric = mix(dielectric, rgb_mix(diffuse, specular, fi_d), x.iridescence);
    }
#endif
    var c = mix(dielectric, metal, s.metallic);
#ifdef SHEEN
    let m = max3(x.sheen_color);
    if (m > 0.0) {
        let e = brdf_lut_sheen(n_dot_v, x.sheen_roughness);
        c = sheen_light * x.sheen_color * e + c * (1.0 - m * e);
    }
#endif
#ifdef CLEARCOAT
    c = mix(c, coat, x.clearcoat * clearcoat_fresnel(x, v));
#endif
    return c;
}

#ifdef TRANSMISSION
// KHR_materials_transmission BTDF of a punctual light (thin surface): the GGX lobe around the light's
// mirror image through the surface, roughness scaled by the ior (alpha x clamp(2 ior - 2, 0, 1)), times
// (1 - F) and the base colour; no N.L (the viewer's getPunctualRadianceTransmission).
fn transmission_btdf(s: Surface, v: vec3<f32>, l: vec3<f32>) -> vec3<f32> {
    let n = s.normal;
    let alpha = s.roughness * s.roughness * clamp(s.ext.ior * 2.0 - 2.0, 0.0, 1.0);
    let l_mirror = safe_normalize(l + 2.0 * n * dot(-l, n), n);
    let h = safe_normalize(l_mirror + v, n);
    let n_dot_h = clamp(dot(n, h), 0.0, 1.0);
    let f = f_schlick(s.ext.f0, clamp(dot(v, h), 0.0, 1.0));
    let vis = vis_smith_ggx_correlated(clamp(dot(n, l_mirror), 0.0, 1.0), max(dot(n, v), MIN_DOT), alpha);
    return (vec3<f32>(1.0) - f) * s.base_color * (d_ggx(n, h, n_dot_h, alpha) * vis);
}
#endif
