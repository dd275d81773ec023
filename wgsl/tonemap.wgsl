// Tonemap / output: exposure, operator, sRGB encode into the swap-chain or offscreen format.
// Fragment variant by default; TONEMAP_CS builds the compute variant that writes an rgba8unorm
// storage texture (sRGB-encoded by hand, MANUAL_SRGB) for offscreen targets.
#include "gen_structs.wgsl"
#include "common_output.wgsl"

@group(0) @binding(0) var<uniform> frame: Frame;
@group(1) @binding(0) var hdr: texture_2d<f32>;

#ifdef TONEMAP_CS
@group(1) @binding(1) var ldr_out: texture_storage_2d<rgba8unorm, write>;

@compute @workgroup_size(16, 16, 1)
fn main(@builtin(global_invocation_id) gid: vec3<u32>) {
    let size = vec2<u32>(frame.viewport.xy);
    if (gid.x >= size.x || gid.y >= size.y) {
        return;
    }
    let c = textureLoad(hdr, vec2<i32>(gid.xy), 0).rgb;
    textureStore(ldr_out, vec2<i32>(gid.xy), vec4<f32>(encode_output(tonemap(c, frame.exposure, frame.tonemap)), 1.0));
}
#else
#include "common_fullscreen.wgsl"

@fragment
fn fs_main(@builtin(position) pos: vec4<f32>) -> @location(0) vec4<f32> {
    let c = textureLoad(hdr, vec2<i32>(pos.xy), 0).rgb;
    return vec4<f32>(encode_output(tonemap(c, frame.exposure, frame.tonemap)), 1.0);
}
#endif
