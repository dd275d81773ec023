// Shading functions shared by deferred lighting (lighting_common.wgsl) and the forward transparent pass.
// The including file declares `frame`, and with LIGHTS `lights`, with ENV `env_sh`, `env_cube`, `env_sampler`.
#ifdef ENV
#include "common_ibl.wgsl"
#endif

#ifdef LIGHTS
// One punctual light's contribution at world position `wp`.
fn shade_light(s: Surface, wp: vec3<f32>, v: vec3<f32>, light: Light) -> vec3<f32> {
    let to_light = light.position - wp;
    let dist2 = dot(to_light, to_light);
    if (light.cull_radius > 0.0 && dist2 > light.cull_radius * light.cull_radius) {
        return vec3<f32>(0.0);
    }
    let l = to_light * inverseSqrt(max(dist2, 1e-16));
    var att = range_attenuation(dist2, light.range);
    if (light.kind == 1u) {
        att = att * spot_attenuation(light.direction, -l, light.spot_scale, light.spot_offset);
    }
    return brdf_direct(s, v, l, light.color * att);
}
#endif

// Everything but the punctual lights: sun, ambient or image-based light, emission.
fn shade_base(s: Surface, v: vec3<f32>) -> vec3<f32> {
    var c = vec3<f32>(0.0);
    if (frame.sun_intensity > 0.0) {
        c = c + brdf_direct(s, v, -frame.sun_direction, frame.sun_color * frame.sun_intensity);
    }
#ifdef ENV
    let n_dot_v = max(dot(s.normal, v), MIN_DOT);
    let f0 = mix(vec3<f32>(0.04), s.base_color, s.metallic);
    let c_diff = mix(s.base_color, vec3<f32>(0.0), s.metallic);
    var sh: array<vec4<f32>, 9>;
    sh[0] = env_sh.c0; sh[1] = env_sh.c1; sh[2] = env_sh.c2; sh[3] = env_sh.c3; sh[4] = env_sh.c4;
    sh[5] = env_sh.c5; sh[6] = env_sh.c6; sh[7] = env_sh.c7; sh[8] = env_sh.c8;
    let diffuse = c_diff * ibl_irradiance_sh(s.normal, sh);
    let r = reflect(-v, s.normal);
    let spec = ibl_specular(env_cube, env_sampler, r, s.roughness, frame.env_mips) * env_brdf_approx(f0, s.roughness, n_dot_v);
    c = c + (diffuse + spec) * (s.occlusion * frame.env_intensity);
#endif
    // Constant ambient (the thesis's 0.1 x albedo, as a setting), darkened by occlusion.
    c = c + s.base_color * (frame.ambient * s.occlusion);
    return c + s.emissive;
}

// The view direction (unit, towards the eye) at an output pixel centre, in world space: the reverse
// of the camera ray through it, taken from two points on that ray (reversed-Z depths 1 and 0.5), so
// it is right for perspective (rays from the eye) and orthographic (parallel rays) cameras alike.
fn view_dir_at_pixel(pixel_centre: vec2<f32>) -> vec3<f32> {
    let uv = pixel_centre * view.viewport.zw;
    let ndc = vec2<f32>(uv.x * 2.0 - 1.0, 1.0 - uv.y * 2.0);
    let a = view.view_from_clip * vec4<f32>(ndc, 1.0, 1.0);
    let b = view.view_from_clip * vec4<f32>(ndc, 0.5, 1.0);
    let d = b.xyz / b.w - a.xyz / a.w;  // view space: no large translations, precise
    return safe_normalize((view.world_from_view * vec4<f32>(-d, 0.0)).xyz, vec3<f32>(0.0, 0.0, 1.0));
}

fn world_of_view(vp: vec3<f32>) -> vec3<f32> {
    return (view.world_from_view * vec4<f32>(vp, 1.0)).xyz;
}
