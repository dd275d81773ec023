// The G-buffer as the geometry passes write it (the contract is bindings.GBuffer): one struct and one
// encoder, shared by the triangle pass (gbuffer.wgsl) and the point/line pass (points_lines.wgsl).
// IDS_TARGET: the frame asks for instance/semantic ids, draw + 1 goes to an r32uint target (raster);
// IDS_VIS: the ids go to the visibility buffer instead (rg32uint: draw + 1, NO_TRIANGLE).
const NO_TRIANGLE: u32 = 0xffffffffu;

#ifdef IDS_VIS
#define IDS_TARGET 1
#endif

struct GBufferOut {
    @location(0) albedo: vec4<f32>,    // rgb base colour (sRGB-encoded target), a occlusion
    @location(1) normal: vec4<f32>,    // oct.xy, or xyz
    @location(2) material: vec4<f32>,  // roughness, metallic, unlit, coverage (1)
#ifdef EMISSIVE_TARGET
    @location(3) emissive: vec4<f32>,  // linear HDR emission (strength > 1 survives: float target)
#endif
    // the later targets' locations follow the GBuffer's formats (GB_EXT_LOCATION: bindings._with_ext;
    // GB_IDS_LOCATION: after every G-buffer target, set by the pass)
#ifdef MATERIAL_EXT
    @location(GB_EXT_LOCATION) ext: vec4<u32>,  // KHR_materials_* per-pixel values (geometry_material_ext.wgsl)
#endif
#ifdef IDS_TARGET
#ifdef IDS_VIS
    @location(GB_IDS_LOCATION) ids: vec2<u32>,
#else
    @location(GB_IDS_LOCATION) ids: u32,
#endif
#endif
};

fn gbuffer_out(ms: MaterialSample, draw: u32) -> GBufferOut {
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
    out.emissive = vec4<f32>(clamp_f16(ms.emissive), 1.0);  // a half or 11-bit float target, whatever the HDR
#endif
#ifdef MATERIAL_EXT
    out.ext = pack_ext(ms.ext, material_ext[ms.ext.row].info.x);
#endif
#ifdef IDS_TARGET
#ifdef IDS_VIS
    out.ids = vec2<u32>(draw + 1u, NO_TRIANGLE);
#else
    out.ids = draw + 1u;
#endif
#endif
    return out;
}
