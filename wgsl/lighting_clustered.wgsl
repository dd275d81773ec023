// The punctual lights at one shading point, read from the light clusters (common_clusters.wgsl):
// one cell per occupied level of the pyramid, each cell's light list from the global index buffer.
// Every candidate is first tested against its view-space sphere (light_spheres, written by
// cluster_assign.wgsl with a radius padded beyond float rounding), then shaded by shade_light, whose own
// test is the brute-force one: the sum is the brute-force sum over the lights that reach the point.
//
// llvmpipe stops a shader invocation's loops after 65,535 iterations in all, so the candidate and hit
// loops take four an iteration: over 100,000 candidates per pixel there; hardware GPUs have no limit.
// The including file declares frame, view, lights, spots, and with CLUSTERS clusters, cluster_offsets,
// cluster_indices, light_spheres (without: LIGHT_WINDOW's light_window, no clusters built), and includes
// lighting_shade.wgsl's shade_light before this file.

#ifdef CLUSTERS
// Does candidate j (< end) reach view position vp? Its light index, or NO_LIGHT.
const NO_LIGHT: u32 = 0xffffffffu;

fn cluster_hit(vp: vec3<f32>, j: u32, end: u32) -> u32 {
    if (j >= end) {
        return NO_LIGHT;
    }
    let li = cluster_indices[j];
    let sphere = light_spheres[li];
    let d = vp - sphere.xyz;
    return select(li, NO_LIGHT, sphere.w > 0.0 && dot(d, d) > sphere.w * sphere.w);
}

#ifdef LIGHT_LOOP_DIRECT
fn cluster_candidate(s: Surface, p: vec3<f32>, vp: vec3<f32>, v: vec3<f32>, j: u32, end: u32) -> vec3<f32> {
    let li = cluster_hit(vp, j, end);
    if (li == NO_LIGHT) {
        return vec3<f32>(0.0);
    }
    return shade_light(s, p, v, lights[li]);
}
#else
// The compacted loop: each pixel first collects the lights that pass its sphere test (HITS at a time),
// then shades them. Neighbouring pixels of one SIMD group pass different small lights; shading each hit
// as it is found would run the BRDF for every light any of them passes, with the others idle.
const HITS: u32 = 32u;

fn push_hit(hits: ptr<function, array<u32, 32>>, n: u32, li: u32) -> u32 {
    if (li == NO_LIGHT) {
        return n;
    }
    (*hits)[n] = li;
    return n + 1u;
}

fn shade_hit(s: Surface, p: vec3<f32>, v: vec3<f32>, hits: ptr<function, array<u32, 32>>, k: u32,
             n: u32) -> vec3<f32> {
    if (k >= n) {
        return vec3<f32>(0.0);
    }
    return shade_light(s, p, v, lights[(*hits)[k]]);
}

fn shade_hits(s: Surface, p: vec3<f32>, v: vec3<f32>, hits: ptr<function, array<u32, 32>>, n: u32) -> vec3<f32> {
    var c = vec3<f32>(0.0);
    for (var k = 0u; k < n; k = k + 8u) {  // eight a turn: llvmpipe's loop budget (see above)
        c = c + shade_hit(s, p, v, hits, k, n) + shade_hit(s, p, v, hits, k + 1u, n);
        c = c + shade_hit(s, p, v, hits, k + 2u, n) + shade_hit(s, p, v, hits, k + 3u, n);
        c = c + shade_hit(s, p, v, hits, k + 4u, n) + shade_hit(s, p, v, hits, k + 5u, n);
        c = c + shade_hit(s, p, v, hits, k + 6u, n) + shade_hit(s, p, v, hits, k + 7u, n);
    }
    return c;
}
#endif
#endif

// Sum of every punctual light at camera-relative position p (view position vp) seen through integer pixel `pixel`.
fn shade_lights(s: Surface, p: vec3<f32>, vp: vec3<f32>, v: vec3<f32>, pixel: vec2<u32>) -> vec3<f32> {
    var c = vec3<f32>(0.0);
#ifdef LIGHT_WINDOW
    // A small set (render/clusters.py WINDOW_LIGHTS) from its uniform window: every light, at a uniform index (one
    // load on llvmpipe, where a storage read is a loop over the lanes); shade_light's range test does the culling.
    for (var i = 0u; i < min(frame.light_count, u32(LIGHT_WINDOW)); i = i + 1u) {
        c = c + shade_light(s, p, v, light_window[i]);
    }
    return c;
#else
#ifndef LIGHT_LOOP_DIRECT
    var hits: array<u32, 32>;
    var n = 0u;
#endif
    let tile = cluster_tile(pixel);
    let slice = cluster_slice(-vp.z);
    var levels = cluster_offsets[clusters.counts.y + 1u];
    loop {
        if (levels == 0u) {
            break;
        }
        let k = firstTrailingBit(levels);
        levels = levels & (levels - 1u);
        let cell = cluster_cell(k, tile, slice);
        let end = cluster_offsets[cell + 1u];
        for (var j = cluster_offsets[cell]; j < end; j = j + 4u) {
#ifdef LIGHT_LOOP_DIRECT
            c = c + cluster_candidate(s, p, vp, v, j, end);
            c = c + cluster_candidate(s, p, vp, v, j + 1u, end);
            c = c + cluster_candidate(s, p, vp, v, j + 2u, end);
            c = c + cluster_candidate(s, p, vp, v, j + 3u, end);
#else
            n = push_hit(&hits, n, cluster_hit(vp, j, end));
            n = push_hit(&hits, n, cluster_hit(vp, j + 1u, end));
            n = push_hit(&hits, n, cluster_hit(vp, j + 2u, end));
            n = push_hit(&hits, n, cluster_hit(vp, j + 3u, end));
            if (n > HITS - 4u) {
                c = c + shade_hits(s, p, v, &hits, n);
                n = 0u;
            }
#endif
        }
    }
#ifndef LIGHT_LOOP_DIRECT
    c = c + shade_hits(s, p, v, &hits, n);
#endif
    return c;
#endif
}

#ifdef CLUSTERS
// (candidates in the pixel's cells, candidates whose padded sphere holds the point): the heat maps' numbers.
fn cluster_counts_at(vp: vec3<f32>, pixel: vec2<u32>) -> vec2<u32> {
    var n = vec2<u32>(0u);
    let tile = cluster_tile(pixel);
    let slice = cluster_slice(-vp.z);
    var levels = cluster_offsets[clusters.counts.y + 1u];
    loop {
        if (levels == 0u) {
            break;
        }
        let k = firstTrailingBit(levels);
        levels = levels & (levels - 1u);
        let cell = cluster_cell(k, tile, slice);
        let start = cluster_offsets[cell];
        let end = cluster_offsets[cell + 1u];
        n.x = n.x + (end - start);
        for (var j = start; j < end; j = j + 4u) {
            n.y = n.y + select(0u, 1u, cluster_hit(vp, j, end) != NO_LIGHT);
            n.y = n.y + select(0u, 1u, cluster_hit(vp, j + 1u, end) != NO_LIGHT);
            n.y = n.y + select(0u, 1u, cluster_hit(vp, j + 2u, end) != NO_LIGHT);
            n.y = n.y + select(0u, 1u, cluster_hit(vp, j + 3u, end) != NO_LIGHT);
        }
    }
    return n;
}
#endif

#ifdef CLUSTER_CHECK
fn brute_candidate(s: Surface, p: vec3<f32>, v: vec3<f32>, i: u32) -> vec3<f32> {
    if (i >= frame.light_count) {
        return vec3<f32>(0.0);
    }
    return shade_light(s, p, v, lights[i]);
}

// Relative difference per channel between the clustered sum and the brute-force sum over every light.
fn cluster_check(s: Surface, p: vec3<f32>, vp: vec3<f32>, v: vec3<f32>, pixel: vec2<u32>) -> vec3<f32> {
    var brute = vec3<f32>(0.0);
    for (var i = 0u; i < frame.light_count; i = i + 4u) {
        brute = brute + brute_candidate(s, p, v, i) + brute_candidate(s, p, v, i + 1u);
        brute = brute + brute_candidate(s, p, v, i + 2u) + brute_candidate(s, p, v, i + 3u);
    }
    let clustered = shade_lights(s, p, vp, v, pixel);
    return abs(clustered - brute) / max(abs(brute), vec3<f32>(1e-30));
}
#endif
