// Debug views of the G-buffer (the thesis's list): albedo, normal, emissive, roughness, metalness,
// occlusion, depth, reconstructed world position. Reads the G-buffer only, so the lighting pass is
// culled from the graph while a debug view is shown.
#include "gen_layout_debug_view.wgsl"
#include "common_brdf.wgsl"
#include "common_camera_relative.wgsl"
#include "common_normal.wgsl"
#include "common_output.wgsl"
#include "common_fullscreen.wgsl"


@fragment
fn fs_main(@builtin(position) pos: vec4<f32>) -> @location(0) vec4<f32> {
    // G-buffer texel under this output pixel (render_scale may make them differ).
    let p = vec2<i32>(pos.xy * view.viewport.xy * frame.output_viewport.zw);
    let depth = textureLoad(gb_depth, p, 0).r;
    let mode = frame.view_mode;
    if (depth <= 0.0 && mode != VIEW_DEPTH) {
        return vec4<f32>(0.0, 0.0, 0.0, 1.0);
    }
    switch mode {
        case VIEW_ALBEDO: {
            // Base colour as authored (sRGB-encoded in the 8-bit image, like the texture).
            return vec4<f32>(encode_output(textureLoad(gb_albedo, p, 0).rgb), 1.0);
        }
        case VIEW_NORMAL: {
            let e = textureLoad(gb_normal, p, 0);
#ifdef NORMAL_OCT
#ifdef NORMAL_UNORM
            let n = oct_decode(e.xy * 2.0 - vec2<f32>(1.0));
#else
            let n = oct_decode(e.xy);
#endif
#else
            let n = safe_normalize(e.xyz, vec3<f32>(0.0, 1.0, 0.0));
#endif
            return vec4<f32>(encode_data(n * 0.5 + vec3<f32>(0.5)), 1.0);
        }
        case VIEW_EMISSIVE: {
#ifdef EMISSIVE_TARGET
            let em = textureLoad(gb_emissive, p, 0).rgb;
            return vec4<f32>(encode_output(tonemap(em, frame.tonemap)), 1.0);
#else
            return vec4<f32>(0.0, 0.0, 0.0, 1.0);
#endif
        }
        case VIEW_ROUGHNESS: { return vec4<f32>(encode_data(vec3<f32>(textureLoad(gb_material, p, 0).r)), 1.0); }
        case VIEW_METALNESS: { return vec4<f32>(encode_data(vec3<f32>(textureLoad(gb_material, p, 0).g)), 1.0); }
        case VIEW_OCCLUSION: { return vec4<f32>(encode_data(vec3<f32>(textureLoad(gb_albedo, p, 0).a)), 1.0); }
        case VIEW_DEPTH: {
            // View distance d shown as 1 / (1 + d): white at the eye, 0.5 at one unit, black at infinity.
            let z = select(view.near / max(depth, 1e-30), 1e30, depth <= 0.0);
            return vec4<f32>(encode_data(vec3<f32>(1.0 / (1.0 + z))), 1.0);
        }
        case VIEW_POSITION: {
            // Reconstructed world position, fract() per axis: a 1-unit grid that slides if reconstruction is
            // off. Camera-relative reconstruction, then the eye's exact fractional part: right 1e7 m out.
            let px = pos.xy * view.viewport.xy * frame.output_viewport.zw;
            return vec4<f32>(encode_data(world_fract(rel_at_pixel(px, depth))), 1.0);
        }
        default: { return vec4<f32>(1.0, 0.0, 1.0, 1.0); }
    }
}
