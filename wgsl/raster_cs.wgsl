// The compute rasterizer of the visibility buffer (geometry "compute"; passes/compute_raster.py,
// benzin/render/raster/). One thread per (instance, triangle) of the selected batches culls
// (frustum, back faces per the material's double-sidedness, zero area, zero coverage), clips what
// crosses the near plane or leaves the guard band, rasterizes small triangles itself and appends big
// ones to a list; big triangles are then binned to 16x16-pixel tiles and each tile is one workgroup.
// Each covered pixel keeps the nearest surface by an atomic max of (depth bits << 32 | element), so
// reversed-Z's larger depth wins, and equal depths go to the larger element, whatever the order.
//
// Modes (one define): RASTER_ATOMIC64 writes that 64-bit value; without 64-bit atomics the same
// result takes two passes over 32-bit words, RASTER_DEPTH (atomic max of the depth) then RASTER_IDS
// (atomic max of the element where the depth is the pixel's); DEPTH_ONLY is RASTER_DEPTH into a plain
// depth buffer (one word a pixel), the entry shadow maps use.
#include "gen_layout_raster.wgsl"
#include "geometry_transform.wgsl"
#include "raster_common.wgsl"
#include "vis_elements.wgsl"

struct RasterCounters {
    big: atomic<u32>,
    tiles: atomic<u32>,
};

// --- the per-pixel write ---------------------------------------------------------------------
fn depth_word(i: u32) -> u32 {
#ifdef DEPTH_ONLY
    return i;
#else
    return 2u * i + 1u;
#endif
}

fn write_pixel(x: i32, y: i32, depth: f32, element: u32) {
    if (!(depth > 0.0)) {
        return;  // beyond the far plane (or NaN): clipped
    }
    let bits = bitcast<u32>(min(depth, 1.0));
    let i = u32(y) * raster_params.width + u32(x);
#ifdef RASTER_ATOMIC64
    atomicMax(&vis64[i], (u64(bits) << 32u) | u64(element));
#endif
#ifdef RASTER_DEPTH
    atomicMax(&vis32[depth_word(i)], bits);
#endif
#ifdef RASTER_IDS
    if (atomicLoad(&vis32[2u * i + 1u]) == bits) {
        atomicMax(&vis32[2u * i], element);
    }
#endif
}

// --- small triangles: the thread walks the box, in i32 relative to its first pixel centre ------
fn raster_small(t: ScreenTri, element: u32) {
    let o = t.lo * SUB + vec2<i32>(HALF);
    let a = t.v0 - o;
    let b = t.v1 - o;
    let c = t.v2 - o;
    // E(p) = (b - a) x (p - a); per pixel step in x it changes by -(b.y - a.y) * SUB, in y by (b.x - a.x) * SUB.
    let bias = vec3<i32>(select(-1, 0, top_left(b, c)), select(-1, 0, top_left(c, a)), select(-1, 0, top_left(a, b)));
    let row0 = vec3<i32>((c.x - b.x) * (-b.y) - (c.y - b.y) * (-b.x),
                         (a.x - c.x) * (-c.y) - (a.y - c.y) * (-c.x),
                         (b.x - a.x) * (-a.y) - (b.y - a.y) * (-a.x));
    let dx = vec3<i32>(-(c.y - b.y), -(a.y - c.y), -(b.y - a.y)) * SUB;
    let dy = vec3<i32>(c.x - b.x, a.x - c.x, b.x - a.x) * SUB;
    let n = t.hi - t.lo;
    var row = row0;
    for (var j = 0; j <= n.y; j++) {
        var e = row;
        for (var i = 0; i <= n.x; i++) {
            if (all(e + bias >= vec3<i32>(0))) {
                write_pixel(t.lo.x + i, t.lo.y + j, depth_at(t, t.lo.x + i, t.lo.y + j), element);
            }
            e += dx;
        }
        row += dy;
    }
}

// --- big triangles: exact wide edge functions at any pixel ------------------------------------------
fn big_tri(r: BigTri) -> ScreenTri {
    var t: ScreenTri;
    t.v0 = vec2<i32>(r.x0, r.y0);
    t.v1 = vec2<i32>(r.x1, r.y1);
    t.v2 = vec2<i32>(r.x2, r.y2);
    t.p0 = vec2<f32>(r.p0x, r.p0y);
    t.z0 = r.z0;
    t.dz = vec2<f32>(r.dzdx, r.dzdy);
    t.lo = vec2<i32>(i32(r.box_lo & 0xFFFFu), i32(r.box_lo >> 16u));
    t.hi = vec2<i32>(i32(r.box_hi & 0xFFFFu), i32(r.box_hi >> 16u));
    t.visible = true;
    return t;
}

fn raster_big_pixel(t: ScreenTri, x: i32, y: i32, element: u32) {
    let p = vec2<i32>(x, y) * SUB + vec2<i32>(HALF);
    let e12 = edge_wide(t.v1, t.v2, p);
    let e20 = edge_wide(t.v2, t.v0, p);
    let e01 = edge_wide(t.v0, t.v1, p);
    if (winside(e12, top_left(t.v1, t.v2)) && winside(e20, top_left(t.v2, t.v0)) &&
        winside(e01, top_left(t.v0, t.v1))) {
        write_pixel(x, y, depth_at(t, x, y), element);
    }
}

// Every pixel of a rectangle (inclusive) by one thread: the fallback when a list is full.
fn raster_big_rect(t: ScreenTri, lo: vec2<i32>, hi: vec2<i32>, element: u32) {
    for (var y = lo.y; y <= hi.y; y++) {
        for (var x = lo.x; x <= hi.x; x++) {
            raster_big_pixel(t, x, y, element);
        }
    }
}

// Whether any pixel centre of the rectangle can be inside: each edge at the rectangle's corner where
// it is largest (exact, so no tile that holds a covered pixel is dropped).
fn rect_may_overlap(t: ScreenTri, lo: vec2<i32>, hi: vec2<i32>) -> bool {
    let plo = lo * SUB + vec2<i32>(HALF);
    let phi = hi * SUB + vec2<i32>(HALF);
    var v = array<vec2<i32>, 3>(t.v0, t.v1, t.v2);
    for (var k = 0u; k < 3u; k++) {
        let a = v[k];
        let b = v[(k + 1u) % 3u];
        // dE/dpy = b.x - a.x, dE/dpx = -(b.y - a.y)
        let p = vec2<i32>(select(plo.x, phi.x, a.y > b.y), select(plo.y, phi.y, b.x > a.x));
        if (!winside(edge_wide(a, b, p), true)) {
            return false;
        }
    }
    return true;
}

fn store_big(t: ScreenTri, element: u32) -> bool {
    let slot = atomicAdd(&counters.big, 1u);
    if (slot >= raster_params.big_capacity) {
        return false;
    }
    var r: BigTri;
    r.x0 = t.v0.x;
    r.y0 = t.v0.y;
    r.x1 = t.v1.x;
    r.y1 = t.v1.y;
    r.x2 = t.v2.x;
    r.y2 = t.v2.y;
    r.p0x = t.p0.x;
    r.p0y = t.p0.y;
    r.z0 = t.z0;
    r.dzdx = t.dz.x;
    r.dzdy = t.dz.y;
    r.element = element;
    r.box_lo = u32(t.lo.x) | (u32(t.lo.y) << 16u);
    r.box_hi = u32(t.hi.x) | (u32(t.hi.y) << 16u);
    big_tris[slot] = r;
    return true;
}

fn big_list_overflowed() -> bool {
    return atomicLoad(&counters.big) > raster_params.big_capacity;
}

// A set-up triangle: small ones now; big ones to the list (the ID pass finds them there again), or
// by this thread when the list is full.
fn raster_screen(t: ScreenTri, element: u32) {
    if (!t.visible) {
        return;
    }
    if (is_small(t)) {
        raster_small(t, element);
        return;
    }
#ifdef RASTER_IDS
    if (big_list_overflowed()) {
        raster_big_rect(t, t.lo, t.hi, element);
    }
#else
    if (!store_big(t, element)) {
        raster_big_rect(t, t.lo, t.hi, element);
    }
#endif
}

// Sutherland-Hodgman against the near plane and the guard band, then a fan of the polygon.
fn clip_and_raster(c0: vec4<f32>, c1: vec4<f32>, c2: vec4<f32>, flags: u32, element: u32) {
    let size = vec2<u32>(raster_params.width, raster_params.height);
    let g = guard_factor(size);
    var poly = array<vec4<f32>, 9>(c0, c1, c2, c0, c0, c0, c0, c0, c0);
    var n = 3u;
    for (var k = 0u; k < 5u; k++) {
        var out = array<vec4<f32>, 9>(c0, c0, c0, c0, c0, c0, c0, c0, c0);
        var m = 0u;
        for (var i = 0u; i < n; i++) {
            let a = poly[i];
            let b = poly[(i + 1u) % n];
            let da = plane_distance(k, a, g);
            let db = plane_distance(k, b, g);
            if (da >= 0.0) {
                out[m] = a;
                m++;
            }
            if ((da >= 0.0) != (db >= 0.0)) {
                out[m] = mix(a, b, da / (da - db));
                m++;
            }
        }
        poly = out;
        n = m;
        if (n < 3u) {
            return;
        }
    }
    for (var i = 1u; i + 1u < n; i++) {
        raster_screen(setup_triangle(poly[0], poly[i], poly[i + 1u], flags, size), element);
    }
}

// Only the position of a pooled vertex (12 of its 64 bytes).
fn vertex_position(i: u32) -> vec3<f32> {
    return vec3<f32>(vertices[i].px, vertices[i].py, vertices[i].pz);
}

// --- entry points -----------------------------------------------------------------------------------
@compute @workgroup_size(16, 16, 1)
fn clear(@builtin(global_invocation_id) gid: vec3<u32>) {
    if (all(gid.xy == vec2<u32>(0u))) {
        atomicStore(&counters.big, 0u);
        atomicStore(&counters.tiles, 0u);
    }
    if (gid.x >= raster_params.width || gid.y >= raster_params.height) {
        return;
    }
    let i = gid.y * raster_params.width + gid.x;
#ifdef RASTER_ATOMIC64
    atomicStore(&vis64[i], 0lu);
#else
    atomicStore(&vis32[depth_word(i)], 0u);
#ifndef DEPTH_ONLY
    atomicStore(&vis32[2u * i], 0u);
#endif
#endif
}

@compute @workgroup_size(64, 1, 1)
fn triangles(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) groups: vec3<u32>) {
    let element = gid.x + gid.y * groups.x * 64u;
    if (element >= raster_params.element_count) {
        return;
    }
    let b = raster_batches[find_batch(element)];
    let local = element - b.element_offset;
    let instance = local / b.triangle_count;
    let triangle = b.first_triangle + (local - instance * b.triangle_count);
    let d = draws[b.first_draw + instance];
    let c0 = clip_position(d, vertex_position(indices[3u * triangle] + d.base_vertex));
    let c1 = clip_position(d, vertex_position(indices[3u * triangle + 1u] + d.base_vertex));
    let c2 = clip_position(d, vertex_position(indices[3u * triangle + 2u] + d.base_vertex));
    if ((outcode(c0) & outcode(c1) & outcode(c2)) != 0u) {
        return;  // outside the view volume
    }
    let size = vec2<u32>(raster_params.width, raster_params.height);
    let g = guard_factor(size);
    if (inside_clip(c0, g) && inside_clip(c1, g) && inside_clip(c2, g)) {
        raster_screen(setup_triangle(c0, c1, c2, b.flags, size), element);
    } else {
        clip_and_raster(c0, c1, c2, b.flags, element);
    }
}

// Indirect dispatch sizes: one workgroup per big triangle, then per tile job (2D past 65,535).
fn dispatch_size(n: u32, offset: u32) {
    let x = min(n, 65535u);
    dispatch_args[offset] = x;
    dispatch_args[offset + 1u] = select(1u, (n + 65534u) / 65535u, n > 0u);
    dispatch_args[offset + 2u] = 1u;
}

@compute @workgroup_size(1, 1, 1)
fn big_args() {
    dispatch_size(min(atomicLoad(&counters.big), raster_params.big_capacity), 0u);
}

@compute @workgroup_size(1, 1, 1)
fn tile_args() {
    dispatch_size(min(atomicLoad(&counters.tiles), raster_params.tile_capacity), 4u);
}

@compute @workgroup_size(64, 1, 1)
fn bin(@builtin(workgroup_id) wg: vec3<u32>, @builtin(num_workgroups) groups: vec3<u32>,
       @builtin(local_invocation_index) lane: u32) {
    let index = wg.x + wg.y * groups.x;
    if (index >= min(atomicLoad(&counters.big), raster_params.big_capacity)) {
        return;
    }
    let r = big_tris[index];
    let t = big_tri(r);
    let t0 = t.lo / TILE;
    let t1 = t.hi / TILE;
    let nx = u32(t1.x - t0.x + 1);
    let count = nx * u32(t1.y - t0.y + 1);
#ifdef RASTER_IDS
    let redo = atomicLoad(&counters.tiles) > raster_params.tile_capacity;
#endif
    for (var k = lane; k < count; k += 64u) {
        let tile = t0 + vec2<i32>(i32(k % nx), i32(k / nx));
        let lo = max(tile * TILE, t.lo);
        let hi = min(tile * TILE + vec2<i32>(TILE - 1), t.hi);
        if (!rect_may_overlap(t, lo, hi)) {
            continue;
        }
#ifdef RASTER_IDS
        if (redo) {
            raster_big_rect(t, lo, hi, r.element);
        }
#else
        let slot = atomicAdd(&counters.tiles, 1u);
        if (slot < raster_params.tile_capacity) {
            tile_jobs[slot] = vec2<u32>(index, u32(tile.x) | (u32(tile.y) << 16u));
        } else {
            raster_big_rect(t, lo, hi, r.element);
        }
#endif
    }
}

@compute @workgroup_size(16, 16, 1)
fn tiles(@builtin(workgroup_id) wg: vec3<u32>, @builtin(num_workgroups) groups: vec3<u32>,
         @builtin(local_invocation_id) lid: vec3<u32>) {
    let index = wg.x + wg.y * groups.x;
    if (index >= min(atomicLoad(&counters.tiles), raster_params.tile_capacity)) {
        return;
    }
    let job = tile_jobs[index];
    let r = big_tris[job.x];
    let t = big_tri(r);
    let p = vec2<i32>(i32(job.y & 0xFFFFu), i32(job.y >> 16u)) * TILE + vec2<i32>(lid.xy);
    if (any(p < t.lo) || any(p > t.hi)) {
        return;
    }
    raster_big_pixel(t, p.x, p.y, r.element);
}
