// Geometry pass -> G-buffer (layout documented in benzin/render/passes/gbuffer.py).
// Pass-level defines: NORMAL_OCT (octahedral normal target; NORMAL_UNORM: stored *0.5+0.5 in rg8unorm),
// EMISSIVE_TARGET (the scene has emission). Material defines: see geometry_material.wgsl.
#include "gen_layout_geometry.wgsl"
#include "geometry_vertex.wgsl"
#include "geometry_material.wgsl"

struct GBufferOut {
    @location(0) albedo: vec4<f32>,    // rgb base colour (sRGB-encoded target), a occlusion
    @location(1) normal: vec4<f32>,    // oct.xy, or xyz
    @location(2) material: vec4<f32>,  // roughness, metallic, unlit, coverage (1)
#ifdef EMISSIVE_TARGET
    @location(3) emissive: vec4<f32>,  // linear HDR emission (strength > 1 survives: float target)
#endif
#ifdef MATERIAL_EXT
#ifdef EMISSIVE_TARGET
    @location(4) ext: vec4<u32>,       // KHR_materials_* per-pixel values (geometry_material_ext.wgsl)
#else
    @location(3) ext: vec4<u32>,
#endif
#endif
};

@fragment
fn fs_main(in: VsOut, @builtin(front_facing) front: bool) -> GBufferOut {
    let ms = evaluate_material(in, front);
    var out: GBufferOut;
    out.albedo = vec4<f32>(clamp(ms.base.rgb, vec3<f32>(0.0), vec3<f32>(1.0)), ms.occlusion);
    let n = ms.normal;
#ifdef NORMAL_OCT
    var e = oct_encode(n);
#ifdef NORMAL_UNORM
    e = e * 0.5 + vec2<f32>(0.5);
#endif
    out.normal = vec4<f32>(e, 0.0, 0.0);
#else
    out.normal = vec4<f32>(n, 0.0);
#endif
    out.material = vec4<f32>(ms.roughness, ms.metallic, ms.unlit, 1.0);
#ifdef EMISSIVE_TARGET
    out.emissive = vec4<f32>(ms.emissive, 1.0);
#endif
#ifdef MATERIAL_EXT
    out.ext = pack_ext(ms.ext, material_ext[ms.ext.row].info.x);
#endif
    return out;
}
