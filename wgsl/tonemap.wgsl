// Tonemap / output: operator and sRGB encode of the pre-exposed HDR image into the swap-chain or offscreen format.
// Fragment variant by default; TONEMAP_CS builds the compute variant that writes an rgba8unorm
// storage texture (sRGB-encoded by hand, MANUAL_SRGB) for offscreen targets. TONEMAP_OP (a define, the
// index of the operator in TONEMAPS) picks the operator: a uniform there makes lavapipe recompile per bind.
#include "gen_layout_tonemap.wgsl"
#include "common_output.wgsl"

fn hdr_at(pixel_centre: vec2<f32>) -> vec3<f32> {
    return textureSampleLevel(hdr, hdr_sampler, pixel_centre * frame.output_viewport.zw, 0.0).rgb;
}

#ifdef TONEMAP_CS
@compute @workgroup_size(16, 16, 1)
fn main(@builtin(global_invocation_id) gid: vec3<u32>) {
    let size = vec2<u32>(frame.output_viewport.xy);
    if (gid.x >= size.x || gid.y >= size.y) {
        return;
    }
    let c = hdr_at(vec2<f32>(gid.xy) + vec2<f32>(0.5));
    textureStore(ldr_out, vec2<i32>(gid.xy), vec4<f32>(encode_output(tonemap(c, TONEMAP_OP)), 1.0));
}
#else
#include "common_fullscreen.wgsl"

@fragment
fn fs_main(@builtin(position) pos: vec4<f32>) -> @location(0) vec4<f32> {
    let c = hdr_at(pos.xy);
    return vec4<f32>(encode_output(tonemap(c, TONEMAP_OP)), 1.0);
}
#endif
