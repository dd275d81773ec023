// The compute path's depth (r32float, written by the resolve) into a depth32float attachment, for
// the passes that depth-test in hardware (BLEND surfaces, the fragment path's sky). Compute shaders
// cannot write depth textures, and depth32float cannot be a copy destination.
#include "gen_layout_depth_copy.wgsl"
#include "common_fullscreen.wgsl"

@fragment
fn fs_main(@builtin(position) pos: vec4<f32>) -> @builtin(frag_depth) f32 {
    return textureLoad(src_depth, vec2<i32>(pos.xy), 0).x;
}
