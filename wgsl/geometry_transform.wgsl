// The one vertex transform of the visibility-buffer paths (the hardware vis pass and the compute
// rasterizer call it, so both put a vertex at bit-identical clip coordinates): model -> camera-relative
// world -> clip through the draw record and the bound View (common_camera_relative.wgsl: the draw's
// translation made relative to the eye from its hi/lo pair, no absolute position on the GPU).
#include "common_camera_relative.wgsl"

fn clip_position(d: Draw, p: vec3<f32>) -> vec4<f32> {
    return view.clip_from_rel * vec4<f32>(draw_point_rel(d, p), 1.0);
}
