// FXAA on the tonemapped image (passes/antialias.py): the algorithm of Lottes, "FXAA" (NVIDIA white paper,
// 2009) and FXAA 3.11's quality preset: a local luma contrast test, the edge's orientation from a 3x3
// second-derivative estimate, a search along the edge for its two ends, and a sub-pixel shift of the lookup
// across the edge (bilinear), so the pixel takes the share of its neighbour that the edge's slope implies.
// Luma is taken from the sRGB-encoded values, as FXAA's thresholds are meant for (perceptual units).
// FXAA_CS: compute variant writing an rgba8unorm storage texture; DECODE_SRGB: the fragment target is
// an sRGB format (it encodes again on write).
#include "gen_layout_aa_fxaa.wgsl"

const EDGE_THRESHOLD: f32 = 0.125;      // skip pixels whose local contrast is below this share of the max luma
const EDGE_THRESHOLD_MIN: f32 = 0.0312; // ... or below this absolute contrast (dark noise)
const SUBPIXEL: f32 = 0.75;             // strength of the sub-pixel (single-pixel feature) blend
const STEPS: i32 = 10;

fn luma(c: vec4<f32>) -> f32 {
    return dot(c.rgb, vec3<f32>(0.299, 0.587, 0.114));
}

fn at(uv: vec2<f32>) -> vec4<f32> {
    return textureSampleLevel(ldr, ldr_sampler, uv, 0.0);
}

// Search step lengths (in pixels) of the quality preset: fine near the pixel, coarser further out.
fn step_length(i: i32) -> f32 {
    if (i < 5) {
        return 1.0;
    }
    if (i == 5) {
        return 1.5;
    }
    if (i < 9) {
        return 2.0;
    }
    return 4.0;
}

fn fxaa(pixel: vec2<f32>, size: vec2<f32>) -> vec4<f32> {
    let rcp = 1.0 / size;
    let uv = pixel * rcp;
    let centre = at(uv);
    let m = luma(centre);
    let n = luma(at(uv + vec2<f32>(0.0, -rcp.y)));
    let s = luma(at(uv + vec2<f32>(0.0, rcp.y)));
    let e = luma(at(uv + vec2<f32>(rcp.x, 0.0)));
    let w = luma(at(uv + vec2<f32>(-rcp.x, 0.0)));
    let lmax = max(m, max(max(n, s), max(e, w)));
    let lmin = min(m, min(min(n, s), min(e, w)));
    let range = lmax - lmin;
    if (range < max(EDGE_THRESHOLD_MIN, lmax * EDGE_THRESHOLD)) {
        return centre;
    }
    let nw = luma(at(uv - rcp));
    let se = luma(at(uv + rcp));
    let ne = luma(at(uv + vec2<f32>(rcp.x, -rcp.y)));
    let sw = luma(at(uv + vec2<f32>(-rcp.x, rcp.y)));
    // sub-pixel aliasing: how far the centre stands out of its 3x3 neighbourhood's (weighted) mean
    let mean = (2.0 * (n + s + e + w) + nw + ne + sw + se) / 12.0;
    let sub_t = smoothstep(0.0, 1.0, clamp(abs(mean - m) / range, 0.0, 1.0));
    let sub = sub_t * sub_t * SUBPIXEL;
    // orientation: a horizontal edge has its luma changing along y
    let horz = abs(nw + ne - 2.0 * n) + 2.0 * abs(w + e - 2.0 * m) + abs(sw + se - 2.0 * s);
    let vert = abs(nw + sw - 2.0 * w) + 2.0 * abs(n + s - 2.0 * m) + abs(ne + se - 2.0 * e);
    let is_horz = horz >= vert;
    let l1 = select(w, n, is_horz);  // the neighbours across the edge: before ...
    let l2 = select(e, s, is_horz);  // ... and after the centre
    let g1 = abs(l1 - m);
    let g2 = abs(l2 - m);
    let first = g1 >= g2;  // the edge lies on the side of the steeper gradient
    let g_scaled = 0.25 * max(g1, g2);
    var across = select(rcp.x, rcp.y, is_horz);
    if (first) {
        across = -across;
    }
    let local_mean = select(0.5 * (l2 + m), 0.5 * (l1 + m), first);
    let across_dir = select(vec2<f32>(1.0, 0.0), vec2<f32>(0.0, 1.0), is_horz);
    let along = select(vec2<f32>(0.0, rcp.y), vec2<f32>(rcp.x, 0.0), is_horz);
    let uv_edge = uv + across_dir * (0.5 * across);  // on the edge between the two pixels
    // walk both ways along the edge until the luma leaves the edge's mean by a quarter of its step
    var uv1 = uv_edge - along;
    var uv2 = uv_edge + along;
    var e1 = luma(at(uv1)) - local_mean;
    var e2 = luma(at(uv2)) - local_mean;
    var done1 = abs(e1) >= g_scaled;
    var done2 = abs(e2) >= g_scaled;
    for (var i = 1; i < STEPS && !(done1 && done2); i++) {
        if (!done1) {
            uv1 -= along * step_length(i);
            e1 = luma(at(uv1)) - local_mean;
            done1 = abs(e1) >= g_scaled;
        }
        if (!done2) {
            uv2 += along * step_length(i);
            e2 = luma(at(uv2)) - local_mean;
            done2 = abs(e2) >= g_scaled;
        }
    }
    let d1 = select(uv.y - uv1.y, uv.x - uv1.x, is_horz);
    let d2 = select(uv2.y - uv.y, uv2.x - uv.x, is_horz);
    let nearer_first = d1 < d2;
    let d = min(d1, d2);
    let edge_offset = 0.5 - d / (d1 + d2);
    // shift only when the nearer end's luma moves the way the centre's does (the edge ends towards it)
    let e_near = select(e2, e1, nearer_first);
    let good = (e_near < 0.0) != (m < local_mean);
    let offset = max(select(0.0, edge_offset, good), sub);
    return at(uv + across_dir * (offset * across));
}

#ifdef FXAA_CS
@compute @workgroup_size(16, 16, 1)
fn main(@builtin(global_invocation_id) gid: vec3<u32>) {
    let size = textureDimensions(fxaa_out);
    if (gid.x >= size.x || gid.y >= size.y) {
        return;
    }
    let c = fxaa(vec2<f32>(gid.xy) + vec2<f32>(0.5), vec2<f32>(size));
    textureStore(fxaa_out, vec2<i32>(gid.xy), c);
}
#else
#include "common_fullscreen.wgsl"
#include "common_output.wgsl"

@fragment
fn fs_main(@builtin(position) pos: vec4<f32>) -> @location(0) vec4<f32> {
    let c = fxaa(pos.xy, vec2<f32>(textureDimensions(ldr, 0)));
#ifdef DECODE_SRGB
    return vec4<f32>(srgb_to_linear(c.rgb), c.a);
#else
    return c;
#endif
}
#endif
