// Visibility-buffer geometry pass: the raster hardware only resolves visibility. Each pixel gets
// (draw + 1, triangle) in an rg32uint target plus depth; all shading inputs are rebuilt afterwards in
// compute (vis_resolve.wgsl), which runs on the whole chip. Non-indexed draws over the index buffer:
// vertex_index is the position in the index buffer, so vertex_index / 3 names the triangle.
// ALPHA_MASK: the material's alpha is evaluated here (the only per-pixel material work left in raster).
#define VISIBILITY 1
#include "gen_layout_geometry.wgsl"
#include "geometry_vertex.wgsl"
#include "geometry_transform.wgsl"
#include "geometry_material.wgsl"

struct VisOut {
    @builtin(position) position: vec4<f32>,
    @location(0) @interpolate(flat) ids: vec2<u32>,
#ifdef ALPHA_MASK
    @location(1) uv0: vec2<f32>,
    @location(2) uv1: vec2<f32>,
    @location(3) color: vec4<f32>,
#endif
};

@vertex
fn vs_vis(@builtin(vertex_index) vi: u32, @builtin(instance_index) ii: u32) -> VisOut {
    let d = draws[ii];
    let v = vertices[indices[vi] + d.base_vertex];
    var out: VisOut;
    out.position = clip_position(d, vec3<f32>(v.px, v.py, v.pz));
    out.ids = vec2<u32>(ii + 1u, vi / 3u);
#ifdef ALPHA_MASK
    out.uv0 = vec2<f32>(v.u0, v.v0);
    out.uv1 = vec2<f32>(v.u1, v.v1);
    out.color = vec4<f32>(unpack2x16float(v.color_rg), unpack2x16float(v.color_ba));
#endif
    return out;
}

@fragment
fn fs_vis(in: VisOut) -> @location(0) vec2<u32> {
#ifdef ALPHA_MASK
    let m = materials[draws[in.ids.x - 1u].material];
    let g0 = UvGrad(in.uv0, dpdx(in.uv0), dpdy(in.uv0));
    let g1 = UvGrad(in.uv1, dpdx(in.uv1), dpdy(in.uv1));
    var alpha = m.base_color.a * in.color.a;
    if (m.textures0.x != NO_TEXTURE) {
        alpha = alpha * sample_slot(m.textures0.x, slot_uv(m, 0u, g0, g1), slot_sampler(m, 0u)).a;
    }
    if (alpha < m.alpha_cutoff) {
        discard;
    }
#endif
    return in.ids;
}
