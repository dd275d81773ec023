// Deferred lighting as a fullscreen triangle (the thesis's pass): every pixel shades its clusters' lights.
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
#ifdef CLUSTER_CHECK
        return vec4<f32>(0.0, 0.0, 0.0, 1.0);
#else
        return vec4<f32>(frame.background, 0.0);  // alpha = coverage (0: background)
#endif
    }
    let s = read_surface(p);
    if (textureLoad(gb_material, p, 0).b > 0.5) {  // KHR_materials_unlit
#ifdef CLUSTER_CHECK
        return vec4<f32>(0.0, 0.0, 0.0, 1.0);
#else
        return vec4<f32>(clamp_hdr(s.base_color * frame.exposure + s.emissive), 1.0);
#endif
    }
    let vp = view_position(pos.xy - vec2<f32>(0.5), depth);
    let pos_rel = rel_of_view(vp);
    let v = view_dir_at_pixel(pos.xy);
#ifdef CLUSTER_CHECK
    return vec4<f32>(clamp_hdr(cluster_check(s, pos_rel, vp, v, vec2<u32>(pos.xy))), 1.0);
#else
#ifdef SHADOWS
    shadow_begin(vp, s.normal, pos.xy);
#endif
    var c = shade_base(s, v);
#ifdef LIGHTS
    c = c + shade_lights(s, pos_rel, vp, v, vec2<u32>(pos.xy));
#endif
    return vec4<f32>(clamp_hdr(c), 1.0);
#endif
}
