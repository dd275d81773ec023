// equirect_to_cube: resample the equirect radiance map into mip 0 of a cube (one invocation per
// face texel, z = face). Cube views cannot be storage bindings, so the cube is written through a
// 2d-array view of mip 0 (6 layers). The same texels also go to `dst_copy`, a single-mip scratch
// cube that the first downsample reads (see env_downsample.wgsl for why). SS x SS stratified samples per
// texel (a define) keep a small cube from aliasing a large equirect; the box average is what the texel's
// footprint integrates.
#include "common_ibl.wgsl"

#ifndef SS
#define SS 1
#endif

// Bindings: declared in benzin/render/environment/maps.py.
#include "gen_layout_env_equirect.wgsl"

@compute @workgroup_size(8, 8, 1)
fn equirect_to_cube(@builtin(global_invocation_id) id: vec3<u32>) {
    let size = textureDimensions(dst);
    if (id.x >= size.x || id.y >= size.y || id.z >= 6u) {
        return;
    }
    var acc = vec3<f32>(0.0);
    for (var sy = 0u; sy < u32(SS); sy++) {
        for (var sx = 0u; sx < u32(SS); sx++) {
            let sub = (vec2<f32>(f32(sx), f32(sy)) + 0.5) / f32(SS);
            let uv = (vec2<f32>(id.xy) + sub) / vec2<f32>(size);
            let d = normalize(ibl_cube_dir(id.z, uv));
            acc += textureSampleLevel(src, src_sampler, ibl_equirect_uv(d), 0.0).rgb;
        }
    }
    let c = clamp(acc / f32(SS * SS), vec3<f32>(0.0), vec3<f32>(IBL_F16_MAX));
    textureStore(dst, vec2<i32>(id.xy), i32(id.z), vec4<f32>(c, 1.0));
    textureStore(dst_copy, vec2<i32>(id.xy), i32(id.z), vec4<f32>(c, 1.0));
}
