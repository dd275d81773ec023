// Tonemap / output: operator and sRGB encode of the pre-exposed HDR image into the swap-chain or offscreen format.
// Fragment variant by default; TONEMAP_CS builds the compute variant that writes an rgba8unorm
// storage texture (sRGB-encoded by hand, MANUAL_SRGB) for offscreen targets. TONEMAP_OP (a define, the
// index of the operator in TONEMAPS) picks the operator: a uniform there makes lavapipe recompile per bind.
// TRANSPARENT_BG: the output's alpha is the HDR image's coverage (straight alpha: the premultiplied
// colour the transparent pass blended over an empty background is divided by it before the tonemap);
// otherwise the output is opaque.
#include "gen_layout_tonemap.wgsl"
#include "common_output.wgsl"

fn hdr_at(pixel_centre: vec2<f32>) -> vec4<f32> {
    // Same size (render_scale 1): the texel itself; bilinear filtering at a texel centre still mixes in
    // ~1/256 of a neighbour on some hardware, which un-premultiplying a transparent edge would amplify.
    let size = vec2<f32>(textureDimensions(hdr));
    if (all(size == frame.output_viewport.xy)) {
        return textureLoad(hdr, vec2<i32>(pixel_centre), 0);
    }
    return textureSampleLevel(hdr, hdr_sampler, pixel_centre * frame.output_viewport.zw, 0.0);
}

fn display(h: vec4<f32>) -> vec4<f32> {
#ifdef TRANSPARENT_BG
    // Coverage below half an 8-bit step is background: its colour would be noise divided by ~0.
    let a = select(0.0, clamp(h.a, 0.0, 1.0), h.a >= 0.5 / 255.0);
    let c = select(vec3<f32>(0.0), h.rgb / max(a, 1e-6), a > 0.0);
    return vec4<f32>(encode_output(tonemap(c, TONEMAP_OP)), a);
#else
    return vec4<f32>(encode_output(tonemap(h.rgb, TONEMAP_OP)), 1.0);
#endif
}

#ifdef TONEMAP_CS
@compute @workgroup_size(16, 16, 1)
fn main(@builtin(global_invocation_id) gid: vec3<u32>) {
    let size = vec2<u32>(frame.output_viewport.xy);
    if (gid.x >= size.x || gid.y >= size.y) {
        return;
    }
    textureStore(ldr_out, vec2<i32>(gid.xy), display(hdr_at(vec2<f32>(gid.xy) + vec2<f32>(0.5))));
}
#else
#include "common_fullscreen.wgsl"

@fragment
fn fs_main(@builtin(position) pos: vec4<f32>) -> @location(0) vec4<f32> {
    return display(hdr_at(pos.xy));
}
#endif
