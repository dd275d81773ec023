// Shadow pass: casters drawn depth-only from a light's View into one tile of the shadow atlas
// (benzin/render/passes/shadow.py). The instance index walks the tile's culled caster list, which
// names each instance's draw record. No fragment stage, except for ALPHA_MASK materials, which cut
// out below their alpha cutoff exactly as the G-buffer does (base colour factor x texture x vertex colour).
#include "gen_layout_shadow.wgsl"
#include "geometry_vertex.wgsl"
#include "geometry_transform.wgsl"
#include "geometry_material.wgsl"

struct ShadowOut {
    @builtin(position) position: vec4<f32>,
#ifdef ALPHA_MASK
    @location(0) uv0: vec2<f32>,
    @location(1) uv1: vec2<f32>,
    @location(2) color: vec4<f32>,
    @location(3) @interpolate(flat) draw: u32,
#endif
};

@vertex
fn vs_shadow(@builtin(vertex_index) vi: u32, @builtin(instance_index) ii: u32) -> ShadowOut {
    let di = shadow_casters[ii];
    let d = draws[di];
    let v = vertices[vi];
    var out: ShadowOut;
    out.position = clip_position(d, vec3<f32>(v.px, v.py, v.pz));  // relative to the light's eye (its View)
#ifdef ALPHA_MASK
    out.uv0 = vec2<f32>(v.u0, v.v0);
    out.uv1 = vec2<f32>(v.u1, v.v1);
    out.color = vec4<f32>(unpack2x16float(v.color_rg), unpack2x16float(v.color_ba));
    out.draw = di;
#endif
    return out;
}

@fragment
fn fs_shadow(in: ShadowOut) {
#ifdef ALPHA_MASK
    let m = materials[draws[in.draw].material];
    let g0 = UvGrad(in.uv0, dpdx(in.uv0), dpdy(in.uv0));
    let g1 = UvGrad(in.uv1, dpdx(in.uv1), dpdy(in.uv1));
    var alpha = m.base_color.a;
#ifdef VERTEX_COLOR
    alpha = alpha * in.color.a;
#endif
    if (m.textures0.x != NO_TEXTURE) {
        alpha = alpha * sample_slot(m.textures0.x, slot_uv(m, 0u, g0, g1), slot_sampler(m, 0u)).a;
    }
    if (alpha < m.alpha_cutoff) {
        discard;
    }
#endif
}
