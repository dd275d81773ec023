// Shadow pass: casters drawn depth-only from a light's View into one tile of the shadow atlas
// (benzin/render/passes/shadow.py). The instance index walks the tile's culled caster list, which
// names each instance's draw record (VERTEX_FETCH: the records themselves arrive per instance). No fragment stage, except for ALPHA_MASK materials, which cut
// out below their alpha cutoff exactly as the G-buffer does (base colour factor x texture x vertex colour),
// and BLEND materials (ALPHA_MASK and ALPHA_HASH), which cast a share alpha of the texels of every
// 4 x 4 block (an ordered dither): the shadow filter's taps average it into a shadow of opacity alpha.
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

// Caster ``ii`` of the tile's list: pool vertex ``v`` of its draw record ``d``.
fn shadow_vertex(v: Vertex, d: Draw, ii: u32) -> ShadowOut {
    var out: ShadowOut;
    out.position = clip_position(d, vec3<f32>(v.px, v.py, v.pz));  // relative to the light's eye (its View)
#ifdef ALPHA_MASK
    out.uv0 = vec2<f32>(v.u0, v.v0);
    out.uv1 = vec2<f32>(v.u1, v.v1);
    out.color = vec4<f32>(unpack2x16float(v.color_rg), unpack2x16float(v.color_ba));
    out.draw = shadow_casters[ii];
#endif
    return out;
}

#ifdef VERTEX_FETCH
// The pool vertex and the caster's own draw record as vertex attributes (render/vertex_fetch.py): the record
// from ShadowSystem.caster_records, the casters' records in caster-list order, one per instance.
@vertex
fn vs_shadow(in: VertexIn, @builtin(instance_index) ii: u32) -> ShadowOut {
    return shadow_vertex(fetched_vertex(in), fetched_draw(in), ii);
}
#else
@vertex
fn vs_shadow(@builtin(vertex_index) vi: u32, @builtin(instance_index) ii: u32) -> ShadowOut {
    return shadow_vertex(vertices[vi], draws[shadow_casters[ii]], ii);
}
#endif

#ifdef ALPHA_HASH
// The 4 x 4 Bayer threshold of an atlas texel, (0.5 ... 15.5) / 16: every 4 x 4 block holds each once, so
// a block casts round(16 alpha) of its texels. Atlas texels are fixed to the light (cascades are texel-
// snapped), so the pattern does not crawl as the camera moves. M(i, j) = bit-reverse(interleave(i ^ j, i)).
fn bayer4(p: vec2<u32>) -> f32 {
    let i = p.x & 3u;
    let a = i ^ (p.y & 3u);
    let v = ((a & 1u) << 3u) | ((i & 1u) << 2u) | (a & 2u) | ((i & 2u) >> 1u);
    return (f32(v) + 0.5) / 16.0;
}
#endif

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
#ifdef ALPHA_HASH
    if (alpha <= bayer4(vec2<u32>(in.position.xy))) {
        discard;
    }
#else
    if (alpha < m.alpha_cutoff) {
        discard;
    }
#endif
#endif
}
