// The sky: the environment's radiance seen along the camera ray through a pixel. The one sky of
// both lighting paths (the compute kernel's empty pixels, the fragment path's sky pass). The including
// file declares `frame`, `view`, `sky_cube` (the environment's radiance cube, sampled at mip 0) and
// `env_sampler`.
#include "common_camera_relative.wgsl"

// `pixel_centre` in pixels of the targets drawn from `view`: the camera ray's direction
// (common_camera_relative.wgsl: camera-relative, so it is the world direction, for perspective and
// orthographic cameras alike), pre-exposed through frame.env_intensity.
fn sky_radiance(pixel_centre: vec2<f32>) -> vec3<f32> {
    let dir = pixel_ray_rel(pixel_centre).dir;
    return clamp_hdr(textureSampleLevel(sky_cube, env_sampler, dir, 0.0).rgb * frame.env_intensity);
}
