// Sky for the fragment lighting path: one fullscreen triangle at clip z = 0, the far plane under
// benzin's reversed-Z; with depth compare "equal" against a buffer cleared to 0 (and writes off) only
// pixels no geometry touched get sky, at no overdraw cost. The colour is common_sky.wgsl's
// sky_radiance, which the compute lighting kernel calls for the same pixels.
#include "gen_layout_sky.wgsl"
#include "common_brdf.wgsl"
#include "common_fullscreen.wgsl"
#include "common_sky.wgsl"

@fragment
fn fs_main(@builtin(position) pos: vec4<f32>) -> @location(0) vec4<f32> {
    return vec4<f32>(sky_radiance(pos.xy), 0.0);  // background: coverage 0 (the alpha output)
}
