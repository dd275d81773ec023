// Visibility-buffer resolve: for each pixel, the triangle the raster pass found is re-fetched (vertex
// pulling), intersected with the pixel's camera ray for perspective-correct barycentrics, and with the
// rays of the right and lower neighbours for the screen-space derivatives (what dpdx/dpdy give a
// fragment shader), then the material is evaluated exactly as in the G-buffer fragment shader (one
// UBER kernel for every material of the scene) and written to the same G-buffer names. Rays and
// vertices are camera-relative (common_camera_relative.wgsl), so barycentrics, UVs and derivatives
// stay exact 1e7 m from the origin.
#define VISIBILITY 1
#define UBER 1
#ifdef VIS_BUFFER
#include "gen_layout_vis_resolve_cells.wgsl"
#else
#include "gen_layout_vis_resolve.wgsl"
#endif
#include "geometry_vertex.wgsl"
#include "geometry_material.wgsl"
#ifdef VIS_BUFFER
#include "vis_cells.wgsl"
#endif

// Barycentrics (b0, b1, b2) of the ray's hit on the triangle's plane (Moller-Trumbore, unclamped, so a
// pixel centre just outside the triangle extrapolates smoothly like hardware attribute interpolation).
// Everything is camera-relative (the ray starts at the eye, 0, for a perspective view), so the
// vertices are as precise as their distance to the eye allows, wherever the scene is; the
// determinant is only refused when its inverse is not a finite float (no absolute threshold).
fn barycentrics(r: PixelRay, p0: vec3<f32>, p1: vec3<f32>, p2: vec3<f32>) -> vec3<f32> {
    let e1 = p1 - p0;
    let e2 = p2 - p0;
    let pv = cross(r.dir, e2);
    let det = dot(e1, pv);
    let inv_det = 1.0 / det;
    let inv = select(0.0, inv_det, abs(inv_det) <= 3.4e38);
    let tv = r.origin - p0;
    let b1 = dot(tv, pv) * inv;
    let b2 = dot(r.dir, cross(tv, e1)) * inv;
    return vec3<f32>(1.0 - b1 - b2, b1, b2);
}

fn mix3(b: vec3<f32>, a0: vec3<f32>, a1: vec3<f32>, a2: vec3<f32>) -> vec3<f32> {
    return a0 * b.x + a1 * b.y + a2 * b.z;
}

fn mix2(b: vec3<f32>, a0: vec2<f32>, a1: vec2<f32>, a2: vec2<f32>) -> vec2<f32> {
    return a0 * b.x + a1 * b.y + a2 * b.z;
}

@compute @workgroup_size(8, 8, 1)
fn main(@builtin(global_invocation_id) gid: vec3<u32>) {
    let size = vec2<u32>(view.viewport.xy);
    if (gid.x >= size.x || gid.y >= size.y) {
        return;
    }
    let p = vec2<i32>(gid.xy);
#ifdef VIS_BUFFER
    let ids = cell_ids(p);  // the compute rasterizer's cell (and its depth, written there)
#else
    let ids = textureLoad(vis, p, 0).xy;
#endif
    if (ids.x == 0u) {
        textureStore(out_albedo, p, vec4<f32>(0.0));
        textureStore(out_normal, p, vec4<f32>(0.0));
        textureStore(out_material, p, vec4<f32>(0.0));
#ifdef EMISSIVE_TARGET
        textureStore(out_emissive, p, vec4<f32>(0.0));
#endif
        return;
    }
    let draw = ids.x - 1u;
    let d = draws[draw];
    let t = ids.y * 3u;
    let v0 = vertices[indices[t] + d.base_vertex];
    let v1 = vertices[indices[t + 1u] + d.base_vertex];
    let v2 = vertices[indices[t + 2u] + d.base_vertex];
    // Camera-relative vertices, exactly as the raster pass (vis.wgsl) placed them.
    let w0 = draw_point_rel(d, vec3<f32>(v0.px, v0.py, v0.pz));
    let w1 = draw_point_rel(d, vec3<f32>(v1.px, v1.py, v1.pz));
    let w2 = draw_point_rel(d, vec3<f32>(v2.px, v2.py, v2.pz));

    let centre = vec2<f32>(gid.xy) + vec2<f32>(0.5);
    let r = pixel_ray_rel(centre);
    let b = barycentrics(r, w0, w1, w2);
    let bx = barycentrics(pixel_ray_rel(centre + vec2<f32>(1.0, 0.0)), w0, w1, w2);
    let by = barycentrics(pixel_ray_rel(centre + vec2<f32>(0.0, 1.0)), w0, w1, w2);

    var in: VsOut;
    in.position = vec4<f32>(centre, 0.0, 1.0);
    in.pos_rel = mix3(b, w0, w1, w2);
    let n0 = vec3<f32>(v0.nx, v0.ny, v0.nz);
    let n1 = vec3<f32>(v1.nx, v1.ny, v1.nz);
    let n2 = vec3<f32>(v2.nx, v2.ny, v2.nz);
    in.normal = d.normal_from_model * mix3(b, n0, n1, n2);
    // The unit vertex normal's screen-space differences (what dpdx/dpdy give the raster path) for the
    // geometric specular anti-aliasing (common_specular_aa.wgsl).
    let n_vertex = safe_normalize(in.normal, vec3<f32>(0.0));
    let dn_dx = safe_normalize(d.normal_from_model * mix3(bx, n0, n1, n2), vec3<f32>(0.0)) - n_vertex;
    let dn_dy = safe_normalize(d.normal_from_model * mix3(by, n0, n1, n2), vec3<f32>(0.0)) - n_vertex;
    let t0 = vec2<f32>(v0.u0, v0.v0);
    let t1 = vec2<f32>(v1.u0, v1.v0);
    let t2 = vec2<f32>(v2.u0, v2.v0);
    in.uv0 = mix2(b, t0, t1, t2);
    in.draw = draw;
#ifdef TANGENTS
    let tan = mix3(b, vec3<f32>(v0.tx, v0.ty, v0.tz), vec3<f32>(v1.tx, v1.ty, v1.tz), vec3<f32>(v2.tx, v2.ty, v2.tz));
    in.tangent = vec4<f32>(draw_vector(d, tan), v0.tw);
#endif
#ifdef UV1
    let s0 = vec2<f32>(v0.u1, v0.v1);
    let s1 = vec2<f32>(v1.u1, v1.v1);
    let s2 = vec2<f32>(v2.u1, v2.v1);
    in.uv1 = mix2(b, s0, s1, s2);
#endif
#ifdef VERTEX_COLOR
    let c0 = vec4<f32>(unpack2x16float(v0.color_rg), unpack2x16float(v0.color_ba));
    let c1 = vec4<f32>(unpack2x16float(v1.color_rg), unpack2x16float(v1.color_ba));
    let c2 = vec4<f32>(unpack2x16float(v2.color_rg), unpack2x16float(v2.color_ba));
    in.color = c0 * b.x + c1 * b.y + c2 * b.z;
#endif
    let g0 = UvGrad(in.uv0, mix2(bx, t0, t1, t2) - in.uv0, mix2(by, t0, t1, t2) - in.uv0);
#ifdef UV1
    let g1 = UvGrad(in.uv1, mix2(bx, s0, s1, s2) - in.uv1, mix2(by, s0, s1, s2) - in.uv1);
#else
    let g1 = g0;
#endif
    let dp_dx = mix3(bx, w0, w1, w2) - in.pos_rel;
    let dp_dy = mix3(by, w0, w1, w2) - in.pos_rel;
    // Front faces wind counter-clockwise in model space; a mirroring transform flips the world winding.
    let mirrored = (d.flags & 1u) == 1u;
    let front = (dot(cross(w1 - w0, w2 - w0), r.dir) < 0.0) != mirrored;

    let ms = evaluate_material_grad(in, front, g0, g1, dp_dx, dp_dy, dn_dx, dn_dy);
    textureStore(out_albedo, p, vec4<f32>(clamp(ms.base.rgb, vec3<f32>(0.0), vec3<f32>(1.0)), ms.occlusion));
#ifdef NORMAL_OCT
    textureStore(out_normal, p, vec4<f32>(oct_encode(ms.normal), 0.0, 0.0));
#else
    textureStore(out_normal, p, vec4<f32>(ms.normal, 0.0));
#endif
    textureStore(out_material, p, vec4<f32>(ms.roughness, ms.metallic, ms.unlit, 1.0));
#ifdef EMISSIVE_TARGET
    textureStore(out_emissive, p, vec4<f32>(clamp_f16(ms.emissive), 1.0));  // a half / 11-bit float target
#endif
#ifdef MATERIAL_EXT
    textureStore(out_ext, p, pack_ext(ms.ext, material_ext[ms.ext.row].info.x));
#endif
}
