// Fixed-point triangle coverage as the hardware does it (Vulkan / D3D rules): vertices snapped to
// 1/256 pixel (8 sub-pixel bits, what NVIDIA and llvmpipe report), pixel centres at half-integers,
// the top-left fill rule, and depth interpolated linearly in screen space (z/w is affine there, so
// this is the perspective-correct depth a depth buffer holds). Everything is exact integer
// arithmetic: small triangles (relative coordinates < 2^15) in i32; big ones in "wide" 48-bit
// numbers (hi * 2^24 + lo, lo in [0, 2^24)) since an edge function of coordinates up to 2^23
// needs 47 bits and neither WGSL core nor OpenGL has 64-bit integers.

const SUB: i32 = 256;                 // sub-pixel steps per pixel (8 bits)
const HALF: i32 = 128;                // a pixel centre, in sub-pixel steps
const GUARD_PX: f32 = 16384.0;        // guard band beyond the target: vertices stay below 2^23 steps
const TILE: i32 = 16;                 // big triangles are rasterized in 16x16-pixel tiles
const SMALL_SIDE: i32 = 32 * 256;     // a small triangle's box is at most 32 pixels a side ...
const SMALL_PIXELS: i32 = 64;         // ... and covers at most 64 pixel centres
const BIG_LIST_FULL: u32 = 0xFFFFFFFFu;

// --- wide integers --------------------------------------------------------------------------
// a * b exactly, for |a|, |b| < 2^24.
fn wmul(a: i32, b: i32) -> vec2<i32> {
    let a1 = a >> 12u;
    let a0 = a & 0xFFF;
    let b1 = b >> 12u;
    let b0 = b & 0xFFF;
    let mid = a1 * b0 + a0 * b1;
    let lo = a0 * b0 + ((mid & 0xFFF) << 12u);
    let hi = a1 * b1 + (mid >> 12u) + (lo >> 24u);
    return vec2<i32>(hi, lo & 0xFFFFFF);
}

fn wsub(x: vec2<i32>, y: vec2<i32>) -> vec2<i32> {
    let lo = x.y - y.y;
    return vec2<i32>(x.x - y.x + (lo >> 24u), lo & 0xFFFFFF);
}

// x > 0, or x >= 0 where the edge is top-left.
fn winside(x: vec2<i32>, top_left: bool) -> bool {
    return select(x.x > 0 || (x.x == 0 && x.y > 0), x.x >= 0, top_left);
}

// --- edges ------------------------------------------------------------------------------------
// For an edge a -> b of a triangle with positive area in framebuffer coordinates (y down), the
// inside is E(p) = (b - a) x (p - a) > 0. Top edge: horizontal, walking right; left edge: walking up.
fn top_left(a: vec2<i32>, b: vec2<i32>) -> bool {
    return (a.y == b.y && b.x > a.x) || b.y < a.y;
}

fn edge_wide(a: vec2<i32>, b: vec2<i32>, p: vec2<i32>) -> vec2<i32> {
    return wsub(wmul(b.x - a.x, p.y - a.y), wmul(b.y - a.y, p.x - a.x));
}

// --- setup -------------------------------------------------------------------------------------
// A triangle in fixed-point framebuffer coordinates, oriented to positive area, with its pixel box
// (inclusive, clamped to the target) and its depth plane: depth = z0 + dz . (p - p0), p in pixels,
// set up from the unsnapped framebuffer positions (as the hardware interpolates attributes).
struct ScreenTri {
    v0: vec2<i32>,
    v1: vec2<i32>,
    v2: vec2<i32>,
    p0: vec2<f32>,
    z0: f32,
    dz: vec2<f32>,
    lo: vec2<i32>,
    hi: vec2<i32>,
    visible: bool,
};

// Framebuffer position (pixels, y down) of a clip-space point with w > 0 inside the guard band.
fn framebuffer(c: vec4<f32>, size: vec2<f32>) -> vec2<f32> {
    let ndc = c.xy / c.w;
    return vec2<f32>((ndc.x * 0.5 + 0.5) * size.x, (0.5 - ndc.y * 0.5) * size.y);
}

fn snap(p: vec2<f32>) -> vec2<i32> {
    return vec2<i32>(round(p * f32(SUB)));
}

// Snap, cull back faces (front = counter-clockwise in NDC, clockwise when ``mirrored``; both sides
// when ``two_sided``) and zero-area / zero-coverage triangles, orient to positive area, find the box.
fn setup_triangle(c0: vec4<f32>, c1: vec4<f32>, c2: vec4<f32>, flags: u32, size: vec2<u32>) -> ScreenTri {
    var t: ScreenTri;
    t.visible = false;
    let fs = vec2<f32>(size);
    let f0 = framebuffer(c0, fs);
    var f1 = framebuffer(c1, fs);
    var f2 = framebuffer(c2, fs);
    let a = snap(f0);
    var b = snap(f1);
    var c = snap(f2);
    let area = wsub(wmul(b.x - a.x, c.y - a.y), wmul(c.x - a.x, b.y - a.y));
    if (area.x == 0 && area.y == 0) {
        return t;  // degenerate after snapping: the hardware draws nothing either
    }
    let negative = area.x < 0;  // y down: counter-clockwise in NDC
    let front = negative != ((flags & RASTER_MIRRORED) != 0u);
    if (!front && (flags & RASTER_TWO_SIDED) == 0u) {
        return t;
    }
    var z = vec3<f32>(c0.z / c0.w, c1.z / c1.w, c2.z / c2.w);
    if (negative) {
        let s = b;
        b = c;
        c = s;
        let sf = f1;
        f1 = f2;
        f2 = sf;
        z = z.xzy;
    }
    let mn = min(min(a, b), c);
    let mx = max(max(a, b), c);
    // Pixels whose centres lie inside the box: ceil((mn - HALF) / SUB) .. floor((mx - HALF) / SUB).
    let lo = max((mn - vec2<i32>(HALF) + vec2<i32>(SUB - 1)) >> vec2<u32>(8u), vec2<i32>(0));
    let hi = min((mx - vec2<i32>(HALF)) >> vec2<u32>(8u), vec2<i32>(size) - vec2<i32>(1));
    if (any(lo > hi)) {
        return t;  // no pixel centre: zero coverage
    }
    let e1 = f1 - f0;
    let e2 = f2 - f0;
    let det = e1.x * e2.y - e2.x * e1.y;
    let dz1 = z.y - z.x;
    let dz2 = z.z - z.x;
    t.v0 = a;
    t.v1 = b;
    t.v2 = c;
    t.p0 = f0;
    t.z0 = z.x;
    t.dz = select(vec2<f32>(0.0), vec2<f32>(dz1 * e2.y - dz2 * e1.y, dz2 * e1.x - dz1 * e2.x) / det, det != 0.0);
    t.lo = lo;
    t.hi = hi;
    t.visible = true;
    return t;
}

// The depth plane at a pixel's centre.
fn depth_at(t: ScreenTri, x: i32, y: i32) -> f32 {
    let d = vec2<f32>(f32(x) + 0.5, f32(y) + 0.5) - t.p0;
    return t.z0 + t.dz.x * d.x + t.dz.y * d.y;
}

fn is_small(t: ScreenTri) -> bool {
    let mn = min(min(t.v0, t.v1), t.v2);
    let mx = max(max(t.v0, t.v1), t.v2);
    let n = (t.hi - t.lo) + vec2<i32>(1);
    return all(mx - mn <= vec2<i32>(SMALL_SIDE)) && n.x * n.y <= SMALL_PIXELS;
}

// --- clipping -------------------------------------------------------------------------------------
// Signed distance to plane ``k`` of the clip volume the fixed-point setup accepts: the near plane
// (reversed-Z: depth <= 1, z <= w) and the guard band's four sides. The far plane needs no clipping:
// depth is affine in screen space, so testing depth > 0 per pixel is the same thing.
fn plane_distance(k: u32, c: vec4<f32>, g: vec2<f32>) -> f32 {
    switch k {
        case 0u: { return c.w - c.z; }
        case 1u: { return g.x * c.w + c.x; }
        case 2u: { return g.x * c.w - c.x; }
        case 3u: { return g.y * c.w + c.y; }
        default: { return g.y * c.w - c.y; }
    }
}

// Guard-band factor per axis: NDC x in [-g, g] is the target widened by GUARD_PX on each side.
fn guard_factor(size: vec2<u32>) -> vec2<f32> {
    return vec2<f32>(1.0) + 2.0 * GUARD_PX / vec2<f32>(size);
}

fn inside_clip(c: vec4<f32>, g: vec2<f32>) -> bool {
    return c.w > 0.0 && c.z <= c.w && all(abs(c.xy) <= g * c.w);
}

// Outside one of the view volume's planes (x, y in [-w, w], z <= w, z >= 0): a bit each.
fn outcode(c: vec4<f32>) -> u32 {
    var o = 0u;
    o |= select(0u, 1u, c.x < -c.w);
    o |= select(0u, 2u, c.x > c.w);
    o |= select(0u, 4u, c.y < -c.w);
    o |= select(0u, 8u, c.y > c.w);
    o |= select(0u, 16u, c.z > c.w);
    o |= select(0u, 32u, c.z < 0.0);
    return o;
}
