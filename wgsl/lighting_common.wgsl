// Deferred lighting shared by the fragment and the compute variants: G-buffer decode, position
// reconstruction from depth, the glTF BRDF over the sun and the punctual lights, ambient / IBL, emission.
//
// Defines: LIGHTS (a light buffer exists), ENV (environment cubemap + SH), EMISSIVE_TARGET,
// NORMAL_OCT / NORMAL_UNORM (G-buffer normal encoding), SUN (a directional light is on).
#include "gen_structs.wgsl"
#include "common_brdf.wgsl"
#include "common_normal.wgsl"
#ifdef ENV
#include "common_ibl.wgsl"
#endif

@group(0) @binding(0) var<uniform> frame: Frame;
#ifdef ENV
@group(0) @binding(1) var<uniform> env_sh: EnvSH;
#endif
@group(1) @binding(0) var gb_albedo: texture_2d<f32>;
@group(1) @binding(1) var gb_normal: texture_2d<f32>;
@group(1) @binding(2) var gb_material: texture_2d<f32>;
@group(1) @binding(3) var gb_depth: texture_depth_2d;
#ifdef EMISSIVE_TARGET
@group(1) @binding(4) var gb_emissive: texture_2d<f32>;
#endif
#ifdef LIGHTS
@group(2) @binding(0) var<storage, read> lights: array<Light>;
#endif
#ifdef ENV
@group(2) @binding(1) var env_cube: texture_cube<f32>;
@group(2) @binding(2) var env_sampler: sampler;
#endif

// World position from a depth-buffer value (reversed-Z) at pixel centre `pixel`.
// Reconstructs in view space through view_from_clip (no large translations in that matrix), then to world.
fn view_position(pixel: vec2<f32>, depth: f32) -> vec3<f32> {
    let uv = (pixel + vec2<f32>(0.5)) * frame.viewport.zw;
    let ndc = vec4<f32>(uv.x * 2.0 - 1.0, 1.0 - uv.y * 2.0, depth, 1.0);
    let v = frame.view_from_clip * ndc;
    return v.xyz / v.w;
}

fn read_surface(p: vec2<i32>) -> Surface {
    let a = textureLoad(gb_albedo, p, 0);
    let nn = textureLoad(gb_normal, p, 0);
    let mat = textureLoad(gb_material, p, 0);
    var s: Surface;
    s.base_color = a.rgb;
    s.occlusion = a.a;
    s.roughness = mat.r;
    s.metallic = mat.g;
#ifdef NORMAL_OCT
#ifdef NORMAL_UNORM
    s.normal = oct_decode(nn.xy * 2.0 - vec2<f32>(1.0));
#else
    s.normal = oct_decode(nn.xy);
#endif
#else
    s.normal = safe_normalize(nn.xyz, vec3<f32>(0.0, 1.0, 0.0));
#endif
#ifdef EMISSIVE_TARGET
    s.emissive = textureLoad(gb_emissive, p, 0).rgb;
#else
    s.emissive = vec3<f32>(0.0);
#endif
    return s;
}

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

// The view direction (unit, towards the eye) of a view-space position, in world space.
fn view_dir_world(vp: vec3<f32>) -> vec3<f32> {
    return safe_normalize((frame.world_from_view * vec4<f32>(-vp, 0.0)).xyz, vec3<f32>(0.0, 0.0, 1.0));
}

fn world_of_view(vp: vec3<f32>) -> vec3<f32> {
    return (frame.world_from_view * vec4<f32>(vp, 1.0)).xyz;
}
