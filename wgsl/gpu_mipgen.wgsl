// Mip generation: each texel of mip N is the box average of its 2x2 footprint in mip N-1.
// textureLoad (not a sampler) so unfilterable formats such as r32float work on every backend;
// sRGB views decode on load and encode on store, so averaging happens in linear space.
#include "common_fullscreen.wgsl"

@group(0) @binding(0) var src: texture_2d<f32>;

@fragment
fn fs_main(@builtin(position) pos: vec4<f32>) -> @location(0) vec4<f32> {
    let dst = vec2<i32>(pos.xy);
    let last = vec2<i32>(textureDimensions(src, 0)) - vec2<i32>(1);
    let s = dst * 2;
    let c = textureLoad(src, min(s, last), 0)
        + textureLoad(src, min(s + vec2<i32>(1, 0), last), 0)
        + textureLoad(src, min(s + vec2<i32>(0, 1), last), 0)
        + textureLoad(src, min(s + vec2<i32>(1, 1), last), 0);
    return c * 0.25;
}
