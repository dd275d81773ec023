// Sky: the radiance cube behind everything. One fullscreen triangle at clip z = 0, the far plane
// under benzin's reversed-Z; with depth compare "equal" against a buffer cleared to 0 (and writes
// off) only pixels no geometry touched get sky, at no overdraw cost.
#include "common_ibl.wgsl"
#include "common_fullscreen.wgsl"

struct SkyUniforms {
    world_from_clip_rot: mat4x4<f32>,  // inverse(clip_from_view * rotation-only view_from_world)
    intensity: f32,
    lod: f32,                          // mip of the radiance cube: 0 sharp, higher = blurred
    _pad: vec2<f32>,
};

@group(0) @binding(0) var<uniform> sky: SkyUniforms;
@group(0) @binding(1) var radiance: texture_cube<f32>;
@group(0) @binding(2) var radiance_sampler: sampler;

@fragment
fn fs_main(in: FullscreenOut) -> @location(0) vec4<f32> {
    let ndc = vec2<f32>(in.uv.x * 2.0 - 1.0, 1.0 - in.uv.y * 2.0);
    // Two points on the pixel's ray (reversed-Z: z = 1 near plane, z = 0.5 further out). Their
    // difference is the view direction for perspective and orthographic cameras alike, and avoids
    // the w = 0 of the far plane of an infinite projection.
    let p_near = sky.world_from_clip_rot * vec4<f32>(ndc, 1.0, 1.0);
    let p_mid = sky.world_from_clip_rot * vec4<f32>(ndc, 0.5, 1.0);
    var dir = p_mid.xyz / p_mid.w - p_near.xyz / p_near.w;
    if (!(dot(dir, dir) > 1e-30)) {  // degenerate matrix: look at +Y rather than sample NaN
        dir = vec3<f32>(0.0, 1.0, 0.0);
    }
    let c = textureSampleLevel(radiance, radiance_sampler, dir, sky.lod).rgb * sky.intensity;
    return vec4<f32>(clamp(c, vec3<f32>(0.0), vec3<f32>(IBL_F16_MAX)), 1.0);
}
