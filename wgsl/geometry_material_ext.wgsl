// KHR_materials_* textures of one fragment (geometry side: G-buffer, visibility resolve, forward passes).
// Included by geometry_material.wgsl under MATERIAL_EXT. The factors stay in the MaterialExt row; only
// texture values are per pixel (1 where a slot has no texture), so the lighting combines them:
// value = factor x texture (the extensions' definitions). Lobe defines: CLEARCOAT SHEEN SPECULAR
// IRIDESCENCE TRANSMISSION VOLUME ANISOTROPY DIFFUSE_TRANSMISSION (a permutation without one never samples its slots).
//
#include "material_ext_sample.wgsl"

fn ext_slot_uv(e: MaterialExt, slot: u32, uv0: UvGrad, uv1: UvGrad) -> UvGrad {
    var g = uv0;
#ifdef UV1
    if (((e.info.y >> slot) & 1u) == 1u) {
        g = uv1;
    }
#endif
#ifdef TEXTURE_TRANSFORM
    let r0 = e.xuv[slot * 2u];
    let r1 = e.xuv[slot * 2u + 1u];
    g.uv = vec2<f32>(dot(r0.xyz, vec3<f32>(g.uv, 1.0)), dot(r1.xyz, vec3<f32>(g.uv, 1.0)));
    g.ddx = vec2<f32>(dot(r0.xy, g.ddx), dot(r1.xy, g.ddx));
    g.ddy = vec2<f32>(dot(r0.xy, g.ddy), dot(r1.xy, g.ddy));
#endif
    return g;
}

fn ext_sampler_bits(e: MaterialExt, slot: u32) -> u32 {
    if (slot < 5u) {
        return (e.info.z >> (slot * 6u)) & 63u;
    }
    if (slot < 10u) {
        return (e.info.w >> ((slot - 5u) * 6u)) & 63u;
    }
    return (e.info2.x >> ((slot - 10u) * 6u)) & 63u;
}

// Texture value of ext slot `slot` (1 without a texture).
fn ext_tex(e: MaterialExt, slot: u32, uv0: UvGrad, uv1: UvGrad) -> vec4<f32> {
    let id = e.tex[slot / 4u][slot % 4u];
    return sample_slot(id, ext_slot_uv(e, slot, uv0, uv1), ext_sampler_bits(e, slot));
}

// A tangent-space vector in the geometric tangent frame (the clearcoat normal texture, the anisotropy
// direction): vertex tangents (TANGENTS) or the
// derivative frame (Schueler 2006), as the base normal map (geometry_material.wgsl).
fn ext_normal_from_texture(tn_in: vec3<f32>, scale: f32, in: VsOut, ng: vec3<f32>, facing: f32, flags: u32,
                           g: UvGrad, dp_dx: vec3<f32>, dp_dy: vec3<f32>) -> vec3<f32> {
    let tn = vec3<f32>(tn_in.xy * scale, tn_in.z);
#ifdef TANGENTS
    var t = safe_normalize(in.tangent.xyz - ng * dot(ng, in.tangent.xyz), vec3<f32>(1.0, 0.0, 0.0));
    let mirror = select(1.0, -1.0, (flags & 1u) == 1u);
    let b = cross(ng, t) * (in.tangent.w * mirror * facing);
    t = t * facing;
#else
    let dp2perp = cross(dp_dy, ng);
    let dp1perp = cross(ng, dp_dx);
    var t = dp2perp * g.ddx.x + dp1perp * g.ddy.x;
    var b = dp2perp * g.ddx.y + dp1perp * g.ddy.y;
    let inv_max = inverseSqrt(max(max(dot(t, t), dot(b, b)), 1e-30));
    t = t * inv_max;
    b = b * inv_max;
#endif
    return safe_normalize(t * tn.x + b * tn.y + ng * tn.z, ng);
}

fn evaluate_material_ext(in: VsOut, row: u32, ng: vec3<f32>, facing: f32, uv0: UvGrad, uv1: UvGrad,
                         dp_dx: vec3<f32>, dp_dy: vec3<f32>) -> ExtSample {
    let e = material_ext[row];
    var x: ExtSample;
    x.row = row;
    x.cc = vec2<f32>(1.0);
    x.cc_normal = ng;
    x.sheen = vec4<f32>(1.0);
    x.specular = vec4<f32>(1.0);
    x.tr = vec2<f32>(1.0);
    x.irid = vec2<f32>(1.0);
    x.aniso_dir = vec3<f32>(0.0);
    x.aniso = 1.0;
    x.dt = vec4<f32>(1.0);
    let flags = e.info.x;
#ifdef CLEARCOAT
    if ((flags & EXT_CLEARCOAT) != 0u) {
        x.cc = vec2<f32>(ext_tex(e, 0u, uv0, uv1).r, ext_tex(e, 1u, uv0, uv1).g);
        if (e.tex[0].z != NO_TEXTURE) {
            let g = ext_slot_uv(e, 2u, uv0, uv1);
            let tn = sample_slot(e.tex[0].z, g, ext_sampler_bits(e, 2u)).xyz * 2.0 - vec3<f32>(1.0);
            x.cc_normal = ext_normal_from_texture(tn, e.clearcoat.z, in, ng, facing, draws[in.draw].flags, g,
                                                  dp_dx, dp_dy);
        }
    }
#endif
#ifdef SHEEN
    if ((flags & EXT_SHEEN) != 0u) {
        x.sheen = vec4<f32>(ext_tex(e, 3u, uv0, uv1).rgb, ext_tex(e, 4u, uv0, uv1).a);
    }
#endif
#ifdef SPECULAR
    if ((flags & EXT_SPECULAR) != 0u) {
        x.specular = vec4<f32>(ext_tex(e, 6u, uv0, uv1).rgb, ext_tex(e, 5u, uv0, uv1).a);
    }
#endif
#ifdef TRANSMISSION
    if ((flags & EXT_TRANSMISSION) != 0u) {
        x.tr = vec2<f32>(ext_tex(e, 7u, uv0, uv1).r, ext_tex(e, 8u, uv0, uv1).g);
    }
#endif
#ifdef IRIDESCENCE
    if ((flags & EXT_IRIDESCENCE) != 0u) {
        x.irid = vec2<f32>(ext_tex(e, 9u, uv0, uv1).r, ext_tex(e, 10u, uv0, uv1).g);
    }
#endif
#ifdef DIFFUSE_TRANSMISSION
    if ((flags & EXT_DIFFUSE_TRANSMISSION) != 0u) {
        x.dt = vec4<f32>(ext_tex(e, 13u, uv0, uv1).rgb, ext_tex(e, 12u, uv0, uv1).a);
        // KHR_materials_volume: the diffusely transmitted light crosses the volume's thickness (factor x
        // texture G x the draw's mean scale), Beer-Lambert attenuationColor^(d / attenuationDistance), as the
        // reference renderer; it multiplies every term of the lobe, so it is folded into its colour here.
        let d = e.transmission.y * ext_tex(e, 8u, uv0, uv1).g * draw_mean_scale(draws[in.draw]);
        if ((flags & EXT_VOLUME) != 0u && e.transmission.z > 0.0 && d > 0.0) {
            x.dt = vec4<f32>(x.dt.rgb * pow(e.attenuation.rgb, vec3<f32>(d / e.transmission.z)), x.dt.a);
        }
    }
#endif
#ifdef ANISOTROPY
    if ((flags & EXT_ANISOTROPY) != 0u) {
        // KHR_materials_anisotropy: direction = rotation x (texture RG x 2 - 1, else +u), in the tangent frame
        // (the viewer's mat3(t, b, n) x normalize(vec3(direction, 0))); strength texture B.
        let g = ext_slot_uv(e, 11u, uv0, uv1);
        var dir = vec2<f32>(1.0, 0.0);
        if (e.tex[2].w != NO_TEXTURE) {
            let a = sample_slot(e.tex[2].w, g, ext_sampler_bits(e, 11u));
            dir = a.xy * 2.0 - vec2<f32>(1.0);
            x.aniso = a.z;
        }
        let c = e.anisotropy.x;
        let s = e.anisotropy.y;
        let d = vec2<f32>(c * dir.x - s * dir.y, s * dir.x + c * dir.y);
        x.aniso_dir = ext_normal_from_texture(vec3<f32>(d, 0.0), 1.0, in, ng, facing, draws[in.draw].flags, g,
                                              dp_dx, dp_dy);
    }
#endif
    return x;
}
