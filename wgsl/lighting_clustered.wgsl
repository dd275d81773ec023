// The punctual lights at one shading point, read from the light clusters (common_clusters.wgsl):
// one cell per occupied level of the pyramid, each cell's light list from the global index buffer.
// Every candidate is first tested against its view-space sphere (light_spheres, written by
// cluster_assign.wgsl with a radius padded beyond float rounding), then shaded by shade_light, whose own
// test is the brute-force one: the sum is the brute-force sum over the lights that reach the point.
//
// llvmpipe stops a shader invocation's loops after 65,535 iterations in all, so the candidate loops take
// four candidates an iteration: up to 262,140 candidates per pixel there; hardware GPUs have no limit.
// The including file declares frame, view, lights, spots, clusters, cluster_offsets, cluster_indices,
// light_spheres and includes lighting_shade.wgsl's shade_light before this file.

fn cluster_candidate(s: Surface, wp: vec3<f32>, vp: vec3<f32>, v: vec3<f32>, j: u32, end: u32) -> vec3<f32> {
    if (j >= end) {
        return vec3<f32>(0.0);
    }
    let li = cluster_indices[j];
    let sphere = light_spheres[li];
    let d = vp - sphere.xyz;
    if (sphere.w > 0.0 && dot(d, d) > sphere.w * sphere.w) {
        return vec3<f32>(0.0);
    }
    return shade_light(s, wp, v, lights[li]);
}

// Sum of every punctual light at world position wp (view position vp) seen through integer pixel `pixel`.
fn shade_lights(s: Surface, wp: vec3<f32>, vp: vec3<f32>, v: vec3<f32>, pixel: vec2<u32>) -> vec3<f32> {
    var c = vec3<f32>(0.0);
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
            c = c + cluster_candidate(s, wp, vp, v, j, end);
            c = c + cluster_candidate(s, wp, vp, v, j + 1u, end);
            c = c + cluster_candidate(s, wp, vp, v, j + 2u, end);
            c = c + cluster_candidate(s, wp, vp, v, j + 3u, end);
        }
    }
    return c;
}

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
        for (var j = start; j < end; j = j + 1u) {
            let sphere = light_spheres[cluster_indices[j]];
            let d = vp - sphere.xyz;
            n.y = n.y + select(0u, 1u, sphere.w <= 0.0 || dot(d, d) <= sphere.w * sphere.w);
        }
    }
    return n;
}

#ifdef CLUSTER_CHECK
fn brute_candidate(s: Surface, wp: vec3<f32>, v: vec3<f32>, i: u32) -> vec3<f32> {
    if (i >= frame.light_count) {
        return vec3<f32>(0.0);
    }
    return shade_light(s, wp, v, lights[i]);
}

// Relative difference per channel between the clustered sum and the brute-force sum over every light.
fn cluster_check(s: Surface, wp: vec3<f32>, vp: vec3<f32>, v: vec3<f32>, pixel: vec2<u32>) -> vec3<f32> {
    var brute = vec3<f32>(0.0);
    for (var i = 0u; i < frame.light_count; i = i + 4u) {
        brute = brute + brute_candidate(s, wp, v, i) + brute_candidate(s, wp, v, i + 1u);
        brute = brute + brute_candidate(s, wp, v, i + 2u) + brute_candidate(s, wp, v, i + 3u);
    }
    let clustered = shade_lights(s, wp, vp, v, pixel);
    return abs(clustered - brute) / max(abs(brute), vec3<f32>(1e-30));
}
#endif
