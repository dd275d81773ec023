// The depth output: the reversed-Z depth buffer -> distance along the camera axis (view-space -z, in
// scene units), +inf where no surface was drawn. One texel per G-buffer texel; the point is taken at
// the pixel centre through view_from_clip, so finite and infinite far planes and orthographic
// cameras all come out right (infinite perspective: z = near / depth, exact to float32 rounding).
#include "gen_layout_depth_linear.wgsl"

@compute @workgroup_size(8, 8, 1)
fn main(@builtin(global_invocation_id) gid: vec3<u32>) {
    let size = textureDimensions(out_depth);
    if (gid.x >= size.x || gid.y >= size.y) {
        return;
    }
    let p = vec2<i32>(gid.xy);
    let d = textureLoad(depth, p, 0).r;
    var z = bitcast<f32>(0x7f800000u);  // +inf: background (the depth buffer's clear value, 0)
    if (d > 0.0) {
        let uv = (vec2<f32>(gid.xy) + vec2<f32>(0.5)) / vec2<f32>(size);
        let v = view.view_from_clip * vec4<f32>(uv.x * 2.0 - 1.0, 1.0 - uv.y * 2.0, d, 1.0);
        z = -v.z / v.w;
    }
    textureStore(out_depth, p, vec4<f32>(z, 0.0, 0.0, 0.0));
}
