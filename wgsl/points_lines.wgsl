// Points and lines (glTF POINTS / LINES, trimesh PointCloud / Path3D, points_from_arrays...) drawn into
// the G-buffer as screen-space quads, so they are lit, shown in every output and carry ids like
// triangles. WebGPU rasterises points and lines one pixel wide only; here each point (each segment)
// is 6 vertices of a quad, its size the draw record's ``size`` in output pixels. Non-indexed draws:
// vertex_index / 6 names the point (the segment) in the index buffer, vertex_index % 6 the corner.
// Without normals the primitive is unlit (the UNLIT feature is added to its permutation).
#include "gen_layout_geometry.wgsl"
#include "geometry_vertex.wgsl"
#include "geometry_material.wgsl"
#include "gbuffer_write.wgsl"

// Corner k of the quad's two triangles: x = 0 at the first end (point: the left), 1 at the other,
// y = side (-1, +1).
fn quad_corner(k: u32) -> vec2<f32> {
    var c = array<vec2<f32>, 6>(vec2<f32>(0.0, -1.0), vec2<f32>(1.0, -1.0), vec2<f32>(1.0, 1.0),
                                vec2<f32>(0.0, -1.0), vec2<f32>(1.0, 1.0), vec2<f32>(0.0, 1.0));
    return c[k];
}

// Half the primitive's size in pixels of the targets drawn into (render_scale scales output pixels).
fn half_size_px(d: Draw) -> f32 {
    return 0.5 * d.size * view.viewport.x * frame.output_viewport.z;
}

// A clip-space point moved by ``px`` pixels on screen (the same at any depth).
fn offset_px(c: vec4<f32>, px: vec2<f32>) -> vec4<f32> {
    return vec4<f32>(c.xy + px * 2.0 * view.viewport.zw * c.w, c.zw);
}

@vertex
fn vs_points(@builtin(vertex_index) vi: u32, @builtin(instance_index) ii: u32) -> VsOut {
    let d = draws[ii];
    var out = shade_vertex(vertices[indices[vi / 6u] + d.base_vertex], ii);
    let c = quad_corner(vi % 6u);
    out.position = offset_px(out.position, vec2<f32>(c.x * 2.0 - 1.0, c.y) * half_size_px(d));
    return out;
}

fn clip_of(v: Vertex, d: Draw) -> vec4<f32> {
    return view.clip_from_rel * vec4<f32>(draw_point_rel(d, vec3<f32>(v.px, v.py, v.pz)), 1.0);  // camera-relative
}

// Reversed-Z keeps z <= w (depth <= 1): move ``outside`` along the segment onto the near plane.
fn to_near_plane(outside: vec4<f32>, inside: vec4<f32>) -> vec4<f32> {
    let fo = outside.w - outside.z;
    let fi = inside.w - inside.z;
    return mix(outside, inside, fo / (fo - fi));
}

@vertex
fn vs_lines(@builtin(vertex_index) vi: u32, @builtin(instance_index) ii: u32) -> VsOut {
    let d = draws[ii];
    let seg = vi / 6u;
    let c = quad_corner(vi % 6u);
    let v0 = vertices[indices[2u * seg] + d.base_vertex];
    let v1 = vertices[indices[2u * seg + 1u] + d.base_vertex];
    var out = shade_vertex(v0, ii);
    if (c.x > 0.5) {
        out = shade_vertex(v1, ii);
    }
    var a = clip_of(v0, d);
    var b = clip_of(v1, d);
    let a_in = a.z <= a.w;
    let b_in = b.z <= b.w;
    if (!a_in && !b_in) {
        out.position = vec4<f32>(0.0, 0.0, -1.0, 1.0);  // wholly behind the eye: clipped away
        return out;
    }
    if (!a_in) {
        a = to_near_plane(a, b);
    }
    if (!b_in) {
        b = to_near_plane(b, a);
    }
    // The segment's direction in pixels, the quad's sides +-half width across it.
    let sa = a.xy / a.w * view.viewport.xy;
    let sb = b.xy / b.w * view.viewport.xy;
    let len = length(sb - sa);
    let dir = select(vec2<f32>(1.0, 0.0), (sb - sa) / len, len > 1e-6);
    let across = vec2<f32>(-dir.y, dir.x);
    out.position = offset_px(select(a, b, c.x > 0.5), across * c.y * half_size_px(d));
    return out;
}

@fragment
fn fs_main(in: VsOut) -> GBufferOut {
    return gbuffer_out(evaluate_material(in, true), in.draw);
}
