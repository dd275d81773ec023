// The sky: the environment's radiance seen along the camera ray through a pixel. The one sky of
// both lighting paths (the compute kernel's empty pixels, the fragment path's sky pass). The including
// file declares `frame`, `view`, `sky_cube` (the environment's radiance cube, sampled at mip 0) and
// `env_sampler`, and includes common_brdf.wgsl (clamp_hdr).

// `pixel_centre` in pixels of the targets drawn from `view`. Two points on the pixel's ray (reversed-Z:
// z = 1 near plane, z = 0.5 further out) through the rotation-only inverse: their difference is the
// view direction for perspective and orthographic cameras alike, and avoids the w = 0 of the far
// plane of an infinite projection.
fn sky_radiance(pixel_centre: vec2<f32>) -> vec3<f32> {
    let uv = pixel_centre * view.viewport.zw;
    let ndc = vec2<f32>(uv.x * 2.0 - 1.0, 1.0 - uv.y * 2.0);
    let p_near = view.world_from_clip_rot * vec4<f32>(ndc, 1.0, 1.0);
    let p_mid = view.world_from_clip_rot * vec4<f32>(ndc, 0.5, 1.0);
    var dir = p_mid.xyz / p_mid.w - p_near.xyz / p_near.w;
    if (!(dot(dir, dir) > 1e-30)) {  // degenerate matrix: look at +Y rather than sample NaN
        dir = vec3<f32>(0.0, 1.0, 0.0);
    }
    return clamp_hdr(textureSampleLevel(sky_cube, env_sampler, dir, 0.0).rgb * frame.env_intensity);
}
