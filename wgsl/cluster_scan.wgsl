// Exclusive prefix sum of the cluster counts into the cluster offsets (benzin/render/passes/clusters.py):
// in place, 1024 values per workgroup (256 threads x 4), each block's total into `sums`; the sums are
// scanned the same way one level up, then added back down (add_sums). `finish` copies the mask of
// occupied levels behind the offsets, where the shading reads it (offsets[cells + 1]).
#include "gen_layout_cluster_scan.wgsl"

var<workgroup> partial: array<u32, 256>;

fn value(i: u32) -> u32 {
    return select(0u, data[i], i < params.x);
}

fn block_index(wid: vec3<u32>, nwg: vec3<u32>) -> u32 {
    return wid.y * nwg.x + wid.x;
}

@compute @workgroup_size(256)
fn scan_blocks(@builtin(local_invocation_index) lid: u32, @builtin(workgroup_id) wid: vec3<u32>,
               @builtin(num_workgroups) nwg: vec3<u32>) {
    let block = block_index(wid, nwg);
    let base = block * 1024u + lid * 4u;
    let x = vec4<u32>(value(base), value(base + 1u), value(base + 2u), value(base + 3u));
    let total = x.x + x.y + x.z + x.w;
    partial[lid] = total;
    workgroupBarrier();
    for (var off = 1u; off < 256u; off = off << 1u) {
        let t = select(0u, partial[max(lid, off) - off], lid >= off);
        workgroupBarrier();
        partial[lid] = partial[lid] + t;
        workgroupBarrier();
    }
    let before = partial[lid] - total;
    let out = vec4<u32>(before, before + x.x, before + x.x + x.y, before + x.x + x.y + x.z);
    for (var q = 0u; q < 4u; q = q + 1u) {
        if (base + q < params.y) {
            data[base + q] = out[q];
        }
    }
    if (lid == 255u) {
        sums[block] = partial[255];
    }
}

@compute @workgroup_size(256)
fn add_sums(@builtin(local_invocation_index) lid: u32, @builtin(workgroup_id) wid: vec3<u32>,
            @builtin(num_workgroups) nwg: vec3<u32>) {
    let block = block_index(wid, nwg);
    if (block == 0u) {
        return;
    }
    let add = sums[block];
    let base = block * 1024u + lid * 4u;
    for (var q = 0u; q < 4u; q = q + 1u) {
        if (base + q < params.y) {
            data[base + q] = data[base + q] + add;
        }
    }
}

// data = the offsets, sums = the counts (+ their meta words); params.x = cells.
@compute @workgroup_size(1)
fn finish() {
    data[params.x + 1u] = sums[params.x + META_MASK];
}
