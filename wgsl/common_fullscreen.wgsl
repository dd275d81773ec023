// The single fullscreen triangle generated from the vertex index (no vertex buffer), as in the thesis.
// Vertex i -> clip (-1,-1), (3,-1), (-1,3); uv (0,1), (2,1), (0,-1) with uv.y pointing down.
// z = 0 is the far plane under reversed-Z; @invariant keeps it bit-identical for the sky's "equal"
// depth test.
struct FullscreenOut {
    @invariant @builtin(position) position: vec4<f32>,
    @location(0) uv: vec2<f32>,
};

@vertex
fn vs_main(@builtin(vertex_index) i: u32) -> FullscreenOut {
    let xy = vec2<f32>(f32((i << 1u) & 2u), f32(i & 2u));
    var out: FullscreenOut;
    out.position = vec4<f32>(xy * 2.0 - 1.0, 0.0, 1.0);
    out.uv = vec2<f32>(xy.x, 1.0 - xy.y);
    return out;
}
