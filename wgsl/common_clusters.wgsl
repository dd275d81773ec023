// The light clusters (benzin/render/clusters.py): a pyramid of view-space froxel grids, read by every
// shader that shades punctual lights and written by cluster_assign.wgsl.
// The including file declares `frame`, `view`, `lights` for the functions that need them, and with CLUSTERS
// `clusters` (ClusterInfo; a light-window frame builds none: render/clusters.py).
#include "common_camera_relative.wgsl"

// A light's position in view space: the one place the cluster passes turn a light's stored (hi/lo) position
// into the camera's frame: the view's rotation of its camera-relative position (common_camera_relative.wgsl),
// so it is float32-exact relative to the light's distance from the eye, however far out the scene is.
fn light_view_position(light: Light) -> vec3<f32> {
    return (view.view_from_rel * vec4<f32>(light_position_rel(light), 1.0)).xyz;
}

// Radius beyond which `light` contributes nothing, 0 = never culled: its range, or with the irradiance
// cutoff knob where I/d^2 falls below it (at most the range). The same rule for culling and shading.
fn light_cull_radius(light: Light) -> f32 {
    let r = max(light.range, 0.0);
    if (frame.light_cutoff <= 0.0) {
        return r;
    }
    let i = max(max(light.color.r, light.color.g), max(light.color.b, 0.0));
    let rc = max(sqrt(i / frame.light_cutoff), 1e-30);  // a black light is culled everywhere
    return select(rc, min(r, rc), r > 0.0);
}

#ifdef CLUSTERS
// The level-0 depth slice of view depth `d`: log slices (perspective) or linear ones (orthographic)
// from d0, clamped into the grid (what lies beyond belongs to the first or last slice; a light's slice
// range is clamped the same way, so the clamping never loses a light).
fn cluster_slice(d: f32) -> u32 {
    let dm = clusters.depth_map;
    var f: f32;
    if (dm.w == 1.0) {
        f = (d - dm.x) * dm.y;
    } else {
        f = log2(max(d, 1e-30) / dm.x) * dm.y;
    }
    return u32(clamp(floor(f), 0.0, f32(clusters.grid.z - 1u)));
}

fn cluster_level_base(k: u32) -> u32 {
    let q = k >> 2u;
    var v = clusters.level_base0;
    if (q == 1u) { v = clusters.level_base1; }
    if (q == 2u) { v = clusters.level_base2; }
    if (q == 3u) { v = clusters.level_base3; }
    return v[k & 3u];
}

// Tiles x, tiles y and slices of level k.
fn cluster_dims(k: u32) -> vec3<u32> {
    let g = clusters.grid;
    return vec3<u32>(((g.x - 1u) >> k) + 1u, ((g.y - 1u) >> k) + 1u, max(g.z >> k, 1u));
}

// The cell of level k that holds level-0 tile `tile` and slice `s`.
fn cluster_cell(k: u32, tile: vec2<u32>, s: u32) -> u32 {
    let dims = cluster_dims(k);
    let t = tile >> vec2<u32>(k);
    return cluster_level_base(k) + ((s >> k) * dims.y + t.y) * dims.x + t.x;
}

fn cluster_tile(pixel: vec2<u32>) -> vec2<u32> {
    return pixel >> vec2<u32>(clusters.grid.w);
}
#endif
