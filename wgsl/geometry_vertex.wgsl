// The geometry shared by the G-buffer and the forward (transparent) passes: bindings, vertex input.
// Vertex pulling (as in the thesis): no vertex buffers; the vertex shader reads the geometry pool by
// vertex index and the per-draw record by instance index. VERTEX_FETCH (render/vertex_fetch.py) takes the
// same records as vertex attributes instead. Positions leave it camera-relative.
#include "gen_structs.wgsl"
#include "common_brdf.wgsl"
#include "common_normal.wgsl"
#include "common_camera_relative.wgsl"

#include "gen_textures.wgsl"

struct VsOut {
    @builtin(position) position: vec4<f32>,
    @location(0) pos_rel: vec3<f32>,  // camera-relative world position (common_camera_relative.wgsl)
    @location(1) normal: vec3<f32>,
    @location(2) uv0: vec2<f32>,
    @location(3) @interpolate(flat) draw: u32,
#ifdef TANGENTS
    @location(4) tangent: vec4<f32>,
#endif
#ifdef UV1
    @location(5) uv1: vec2<f32>,
#endif
#ifdef VERTEX_COLOR
    @location(6) color: vec4<f32>,
#endif
};

// One pool vertex of draw record ``ii`` -> the vertex stage's outputs (clip position included).
fn shade_vertex(v: Vertex, ii: u32) -> VsOut {
    return shade_vertex_of(v, draws[ii], ii);
}

// The same with the draw record ``d`` already read (VERTEX_FETCH: from the per-instance vertex buffer).
fn shade_vertex_of(v: Vertex, d: Draw, ii: u32) -> VsOut {
    let rel = draw_point_rel(d, vec3<f32>(v.px, v.py, v.pz));
    var out: VsOut;
    out.position = view.clip_from_rel * vec4<f32>(rel, 1.0);
    out.pos_rel = rel;
    out.normal = d.normal_from_model * vec3<f32>(v.nx, v.ny, v.nz);
    out.uv0 = vec2<f32>(v.u0, v.v0);
    out.draw = ii;
#ifdef TANGENTS
    // Tangents transform with the model matrix (they lie in the surface), bitangent sign in w.
    out.tangent = vec4<f32>(draw_vector(d, vec3<f32>(v.tx, v.ty, v.tz)), v.tw);
#endif
#ifdef UV1
    out.uv1 = vec2<f32>(v.u1, v.v1);
#endif
#ifdef VERTEX_COLOR
    out.color = vec4<f32>(unpack2x16float(v.color_rg), unpack2x16float(v.color_ba));
#endif
    return out;
}

#ifdef VERTEX_FETCH
// Vertex and draw record as vertex attributes (render/vertex_fetch.py: the pool and the draw records bound as
// per-vertex and per-instance buffers), the same bytes the pulling variant below reads.
#include "gen_vertex_fetch.wgsl"

@vertex
fn vs_main(in: VertexIn, @builtin(instance_index) ii: u32) -> VsOut {
    return shade_vertex_of(fetched_vertex(in), fetched_draw(in), ii);
}
#else
@vertex
fn vs_main(@builtin(vertex_index) vi: u32, @builtin(instance_index) ii: u32) -> VsOut {
    return shade_vertex(vertices[vi], ii);
}
#endif
