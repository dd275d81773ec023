// Shading functions shared by deferred lighting (lighting_common.wgsl) and the forward transparent pass.
// The including file declares `frame`, `view`, with LIGHTS the lights and with CLUSTERS their clusters
// (LIGHTS_ENV_GROUP), with ENV `env_sh`, `env_cube`, `env_sampler`, `env_dfg`. Positions are camera-relative;
// every result is pre-exposed (x frame.exposure: the Frame's sun, ambient and environment terms arrive exposed,
// lights are multiplied here).
#include "common_camera_relative.wgsl"
#ifdef ENV
#include "common_ibl.wgsl"
#endif
#ifdef SHADE_EXT
#include "lighting_shade_ext.wgsl"
#endif
#ifdef SHADOWS
#include "common_shadow.wgsl"
#endif

#ifdef LIGHTS
#include "common_clusters.wgsl"

// One punctual light's contribution at `p` (camera-relative, common_camera_relative.wgsl), pre-exposed.
// The exposure multiplies the light's intensity first, so a 1e-30 cd light at +100 EV is as exact as
// a 1 cd one at 0 EV. The distance guard is relative to the distance to the eye (the pixel footprint's
// scale), so the image is the same for a 1e-8 m scene as for a 1e8 m one.
fn shade_light(s: Surface, p: vec3<f32>, v: vec3<f32>, light: Light) -> vec3<f32> {
    let to_light = light_position_rel(light) - p;
    let dist2 = dot(to_light, to_light);
    let cull = light_cull_radius(light);
    if (cull > 0.0 && dist2 > cull * cull) {
        return vec3<f32>(0.0);
    }
    let d2 = max(dist2, max(1e-12 * dot(p, p), 1e-37));  // relative guard: a light touching the surface
    let l = to_light * inverseSqrt(d2);
    var att = range_attenuation(dist2, light.range, d2);
#ifdef SPOTS
    // (only where the frame has spot lights: llvmpipe runs this branch's storage read for every light otherwise)
    if (light.spot != NO_SPOT) {
        let cone = spots[light.spot];
        att = att * spot_attenuation(cone.direction, -l, cone.scale, cone.offset);
    }
#endif
#ifdef SHADOWS
    if (att > 0.0 && dot(s.normal, l) > 0.0) {
        att = att * light_shadow(light, l);
    }
#endif
    return brdf_direct(s, v, l, (light.color * frame.exposure) * att);
}

#include "lighting_clustered.wgsl"
#endif

// Everything but the punctual lights: sun, ambient or image-based light, emission.
fn shade_base(s: Surface, v: vec3<f32>) -> vec3<f32> {
    var c = vec3<f32>(0.0);
    if (frame.sun_intensity > 0.0) {
        var sun = frame.sun_color * frame.sun_intensity;
#ifdef SHADOWS
        if (dot(s.normal, -frame.sun_direction) > 0.0) {
            sun = sun * sun_shadow();
        }
#endif
        c = c + brdf_direct(s, v, -frame.sun_direction, sun);
    }
#ifdef SHADE_EXT
    c = c + ibl_ext_terms(s, v) * s.occlusion;  // lighting_shade_ext.wgsl
#elif defined(ENV)
    let n_dot_v = max(dot(s.normal, v), MIN_DOT);
    let f0 = mix(vec3<f32>(0.04), s.base_color, s.metallic);
    let c_diff = mix(s.base_color, vec3<f32>(0.0), s.metallic);
    var sh: array<vec4<f32>, 9>;
    sh[0] = env_sh.c0; sh[1] = env_sh.c1; sh[2] = env_sh.c2; sh[3] = env_sh.c3; sh[4] = env_sh.c4;
    sh[5] = env_sh.c5; sh[6] = env_sh.c6; sh[7] = env_sh.c7; sh[8] = env_sh.c8;
    // glTF fresnel_mix: the dielectric's diffuse lobe is weighted by 1 - F(v.h), integrated: (1 - 0.04) W
    let dfg = ibl_dfg(env_dfg, env_sampler, n_dot_v, s.roughness);
    let diffuse = c_diff * ((1.0 - 0.04) * dfg.z) * ibl_irradiance_sh(s.normal, sh);
    let r = reflect(-v, s.normal);
    let spec = ibl_specular(env_cube, env_sampler, r, s.roughness, frame.env_mips) * (f0 * dfg.x + vec3<f32>(dfg.y));
    c = c + (diffuse + spec) * (s.occlusion * frame.env_intensity);
#endif
    // Constant ambient (the thesis's 0.1 x albedo, as a setting), darkened by occlusion.
    c = c + s.base_color * (frame.ambient * s.occlusion);
#ifdef SHADE_EXT
    return c + emission_ext(s, v);
#else
    return c + s.emissive;
#endif
}

// The view direction (unit, towards the eye) at an output pixel centre: the reverse of the camera ray
// through it (perspective and orthographic alike).
fn view_dir_at_pixel(pixel_centre: vec2<f32>) -> vec3<f32> {
    return -pixel_ray_rel(pixel_centre).dir;
}

// The same at a rasterized surface point ``p`` (camera-relative): towards the eye from ``p`` (perspective) or
// the view's backward axis (orthographic), without unprojecting the pixel twice as pixel_ray_rel does. The
// forward passes' choice: on llvmpipe, where every instruction of a fragment shader is paid per lane, the two
// unprojections cost ~1 ms a frame of DamagedHelmet at 256x256 (docs/benchmarks.md, CPU adapters, fifth round).
fn view_dir_at_point(p: vec3<f32>) -> vec3<f32> {
    let back = normalize(view.rel_from_view[2].xyz);  // (a camera matrix may carry a scale)
    return select(back, safe_normalize(-p, back), view.perspective == 1u);
}

// A view-space point in camera-relative world space (a rotation: no large translation involved).
fn rel_of_view(vp: vec3<f32>) -> vec3<f32> {
    return (view.rel_from_view * vec4<f32>(vp, 0.0)).xyz;
}
