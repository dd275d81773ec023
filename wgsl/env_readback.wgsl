// read_cube: copy one mip of a cube into a storage buffer by *sampling* it (nearest, at texel-centre
// directions). Used by tests and tools: the GL backend cannot copy cube textures to buffers, and
// going through the cube sampler also checks that the faces were written where hardware reads them.
#include "common_ibl.wgsl"

struct ReadParams {
    mip: u32,
    size: u32,
    _pad: vec2<u32>,
};

// Bindings: declared in benzin/render/environment/readback.py.
#include "gen_layout_env_readback.wgsl"

@compute @workgroup_size(8, 8, 1)
fn read_cube(@builtin(global_invocation_id) id: vec3<u32>) {
    let n = params.size;
    if (id.x >= n || id.y >= n || id.z >= 6u) {
        return;
    }
    let d = ibl_cube_dir(id.z, (vec2<f32>(id.xy) + 0.5) / f32(n));
    out[(id.z * n + id.y) * n + id.x] = textureSampleLevel(cube, cube_sampler, d, f32(params.mip));
}
