// Deferred lighting as a fullscreen triangle (the thesis's pass): every pixel loops over all lights.
// Empty pixels (depth 0 with reversed-Z) get the background; the sky pass then fills them when an
// environment exists.
#include "gen_layout_lighting_fs.wgsl"
#include "common_fullscreen.wgsl"
#include "lighting_common.wgsl"

@fragment
fn fs_main(@builtin(position) pos: vec4<f32>) -> @location(0) vec4<f32> {
    let p = vec2<i32>(pos.xy);
    let depth = textureLoad(gb_depth, p, 0).r;
    if (depth <= 0.0) {
        return vec4<f32>(frame.background, 0.0);  // alpha = coverage (0: background)
    }
    let s = read_surface(p);
    if (textureLoad(gb_material, p, 0).b > 0.5) {  // KHR_materials_unlit
        return vec4<f32>(clamp_hdr(s.base_color * frame.exposure + s.emissive), 1.0);
    }
    let vp = view_position(pos.xy - vec2<f32>(0.5), depth);
    let pos_rel = rel_of_view(vp);
    let v = view_dir_at_pixel(pos.xy);
    var c = shade_base(s, v);
#ifdef LIGHTS
    for (var i = 0u; i < frame.light_count; i = i + 1u) {
        c = c + shade_light(s, pos_rel, v, lights[i]);
    }
#endif
    return vec4<f32>(clamp_hdr(c), 1.0);
}
