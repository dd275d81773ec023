// prefilter: one mip of the specular cube = GGX-prefiltered radiance for one perceptual roughness,
// with the split-sum N = V = R assumption (Karis 2013, "Real Shading in Unreal Engine 4").
// Filtered importance sampling (Krivanek & Colbert 2008; GPU Gems 3 ch. 20): each GGX sample reads the
// box-filtered source mip whose texel solid angle matches the sample's share of the lobe. The samples
// (direction in the tangent frame of n = +z, source level) are the same for every texel of a mip and
// come from a table made in float64 on the CPU (benzin/render/environment/prefilter.py).
#include "common_ibl.wgsl"

struct PrefilterParams {
    count: u32,       // rows of `samples` (this mip's window); 0: roughness 0, the mirror's delta lobe, a copy
    inv_weight: f32,  // 1 / the sum of the rows' weights
    base_lod: f32,    // the source level of this mip's own texel size (what roughness 0 copies)
    _pad: f32,
};

// Bindings: declared in benzin/render/environment/maps.py.
#include "gen_layout_env_prefilter.wgsl"

@compute @workgroup_size(8, 8, 1)
fn prefilter(@builtin(global_invocation_id) id: vec3<u32>) {
    let size = textureDimensions(dst);
    if (id.x >= size.x || id.y >= size.y || id.z >= 6u) {
        return;
    }
    let n = normalize(ibl_cube_dir(id.z, (vec2<f32>(id.xy) + 0.5) / vec2<f32>(size)));
    var c: vec3<f32>;
    if (params.count == 0u) {
        c = textureSampleLevel(src, src_sampler, n, params.base_lod).rgb;
    } else {
        let up = select(vec3<f32>(1.0, 0.0, 0.0), vec3<f32>(0.0, 0.0, 1.0), abs(n.z) < 0.999);
        let tx = normalize(cross(up, n));
        let ty = cross(n, tx);
        var acc = vec3<f32>(0.0);
        for (var i = 0u; i < params.count; i++) {
            let s = samples[i];  // (w l, level): the same for every lane
            let l = tx * s.x + ty * s.y + n * s.z;  // the direction times the sample's weight
            acc += textureSampleLevel(src, src_sampler, l, s.w).rgb * length(s.xyz);
        }
        c = acc * params.inv_weight;
    }
    textureStore(dst, vec2<i32>(id.xy), i32(id.z), vec4<f32>(clamp(c, vec3<f32>(0.0), vec3<f32>(IBL_F16_MAX)), 1.0));
}
