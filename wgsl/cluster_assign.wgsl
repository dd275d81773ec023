// Light assignment to the froxel pyramid (benzin/render/clusters.py), run twice a frame by one pipeline:
// phase 0 counts each cell's lights (atomics), the scan (cluster_scan.wgsl) turns the counts into offsets,
// phase 1 writes each light's index into its cells' ranges of the global index buffer. Both phases
// make every decision with the same code of the same pipeline, so they agree to the bit and no light is
// lost between counting and filling.
//
// Per light: its view-space sphere (radius padded beyond float rounding), its exact screen bounds
// (the tangent lines from the eye: Mara & McGuire, "2D Polyhedral Bounds of a Clipped, Perspective-
// Projected 3D Sphere", JCGT 2013), its depth slices; then the finest level whose span of cells fits
// the frame's per-light budget, and every cell of that span whose froxel box the sphere touches.
// A light needing at most SMALL cells is assigned by its own thread (assign_small); a bigger one is put on
// a list and gets a workgroup of its own (assign_big). Lights without a range span the whole view and so
// land in the top level's single cell: every pixel sees them, once.
#include "gen_layout_cluster_assign.wgsl"
#define CLUSTERS 1  // (this pass builds them: its layout declares `clusters` whatever the frame's loop)
#include "common_clusters.wgsl"

const SMALL_WG: u32 = 64u;
const BIG_WG: u32 = 64u;
const BIG_WORKGROUPS: u32 = 1024u;  // most workgroups the big-light pass is dispatched with
const BIG: f32 = 1e30;

struct Span {
    visible: bool,
    level: u32,
    lo: vec3<u32>,  // first tile x, tile y, slice of the span at its level
    n: vec3<u32>,  // span size in cells
    center: vec3<f32>,  // view space
    radius: f32,  // assignment radius (padded); 0: reaches everywhere
}

fn meta_index(word: u32) -> u32 {
    return clusters.counts.y + word;
}

// Tangent-space bounds (x/depth) of a circle of radius r at (a, d): the tangent lines from the eye.
fn tangent_bounds(a: f32, d: f32, r: f32) -> vec2<f32> {
    let t2 = a * a + d * d - r * r;
    if (t2 <= 0.0) {
        return vec2<f32>(-BIG, BIG);  // the eye is inside: unbounded
    }
    let t = sqrt(t2);
    let den_hi = d * t - a * r;
    let den_lo = d * t + a * r;
    let hi = select(BIG, (a * t + r * d) / den_hi, den_hi > 0.0);
    let lo = select(-BIG, (a * t - r * d) / den_lo, den_lo > 0.0);
    return vec2<f32>(lo, hi);
}

// Pixel interval [lo, hi] of tangent-space (or orthographic view-space) interval b: pixel = a * t + o.
fn pixel_interval(b: vec2<f32>, a: f32, o: f32) -> vec2<f32> {
    let p = clamp(vec2<f32>(a * b.x + o, a * b.y + o), vec2<f32>(-BIG), vec2<f32>(BIG));
    return vec2<f32>(min(p.x, p.y), max(p.x, p.y));
}

fn level_span_cells(lo: vec3<u32>, hi: vec3<u32>, k: u32) -> vec3<u32> {
    return (hi >> vec3<u32>(k)) - (lo >> vec3<u32>(k)) + vec3<u32>(1u);
}

fn light_span(i: u32, sphere: ptr<function, vec4<f32>>) -> Span {
    let light = lights[i];
    let c = light_view_position(light);
    let r0 = light_cull_radius(light);
    let scr = clusters.screen;
    let dm = clusters.depth_map;
    let g = clusters.grid;
    let infinite = r0 <= 0.0;
    // Shading pre-test radius, then a wider one for the assignment (see clusters.py, PAD_*).
    let pad = scr.w * (length(c) + select(r0, 0.0, infinite));  // camera-relative: exact relative to |c|
    let r = r0 * (1.0 + scr.z) + pad;
    *sphere = vec4<f32>(c, select(r, 0.0, infinite));
    let ra = r * (1.0 + scr.z);
    let d = -c.z;
    var sp: Span;
    sp.visible = true;
    sp.center = vec3<f32>(c.x, c.y, d);
    sp.radius = select(ra, 0.0, infinite);
    var lo = vec3<u32>(0u);
    var hi = vec3<u32>(g.x - 1u, g.y - 1u, g.z - 1u);
    if (!infinite) {
        if (d + ra < dm.z - abs(dm.z) * scr.z - pad) {
            sp.visible = false;  // wholly behind the eye or the near plane
            return sp;
        }
        var px = vec2<f32>(-BIG, BIG);
        var py = vec2<f32>(-BIG, BIG);
        let pm = clusters.pixel_map;
        if (dm.w == 0.0) {
            px = pixel_interval(tangent_bounds(c.x, d, ra), pm.x, pm.y);
            py = pixel_interval(tangent_bounds(c.y, d, ra), pm.z, pm.w);
        } else if (dm.w == 1.0) {
            px = pixel_interval(vec2<f32>(c.x - ra, c.x + ra), pm.x, pm.y);
            py = pixel_interval(vec2<f32>(c.y - ra, c.y + ra), pm.z, pm.w);
        }
        // Half a pixel of slack: a pixel's shading point lies on the ray through its centre.
        px = px + vec2<f32>(-0.5, 0.5) * (1.0 + 1e-3 * abs(px));
        py = py + vec2<f32>(-0.5, 0.5) * (1.0 + 1e-3 * abs(py));
        if (px.y < 0.0 || py.y < 0.0 || px.x > scr.x || py.x > scr.y) {
            sp.visible = false;  // beside the view
            return sp;
        }
        let tsize = f32(1u << g.w);
        let tmax = vec2<f32>(f32(g.x - 1u), f32(g.y - 1u));
        let tlo = clamp(floor(vec2<f32>(px.x, py.x) / tsize), vec2<f32>(0.0), tmax);
        let thi = clamp(floor(vec2<f32>(px.y, py.y) / tsize), vec2<f32>(0.0), tmax);
        lo = vec3<u32>(vec2<u32>(tlo), cluster_slice(d - ra));
        hi = vec3<u32>(vec2<u32>(thi), cluster_slice(d + ra));
    }
    // The finest level whose span fits the budget (the top level is one cell: always fits).
    let levels = clusters.counts.x;
    let budget = clusters.counts.w;
    var k = 0u;
    loop {
        let n = level_span_cells(lo, hi, k);
        if (n.x * n.y * n.z <= budget || k + 1u >= levels) {
            break;
        }
        k = k + 1u;
    }
    let n = level_span_cells(lo, hi, k);
    if (all(n == cluster_dims(k))) {
        k = levels - 1u;  // it covers the whole grid: the top level's one cell says so once
    }
    sp.level = k;
    sp.lo = lo >> vec3<u32>(k);
    sp.n = level_span_cells(lo, hi, k);
    return sp;
}

// View depth of level-0 slice boundary `b` (0..slices).
fn slice_boundary(b: u32) -> f32 {
    let dm = clusters.depth_map;
    if (dm.w == 1.0) {
        return dm.x + f32(b) / dm.y;
    }
    return dm.x * exp2(f32(b) / dm.y);
}

// Does the sphere of `sp` touch the froxel box of cell `cell` (its coordinates at the span's level)?
fn froxel_touched(sp: Span, cell: vec3<u32>) -> bool {
    if (sp.radius <= 0.0) {
        return true;
    }
    let g = clusters.grid;
    let dm = clusters.depth_map;
    let k = sp.level;
    let c = sp.center;
    // Depth range: the slices of this cell; the first and last slices reach as far as the light does.
    let dims = cluster_dims(k);
    var za = slice_boundary(cell.z << k);
    var zb = slice_boundary(min((cell.z + 1u) << k, g.z));
    if (cell.z == 0u) {
        za = min(za, c.z - sp.radius);
    }
    if (cell.z + 1u >= dims.z) {
        zb = max(zb, c.z + sp.radius);
    }
    za = za - abs(za) * clusters.screen.z;
    zb = zb + abs(zb) * clusters.screen.z;
    var lo = vec3<f32>(-BIG, -BIG, za);
    var hi = vec3<f32>(BIG, BIG, zb);
    if (dm.w < 2.0) {
        let pm = clusters.pixel_map;
        let tsize = f32(1u << (g.w + k));
        let p0 = vec2<f32>(cell.xy) * tsize;
        let p1 = p0 + vec2<f32>(tsize);
        // Pixel -> tangent (perspective) or view x/y (orthographic).
        let tx0 = (p0.x - pm.y) / pm.x;
        let tx1 = (p1.x - pm.y) / pm.x;
        let ty0 = (p0.y - pm.w) / pm.z;
        let ty1 = (p1.y - pm.w) / pm.z;
        var ux = vec2<f32>(min(tx0, tx1), max(tx0, tx1));
        var uy = vec2<f32>(min(ty0, ty1), max(ty0, ty1));
        if (dm.w == 0.0) {
            // The froxel spans t * z for t in [u0, u1], z in [za, zb]: the box of the four products.
            let ax = vec4<f32>(ux.x * za, ux.x * zb, ux.y * za, ux.y * zb);
            let ay = vec4<f32>(uy.x * za, uy.x * zb, uy.y * za, uy.y * zb);
            ux = vec2<f32>(min(min(ax.x, ax.y), min(ax.z, ax.w)), max(max(ax.x, ax.y), max(ax.z, ax.w)));
            uy = vec2<f32>(min(min(ay.x, ay.y), min(ay.z, ay.w)), max(max(ay.x, ay.y), max(ay.z, ay.w)));
        }
        lo = vec3<f32>(ux.x, uy.x, za);
        hi = vec3<f32>(ux.y, uy.y, zb);
    }
    let e = max(max(lo - c, c - hi), vec3<f32>(0.0));
    return dot(e, e) <= sp.radius * sp.radius;
}

// Count (phase 0) or store (phase 1) light `i` in the span's cell number `q`.
fn assign_cell(sp: Span, q: u32, i: u32, fill: bool) {
    let cell = sp.lo + vec3<u32>(q % sp.n.x, (q / sp.n.x) % sp.n.y, q / (sp.n.x * sp.n.y));
    if (!froxel_touched(sp, cell)) {
        return;
    }
    let dims = cluster_dims(sp.level);
    let index = cluster_level_base(sp.level) + (cell.z * dims.y + cell.y) * dims.x + cell.x;
    if (!fill) {
        atomicAdd(&cluster_counts[index], 1u);
        return;
    }
    let left = atomicSub(&cluster_counts[index], 1u);
    if (left == 0u) {
        atomicAdd(&cluster_counts[index], 1u);  // never taken: the phases decide alike (see above)
        return;
    }
    cluster_indices[cluster_offsets[index] + left - 1u] = i;
}

var<workgroup> wg_mask: atomic<u32>;
var<workgroup> wg_big: atomic<u32>;
var<workgroup> wg_big_base: u32;

@compute @workgroup_size(64)
fn assign_small(@builtin(local_invocation_index) lid: u32, @builtin(workgroup_id) wid: vec3<u32>,
                @builtin(num_workgroups) nwg: vec3<u32>) {
    let i = (wid.y * nwg.x + wid.x) * SMALL_WG + lid;
    let fill = phase.x == 1u;
    if (lid == 0u) {
        atomicStore(&wg_mask, 0u);
        atomicStore(&wg_big, 0u);
        if (i == 0u && !fill) {
            // The big-light pass's indirect dispatch: (min(big lights, BIG_WORKGROUPS), 1, 1).
            atomicStore(&cluster_counts[meta_index(META_DISPATCH + 1u)], 1u);
            atomicStore(&cluster_counts[meta_index(META_DISPATCH + 2u)], 1u);
        }
    }
    workgroupBarrier();
    var big_slot = 0xffffffffu;
    if (i < frame.light_count) {
        var sphere: vec4<f32>;
        let sp = light_span(i, &sphere);
        if (!fill) {
            light_spheres[i] = sphere;
        }
        if (sp.visible) {
            let n = sp.n.x * sp.n.y * sp.n.z;
            if (n <= clusters.counts.z) {
                for (var q = 0u; q < n; q = q + 1u) {
                    assign_cell(sp, q, i, fill);
                }
                if (!fill) {
                    atomicOr(&wg_mask, 1u << sp.level);
                }
            } else if (!fill) {
                big_slot = atomicAdd(&wg_big, 1u);
            }
        }
    }
    if (fill) {
        return;
    }
    // One global atomic per workgroup for the level mask and the big-light list (no hot spot).
    workgroupBarrier();
    if (lid == 0u) {
        let nb = atomicLoad(&wg_big);
        if (nb > 0u) {
            wg_big_base = atomicAdd(&cluster_counts[meta_index(META_BIG)], nb);
            atomicMax(&cluster_counts[meta_index(META_DISPATCH)], min(wg_big_base + nb, BIG_WORKGROUPS));
        }
        let m = atomicLoad(&wg_mask);
        if (m != 0u) {
            atomicOr(&cluster_counts[meta_index(META_MASK)], m);
        }
    }
    workgroupBarrier();
    if (big_slot != 0xffffffffu) {
        big_lights[wg_big_base + big_slot] = i;
    }
}

var<workgroup> wg_count: u32;
var<workgroup> wg_light: u32;
var<workgroup> wg_span_u: array<vec3<u32>, 2>;  // lo, n
var<workgroup> wg_span_f: vec4<f32>;  // centre, radius
var<workgroup> wg_span_level: u32;

// One workgroup per listed light at a time: thread 0 works out the span, all threads share its cells.
@compute @workgroup_size(64)
fn assign_big(@builtin(local_invocation_index) lid: u32, @builtin(workgroup_id) wid: vec3<u32>,
              @builtin(num_workgroups) nwg: vec3<u32>) {
    let fill = phase.x == 1u;
    if (lid == 0u) {
        wg_count = atomicLoad(&cluster_counts[meta_index(META_BIG)]);
    }
    let nbig = workgroupUniformLoad(&wg_count);
    var mask = 0u;
    for (var b = wid.x; b < nbig; b = b + nwg.x) {
        if (lid == 0u) {
            let i = big_lights[b];
            var sphere: vec4<f32>;
            let sp = light_span(i, &sphere);
            wg_light = i;
            wg_span_u[0] = sp.lo;
            wg_span_u[1] = sp.n;
            wg_span_f = vec4<f32>(sp.center, sp.radius);
            wg_span_level = sp.level;
        }
        workgroupBarrier();
        var sp: Span;
        sp.visible = true;
        sp.level = wg_span_level;
        sp.lo = wg_span_u[0];
        sp.n = wg_span_u[1];
        sp.center = wg_span_f.xyz;
        sp.radius = wg_span_f.w;
        let i = wg_light;
        let n = sp.n.x * sp.n.y * sp.n.z;
        for (var q = lid; q < n; q = q + BIG_WG) {
            assign_cell(sp, q, i, fill);
        }
        mask = mask | (1u << sp.level);
        workgroupBarrier();
    }
    if (!fill && lid == 0u && mask != 0u) {
        atomicOr(&cluster_counts[meta_index(META_MASK)], mask);
    }
}
