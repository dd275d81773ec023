// prefilter_sheen: one mip of the sheen cube = the environment filtered by the Charlie sheen distribution
// (Estevez & Kulla 2017) for one sheen roughness, with the split-sum V = N assumption, as the Khronos Sample
// Renderer's charlie cube (its ibl_filtering.frag):
//   S(n) = integral L(l) D(h) (n.l) dl / integral D(h) (n.l) dl,   h = normalize(n + l), D ~ sin(theta_h)^(1/alpha).
// Unlike the Sample Renderer's 64 importance samples (at low roughness nearly all of them fall below the
// horizon) this is a deterministic quadrature: theta_l at equal-mass strata of the lobe's marginal density
// (float64 on the CPU, render/environment/sheen_cube.py), SHEEN_PHI azimuths, each tap read from the source
// mip whose texel matches the tap's solid angle (filtered importance sampling, Colbert & Krivanek 2007).
#include "common_ibl.wgsl"

#ifndef SHEEN_THETA
#define SHEEN_THETA 16
#endif
#ifndef SHEEN_PHI
#define SHEEN_PHI 16
#endif

struct SheenPrefilterParams {
    src_size: f32,    // mip-0 face size of the source cube
    src_mips: f32,    // mip count of the source cube
    _pad0: f32,
    _pad1: f32,
    // per theta stratum: (cos theta_l, sin theta_l, the stratum's width in theta, -)
    nodes: array<vec4<f32>, SHEEN_THETA>,
};

// Bindings: declared in benzin/render/environment/sheen_cube.py.
#include "gen_layout_env_prefilter_sheen.wgsl"

@compute @workgroup_size(8, 8, 1)
fn prefilter_sheen(@builtin(global_invocation_id) id: vec3<u32>) {
    let size = textureDimensions(dst);
    if (id.x >= size.x || id.y >= size.y || id.z >= 6u) {
        return;
    }
    let n = normalize(ibl_cube_dir(id.z, (vec2<f32>(id.xy) + 0.5) / vec2<f32>(size)));
    let up = select(vec3<f32>(1.0, 0.0, 0.0), vec3<f32>(0.0, 0.0, 1.0), abs(n.z) < 0.999);
    let tx = normalize(cross(up, n));
    let ty = cross(n, tx);
    let omega_p = 4.0 * IBL_PI / (6.0 * params.src_size * params.src_size);  // a source texel at mip 0
    let base_lod = max(log2(params.src_size / f32(size.x)), 0.0);
    let max_lod = params.src_mips - 1.0;
    let dphi = 2.0 * IBL_PI / f32(SHEEN_PHI);
    var acc = vec3<f32>(0.0);
    for (var i = 0u; i < u32(SHEEN_THETA); i++) {
        let node = params.nodes[i];
        // every stratum carries the same share of the lobe's weight: a plain mean over the taps
        let omega_s = max(node.y * node.z * dphi, 1e-12);
        let lod = clamp(0.5 * log2(omega_s / omega_p), base_lod, max_lod);
        // the strata's azimuths rotated by the golden ratio: the same 16 azimuths in every stratum alias at low
        // roughness, where all strata lie near the horizon ring (a 6-degree sun: 97 % off at roughness 0)
        let shift = fract(f32(i) * 0.618034 + 0.5);
        for (var j = 0u; j < u32(SHEEN_PHI); j++) {
            let phi = (f32(j) + shift) * dphi;
            let l = (tx * cos(phi) + ty * sin(phi)) * node.y + n * node.x;
            acc += textureSampleLevel(src, src_sampler, l, lod).rgb;
        }
    }
    let c = clamp(acc / f32(SHEEN_THETA * SHEEN_PHI), vec3<f32>(0.0), vec3<f32>(IBL_F16_MAX));
    textureStore(dst, vec2<i32>(id.xy), i32(id.z), vec4<f32>(c, 1.0));
}
