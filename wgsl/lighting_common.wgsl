// Deferred lighting shared by the fragment and the compute variants: G-buffer decode, position
// reconstruction from depth, the glTF BRDF over the sun and the punctual lights, ambient / IBL, emission.
//
// Defines: LIGHTS (a light buffer exists), ENV (environment cubemap + SH), EMISSIVE_TARGET,
// NORMAL_OCT / NORMAL_UNORM (G-buffer normal encoding). The including file includes its generated
// layout first (frame, view, the G-buffer, lights and environment: benzin/render/bindings.py).
#include "common_brdf.wgsl"
#include "common_normal.wgsl"

// View-space position from a depth-buffer value (reversed-Z) at pixel centre `pixel`, through
// view_from_clip (no translation in it); rel_of_view turns it camera-relative for the shading.
fn view_position(pixel: vec2<f32>, depth: f32) -> vec3<f32> {
    let uv = (pixel + vec2<f32>(0.5)) * view.viewport.zw;
    let ndc = vec4<f32>(uv.x * 2.0 - 1.0, 1.0 - uv.y * 2.0, depth, 1.0);
    let v = view.view_from_clip * ndc;
    return v.xyz / v.w;
}

fn read_surface(p: vec2<i32>) -> Surface {
    let a = textureLoad(gb_albedo, p, 0);
    let nn = textureLoad(gb_normal, p, 0);
    let mat = textureLoad(gb_material, p, 0);
    var s: Surface;
    s.base_color = a.rgb;
    s.occlusion = a.a;
    s.roughness = mat.r;
    s.metallic = mat.g;
#ifdef NORMAL_OCT
#ifdef NORMAL_UNORM
    s.normal = oct_decode(nn.xy * 2.0 - vec2<f32>(1.0));
#else
    s.normal = oct_decode(nn.xy);
#endif
#else
    s.normal = safe_normalize(nn.xyz, vec3<f32>(0.0, 1.0, 0.0));
#endif
#ifdef EMISSIVE_TARGET
    s.emissive = textureLoad(gb_emissive, p, 0).rgb;
#else
    s.emissive = vec3<f32>(0.0);
#endif
#ifdef SHADE_EXT
    let w = textureLoad(gb_ext, p, 0);
    s.ext = surface_ext(unpack_ext(w, material_ext[w.x & 65535u].info.x));
#endif
    return s;
}

#include "lighting_shade.wgsl"
