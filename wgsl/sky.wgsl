// Sky for the fragment lighting path: one fullscreen triangle at clip z = 0, the far plane under
// benzin's reversed-Z; with depth compare "equal" against a buffer cleared to 0 (and writes off) only
// pixels no geometry touched get sky, at no overdraw cost. The colour is common_sky.wgsl's
// sky_radiance, which the compute lighting kernel calls for the same pixels. With DISPLAY_OUT it is the forward
// pass's last draw into the display image.
#include "gen_layout_sky.wgsl"
#include "common_brdf.wgsl"
#include "common_fullscreen.wgsl"
#include "common_sky.wgsl"
#ifdef DISPLAY_OUT
#include "common_output.wgsl"
#endif

@fragment
fn fs_main(@builtin(position) pos: vec4<f32>) -> @location(0) vec4<f32> {
#ifdef DISPLAY_OUT
    // drawn last in the forward pass that writes the display image (passes/forward.py ForwardDisplay): the value
    // the tonemap pass would write from the HDR sky, opaque as its output is
    return vec4<f32>(encode_output(tonemap(clamp_hdr(sky_radiance(pos.xy)), TONEMAP_OP)), 1.0);
#else
    return vec4<f32>(sky_radiance(pos.xy), 0.0);  // background: coverage 0 (the alpha output)
#endif
}
