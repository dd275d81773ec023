// downsample: cube mip N from mip N-1 by a 2x2 box, per face, recorded with the rest of the build.
// The source is a single-mip scratch cube holding level N-1, not a view of the cube itself: wgpu's
// GL backend binds sampled mip ranges with GL_TEXTURE_BASE/MAX_LEVEL on the whole texture, which
// makes later image stores to other levels of it silently fail (and it cannot bind a 2d view of one
// face). Level N goes to the cube's mip N and to the next scratch cube. The destination texel
// centre is the shared corner of its 4 source texels, so one bilinear sample there is exactly their
// average (weights 1/4) and never crosses a face edge.
#include "common_ibl.wgsl"

// Bindings: declared in benzin/render/environment/maps.py.
#include "gen_layout_env_downsample.wgsl"

@compute @workgroup_size(8, 8, 1)
fn downsample(@builtin(global_invocation_id) id: vec3<u32>) {
    let size = textureDimensions(dst);
    if (id.x >= size.x || id.y >= size.y || id.z >= 6u) {
        return;
    }
    let d = ibl_cube_dir(id.z, (vec2<f32>(id.xy) + 0.5) / vec2<f32>(size));
    let c = textureSampleLevel(src, src_sampler, d, 0.0);
    textureStore(dst, vec2<i32>(id.xy), i32(id.z), c);
    textureStore(dst_copy, vec2<i32>(id.xy), i32(id.z), c);
}
