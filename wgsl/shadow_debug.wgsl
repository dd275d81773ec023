// Shadow debug views (benzin/render/passes/shadow_debug.py). CASCADE_VIEW: each pixel tinted by the
// sun cascade its view depth falls in (red, green, blue, yellow; grey beyond the last), times its sun
// visibility, so cascade seams and acne show; ATLAS_VIEW: the atlas's depth (white = nearest the
// light, black = empty) letterboxed into the output, every tile outlined (cascades cyan, local lights
// magenta). Without SHADOWS (nothing casts) both show the albedo at half brightness.
#include "gen_layout_shadow_debug.wgsl"
#include "common_fullscreen.wgsl"
#include "lighting_common.wgsl"
#include "common_output.wgsl"

const CASCADE_TINT = array<vec3<f32>, 4>(vec3<f32>(1.0, 0.35, 0.3), vec3<f32>(0.35, 1.0, 0.35),
                                         vec3<f32>(0.35, 0.55, 1.0), vec3<f32>(1.0, 0.95, 0.3));

fn albedo_at(p: vec2<i32>) -> vec3<f32> {
    return textureLoad(gb_albedo, p, 0).rgb;
}

@fragment
fn fs_main(@builtin(position) pos: vec4<f32>) -> @location(0) vec4<f32> {
    let p = vec2<i32>(pos.xy * view.viewport.xy * frame.output_viewport.zw);
    let depth = textureLoad(gb_depth, p, 0).r;
#ifndef SHADOWS
    return vec4<f32>(encode_output(albedo_at(p) * 0.5), 1.0);
#else
#ifdef ATLAS_VIEW
    // Fit the atlas into the output, keeping its aspect.
    let out_size = frame.output_viewport.xy;
    let a = shadow_info.atlas.xy;
    let s = min(out_size.x / a.x, out_size.y / a.y);
    let uv = (pos.xy - 0.5 * (out_size - a * s)) / (a * s);
    if (any(uv < vec2<f32>(0.0)) || any(uv > vec2<f32>(1.0))) {
        return vec4<f32>(0.05, 0.05, 0.05, 1.0);
    }
    let texel = vec2<i32>(uv * a);
    var c = vec3<f32>(pow(textureLoad(shadow_depth, texel, 0).r, 0.25));
    let edge = 1.5 / (a * s);  // about one output pixel, in atlas uv
    for (var i = 0u; i < arrayLength(&shadow_views); i = i + 1u) {
        let r = shadow_views[i].rect;
        let inside = all(uv >= r.xy) && all(uv <= r.xy + r.zw);
        let interior = all(uv >= r.xy + edge) && all(uv <= r.xy + r.zw - edge);
        if (shadow_views[i].tile > 0.0 && inside && !interior) {
            c = select(vec3<f32>(1.0, 0.2, 1.0), vec3<f32>(0.2, 1.0, 1.0), shadow_views[i].kind == SHADOW_ORTHO);
        }
    }
    return vec4<f32>(encode_output(c), 1.0);
#else
    if (depth <= 0.0) {
        return vec4<f32>(0.0, 0.0, 0.0, 1.0);
    }
    let s = read_surface(p);
    let vp = view_position(vec2<f32>(p), depth);
    shadow_begin(vp, s.normal, vec2<f32>(p) + vec2<f32>(0.5));
    var tint = vec3<f32>(0.5);
    for (var k = 0u; k < shadow_info.cascades; k = k + 1u) {
        if (-vp.z <= shadow_info.splits[k]) {
            tint = CASCADE_TINT[k];
            break;
        }
    }
    var vis = 1.0;
    if (shadow_info.cascades > 0u && dot(s.normal, -frame.sun_direction) > 0.0) {
        vis = sun_shadow();
    }
    let shade = 0.25 + 0.75 * vis;
    return vec4<f32>(encode_output(tint * (0.35 + 0.65 * albedo_at(p)) * shade), 1.0);
#endif
#endif
}
