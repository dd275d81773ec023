// prefilter: one mip of the specular cube = GGX-prefiltered radiance for one perceptual roughness,
// with the split-sum N = V = R assumption (Karis 2013, "Real Shading in Unreal Engine 4").
// Filtered importance sampling (Colbert & Krivanek, GPU Gems 3 ch. 20): each GGX sample reads the
// box-filtered source mip whose texel solid angle matches the sample's share of the lobe, so a few
// dozen samples give a smooth result instead of fireflies.
#include "common_ibl.wgsl"

#ifndef SAMPLES
#define SAMPLES 64
#endif

struct PrefilterParams {
    roughness: f32,   // perceptual roughness of this mip (alpha = roughness^2)
    src_size: f32,    // mip-0 face size of the source cube
    src_mips: f32,    // mip count of the source cube
    _pad: f32,
};

// Bindings: declared in benzin/render/environment/maps.py.
#include "gen_layout_env_prefilter.wgsl"

// Van der Corput radical inverse in base 2 -> Hammersley point i of n.
fn hammersley(i: u32, n: u32) -> vec2<f32> {
    return vec2<f32>(f32(i) / f32(n), f32(reverseBits(i)) * 2.3283064365386963e-10);
}

@compute @workgroup_size(8, 8, 1)
fn prefilter(@builtin(global_invocation_id) id: vec3<u32>) {
    let size = textureDimensions(dst);
    if (id.x >= size.x || id.y >= size.y || id.z >= 6u) {
        return;
    }
    let n = normalize(ibl_cube_dir(id.z, (vec2<f32>(id.xy) + 0.5) / vec2<f32>(size)));
    // Never read finer than this mip's own texel footprint: finer source texels would alias.
    let base_lod = max(log2(params.src_size / f32(size.x)), 0.0);
    let max_lod = params.src_mips - 1.0;
    if (params.roughness <= 0.0) {  // alpha = 0 is a mirror: the lobe is a delta along n
        let c = textureSampleLevel(src, src_sampler, n, base_lod).rgb;
        let clamped = clamp(c, vec3<f32>(0.0), vec3<f32>(IBL_F16_MAX));
        textureStore(dst, vec2<i32>(id.xy), i32(id.z), vec4<f32>(clamped, 1.0));
        return;
    }
    let a = params.roughness * params.roughness;
    let a2 = a * a;
    let up = select(vec3<f32>(1.0, 0.0, 0.0), vec3<f32>(0.0, 0.0, 1.0), abs(n.z) < 0.999);
    let tx = normalize(cross(up, n));
    let ty = cross(n, tx);
    // Solid angle of one source texel at mip 0 (4 pi over 6 faces of src_size^2 texels).
    let omega_p = 4.0 * IBL_PI / (6.0 * params.src_size * params.src_size);
    var acc = vec3<f32>(0.0);
    var wsum = 0.0;
    for (var i = 0u; i < u32(SAMPLES); i++) {
        let xi = hammersley(i, u32(SAMPLES));
        // GGX half-vector sample (Walter et al. 2007; Karis 2013 ImportanceSampleGGX).
        let phi = 2.0 * IBL_PI * xi.x;
        let cos_t = sqrt((1.0 - xi.y) / (1.0 + (a2 - 1.0) * xi.y));
        let sin_t = sqrt(max(1.0 - cos_t * cos_t, 0.0));
        let h = normalize(tx * (sin_t * cos(phi)) + ty * (sin_t * sin(phi)) + n * cos_t);
        let n_h = dot(n, h);
        let l = 2.0 * n_h * h - n;
        let n_l = dot(n, l);
        if (n_l > 0.0) {
            // pdf(l) = D(h) (n.h) / (4 v.h) = D / 4 since v = n.
            let dd = n_h * n_h * (a2 - 1.0) + 1.0;
            let d_ggx = a2 / (IBL_PI * dd * dd);
            let pdf = max(d_ggx * 0.25, 1e-8);
            let omega_s = 1.0 / (f32(SAMPLES) * pdf);
            // +1: one level of extra blur, as in GPU Gems 3 20.4, hides the box filter's blockiness.
            let lod = clamp(0.5 * log2(omega_s / omega_p) + 1.0, base_lod, max_lod);
            acc += textureSampleLevel(src, src_sampler, l, lod).rgb * n_l;
            wsum += n_l;
        }
    }
    let c = clamp(acc / max(wsum, 1e-8), vec3<f32>(0.0), vec3<f32>(IBL_F16_MAX));
    textureStore(dst, vec2<i32>(id.xy), i32(id.z), vec4<f32>(c, 1.0));
}
