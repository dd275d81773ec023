// The mip chain of the opaque HDR copy the transmission pass refracts (passes/transmission.py):
// LEVEL0 copies the lit image, LEVELK averages the 2x2 texels of the level above (odd sizes: the last
// row / column is clamped, a slight over-weighting at the edge).
#include "gen_layout_transmission_mips.wgsl"

@compute @workgroup_size(8, 8, 1)
fn main(@builtin(global_invocation_id) gid: vec3<u32>) {
    let size = textureDimensions(mip_dst);
    if (gid.x >= size.x || gid.y >= size.y) {
        return;
    }
    let p = vec2<i32>(gid.xy);
#ifdef LEVEL0
    let c = textureLoad(mip_src, p, 0);
#else
    let prev = vec2<i32>(textureDimensions(mip_prev)) - vec2<i32>(1);
    let q = p * 2;
    // each texel scaled before the sum: four rgba32float values near its HDR_MAX would overflow first
    let c = textureLoad(mip_prev, min(q, prev)) * 0.25 + textureLoad(mip_prev, min(q + vec2<i32>(1, 0), prev)) * 0.25
        + textureLoad(mip_prev, min(q + vec2<i32>(0, 1), prev)) * 0.25
        + textureLoad(mip_prev, min(q + vec2<i32>(1, 1), prev)) * 0.25;
#endif
    textureStore(mip_dst, p, vec4<f32>(c.rgb, 1.0));
}
