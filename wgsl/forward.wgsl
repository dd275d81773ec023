// Forward shading of BLEND materials (and, with TRANSMISSION, of transmissive ones: passes/transmission.py)
// after deferred lighting: same geometry, same material evaluation, same BRDF, the lights of the fragment's
// clusters at its own depth (clustered forward), blended "over" the HDR target with depth test against the
// opaque depth and no depth writes. With OPAQUE (passes/forward.py: the geometry mode "forward") it shades the
// opaque batches instead, depth written, alpha 1 (coverage, as the deferred lighting writes).
#include "gen_layout_forward.wgsl"
#include "geometry_vertex.wgsl"
#include "geometry_material.wgsl"
#include "lighting_shade.wgsl"
#ifdef TRANSMISSION
#include "transmission_sample.wgsl"
#endif
#ifdef DISPLAY_OUT
#include "common_output.wgsl"
#endif

#ifdef OPAQUE
// An opaque fragment's output: HDR radiance with alpha 1 (coverage, as the deferred lighting writes), or with
// DISPLAY_OUT (passes/forward.py ForwardDisplay: nothing reads the HDR image after this pass) the display value
// the tonemap pass would write from it (common_output.wgsl: its operator, its encode).
fn opaque_out(c: vec3<f32>) -> vec4<f32> {
#ifdef DISPLAY_OUT
    return vec4<f32>(encode_output(tonemap(clamp_hdr(c), TONEMAP_OP)), 1.0);
#else
    return vec4<f32>(clamp_hdr(c), 1.0);
#endif
}
#endif

@fragment
fn fs_main(in: VsOut, @builtin(front_facing) front: bool) -> @location(0) vec4<f32> {
    let ms = evaluate_material(in, front);
    if (ms.unlit > 0.5) {
#ifdef OPAQUE
        return opaque_out(ms.base.rgb * frame.exposure + ms.emissive);
#else
        return vec4<f32>(clamp_hdr(ms.base.rgb * frame.exposure + ms.emissive), ms.base.a);
#endif
    }
    var s: Surface;
    s.base_color = ms.base.rgb;
    s.metallic = ms.metallic;
    s.roughness = ms.roughness;
    s.occlusion = ms.occlusion;
    s.normal = ms.normal;
    s.emissive = ms.emissive;
    let v = view_dir_at_point(in.pos_rel);
#ifdef SHADE_EXT
    s.ext = surface_ext(ms.ext);
#ifdef TRANSMISSION
    // thickness is in the mesh's space: scaled to world units by the draw's mean axis scale (the viewer's)
    s.ext.thickness = s.ext.thickness * draw_mean_scale(draws[in.draw]);
    s.ext.transmitted = refracted_radiance(s, v, in.pos_rel);
#endif
#endif
#ifdef SHADOWS
    shadow_begin((view.view_from_rel * vec4<f32>(in.pos_rel, 1.0)).xyz, s.normal, in.position.xy);
#endif
    var c = shade_base(s, v);
#ifdef LIGHTS
    let vp = (view.view_from_rel * vec4<f32>(in.pos_rel, 1.0)).xyz;
    let pixel = vec2<u32>(in.position.xy);
#ifdef CLUSTER_CHECK
    return vec4<f32>(clamp_hdr(cluster_check(s, in.pos_rel, vp, v, pixel)), 1.0);  // blended additively
#else
    c = c + shade_lights(s, in.pos_rel, vp, v, pixel);
#endif
#endif
#ifdef OPAQUE
    return opaque_out(c);
#else
    return vec4<f32>(clamp_hdr(c), clamp(ms.base.a, 0.0, 1.0));
#endif
}
