// What the light clusters hold, per pixel: a heat map into the display target (the "lights" and
// "clusters" views: lights reaching the pixel, or candidates its clusters list) and, for the benchmark,
// statistics summed over the image (STATS: cluster_stats into `stats`, render/passes/cluster_debug.py).
#include "gen_layout_cluster_debug.wgsl"
#include "common_output.wgsl"
#include "common_fullscreen.wgsl"
#include "lighting_common.wgsl"

// Blue (1) - cyan - green - yellow - red (HEAT_TOP and more), log scale; 0 is black.
const HEAT_TOP: f32 = 1024.0;

fn heat(n: u32) -> vec3<f32> {
    if (n == 0u) {
        return vec3<f32>(0.0);
    }
    let t = clamp(log2(f32(n)) / log2(HEAT_TOP), 0.0, 1.0) * 4.0;
    let stops = array<vec3<f32>, 5>(vec3<f32>(0.0, 0.0, 1.0), vec3<f32>(0.0, 1.0, 1.0), vec3<f32>(0.0, 1.0, 0.0),
                                    vec3<f32>(1.0, 1.0, 0.0), vec3<f32>(1.0, 0.0, 0.0));
    let i = min(u32(t), 3u);
    return mix(stops[i], stops[i + 1u], t - f32(i));
}

// (candidates, lights reaching) at G-buffer pixel p; zero where there is no geometry.
fn counts_at(p: vec2<i32>) -> vec2<u32> {
#ifdef LIGHTS
    let depth = textureLoad(gb_depth, p, 0).r;
    if (depth > 0.0) {
        return cluster_counts_at(view_position(vec2<f32>(p), depth), vec2<u32>(p));
    }
#endif
    return vec2<u32>(0u);
}

@fragment
fn fs_main(@builtin(position) pos: vec4<f32>) -> @location(0) vec4<f32> {
    let p = vec2<i32>(pos.xy * view.viewport.xy * frame.output_viewport.zw);
    let n = counts_at(p);
    let shown = select(n.x, n.y, frame.view_mode == VIEW_LIGHTS);
    return vec4<f32>(encode_data(heat(shown)), 1.0);
}

#ifdef STATS
// Per workgroup, then one global atomic per word (2M pixels on one address would be a hot spot).
var<workgroup> wg_words: array<atomic<u32>, 5>;  // pixels, candidates, lights reaching, max of each
var<workgroup> wg_bins: array<atomic<u32>, 64>;

// stats: [0] pixels with geometry, [1..2] candidates (64-bit lo, hi), [3..4] lights reaching (lo, hi),
// [5] most candidates, [6] most lights reaching, [8..39] pixels per log2 bin of lights reaching
// (bin 0: none, bin b: 2^(b-1) .. 2^b - 1), [40..71] the same for candidates.
fn add64(lo: u32, v: u32) {
    let old = atomicAdd(&stats[lo], v);
    if (old > 0xffffffffu - v) {
        atomicAdd(&stats[lo + 1u], 1u);
    }
}

fn bin(n: u32) -> u32 {
    return select(0u, firstLeadingBit(n) + 1u, n > 0u);
}

@compute @workgroup_size(8, 8, 1)
fn cluster_stats(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(local_invocation_index) lid: u32) {
    if (lid < 5u) {
        atomicStore(&wg_words[lid], 0u);
    }
    atomicStore(&wg_bins[lid], 0u);
    workgroupBarrier();
    let size = vec2<u32>(view.viewport.xy);
    let p = vec2<i32>(min(gid.xy, size - vec2<u32>(1u)));
    let inside = gid.x < size.x && gid.y < size.y && textureLoad(gb_depth, p, 0).r > 0.0;
    if (inside) {
        let n = counts_at(p);
        atomicAdd(&wg_words[0], 1u);
        atomicAdd(&wg_words[1], n.x);
        atomicAdd(&wg_words[2], n.y);
        atomicMax(&wg_words[3], n.x);
        atomicMax(&wg_words[4], n.y);
        atomicAdd(&wg_bins[bin(n.y)], 1u);
        atomicAdd(&wg_bins[32u + bin(n.x)], 1u);
    }
    workgroupBarrier();
    let b = atomicLoad(&wg_bins[lid]);
    if (b > 0u) {
        atomicAdd(&stats[8u + lid], b);
    }
    if (lid == 0u) {
        atomicAdd(&stats[0], atomicLoad(&wg_words[0]));
        add64(1u, atomicLoad(&wg_words[1]));
        add64(3u, atomicLoad(&wg_words[2]));
        atomicMax(&stats[5], atomicLoad(&wg_words[3]));
        atomicMax(&stats[6], atomicLoad(&wg_words[4]));
    }
}
#endif
