// downsample: cube mip N from mip N-1, per face, recorded with the rest of the build: each texel is the
// solid-angle-weighted mean of its 2x2 source texels, so every level holds the same energy (int L dw);
// a plain box average over-weights the small texels near face corners (+14 % energy at 8x8 faces of
// a 256 cube for a compact source, tests/render/test_ibl_energy.py).
// The source is a single-mip scratch cube holding level N-1, not a view of the cube itself: wgpu's
// GL backend binds sampled mip ranges with GL_TEXTURE_BASE/MAX_LEVEL on the whole texture, which
// makes later image stores to other levels of it silently fail (and it cannot bind a 2d view of one
// face). Level N goes to the cube's mip N and to the next scratch cube. Each source texel is read at
// its own centre, where the bilinear weights are exactly (1, 0, 0, 0): no face edge is crossed.
#include "common_ibl.wgsl"

// Bindings: declared in benzin/render/environment/maps.py.
#include "gen_layout_env_downsample.wgsl"

// Solid angle of the cube-face texel at integer `texel` on a face of `size` texels: the area integral
// of dA / (1 + s^2 + t^2)^(3/2) over [s0, s1] x [t0, t1] in [-1, 1]^2 is F(s1, t1) - F(s0, t1) - F(s1, t0)
// + F(s0, t0) with F(s, t) = atan(s t / sqrt(s^2 + t^2 + 1)).
fn corner_term(s: f32, t: f32) -> f32 {
    return atan2(s * t, sqrt(s * s + t * t + 1.0));
}

fn cube_texel_solid_angle(texel: vec2<f32>, size: f32) -> f32 {
    let a = texel / size * 2.0 - 1.0;
    let b = (texel + 1.0) / size * 2.0 - 1.0;
    return corner_term(b.x, b.y) - corner_term(a.x, b.y) - corner_term(b.x, a.y) + corner_term(a.x, a.y);
}

@compute @workgroup_size(8, 8, 1)
fn downsample(@builtin(global_invocation_id) id: vec3<u32>) {
    let size = textureDimensions(dst);
    if (id.x >= size.x || id.y >= size.y || id.z >= 6u) {
        return;
    }
    let src_size = 2.0 * f32(size.x);
    var acc = vec4<f32>(0.0);
    var wsum = 0.0;
    for (var k = 0u; k < 4u; k++) {
        let texel = vec2<f32>(2u * id.xy + vec2<u32>(k & 1u, k >> 1u));
        let w = cube_texel_solid_angle(texel, src_size);
        acc += w * textureSampleLevel(src, src_sampler, ibl_cube_dir(id.z, (texel + 0.5) / src_size), 0.0);
        wsum += w;
    }
    let c = acc / wsum;
    textureStore(dst, vec2<i32>(id.xy), i32(id.z), c);
    textureStore(dst_copy, vec2<i32>(id.xy), i32(id.z), c);
}
