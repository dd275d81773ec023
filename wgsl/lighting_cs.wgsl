// Deferred lighting as a compute kernel over the light clusters: one 8x8 pixel block per workgroup (a
// 32-wide subgroup covers 8x4 pixels, whose cluster lists mostly coincide), each pixel shading the lights
// of its clusters (lighting_clustered.wgsl; built by the cluster passes, render/passes/clusters.py), or with
// LIGHT_WINDOW every light of the frame's uniform window (no clusters built).
// Compute runs on the whole chip; on GPUs whose raster units are a small part of the chip (the H100:
// 2 of 66 TPCs) this is far faster than the fullscreen-triangle variant (see docs/benchmarks.md).
// Empty pixels get the sky (when ENV) or the background here, saving the fullscreen sky pass.
#include "gen_layout_lighting_cs.wgsl"
#include "lighting_common.wgsl"
#ifdef SKY
#include "common_sky.wgsl"
#endif

fn sky(pixel: vec2<f32>) -> vec3<f32> {
#ifdef SKY
    return sky_radiance(pixel + vec2<f32>(0.5));
#else
    return frame.background;
#endif
}

fn shade_pixel(p: vec2<i32>, depth: f32) -> vec3<f32> {
    let s = read_surface(p);
    if (textureLoad(gb_material, p, 0).b > 0.5) {  // KHR_materials_unlit
#ifdef CLUSTER_CHECK
        return vec3<f32>(0.0);
#else
        return s.base_color * frame.exposure + s.emissive;
#endif
    }
    let vp = view_position(vec2<f32>(p), depth);
    let pos_rel = rel_of_view(vp);
    let v = view_dir_at_pixel(vec2<f32>(p) + vec2<f32>(0.5));
#ifdef CLUSTER_CHECK
    return cluster_check(s, pos_rel, vp, v, vec2<u32>(p));
#else
#ifdef SHADOWS
    shadow_begin(vp, s.normal, vec2<f32>(p) + vec2<f32>(0.5));
#endif
    var c = shade_base(s, v);
#ifdef LIGHTS
    c = c + shade_lights(s, pos_rel, vp, v, vec2<u32>(p));
#endif
    return c;
#endif
}

@compute @workgroup_size(8, 8, 1)
fn main(@builtin(global_invocation_id) gid: vec3<u32>) {
    let size = vec2<u32>(view.viewport.xy);
    if (gid.x >= size.x || gid.y >= size.y) {
        return;
    }
    let p = vec2<i32>(gid.xy);
    let depth = textureLoad(gb_depth, p, 0).r;
    if (depth <= 0.0) {
#ifdef CLUSTER_CHECK
        textureStore(hdr_out, p, vec4<f32>(0.0, 0.0, 0.0, 1.0));
#else
        textureStore(hdr_out, p, vec4<f32>(sky(vec2<f32>(p)), 0.0));  // alpha = coverage (0: background)
#endif
        return;
    }
    textureStore(hdr_out, p, vec4<f32>(clamp_hdr(shade_pixel(p, depth)), 1.0));
}
