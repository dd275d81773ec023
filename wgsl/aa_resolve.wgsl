// SSAA resolve: the supersampled linear HDR -> the output-sized HDR, before the tonemap (passes/antialias.py).
// Each output pixel is the normalised, separable Blackman-Harris-weighted mean of the source samples whose
// centres lie within RESOLVE_RADIUS output pixels of its centre. The source/output size ratio is read from the
// textures, so any supersampling factor (and render_scale) works; weights sum to 1 per pixel, so the image's
// borders (fewer samples) need no special case. The 4-term window (Harris 1978, "On the use of windows for
// harmonic analysis with the discrete Fourier transform"): a0 - a1 cos 2pi t + a2 cos 4pi t - a3 cos 6pi t.
#include "gen_layout_aa_resolve.wgsl"

const PI: f32 = 3.14159265358979;

// Window value at d output pixels from the centre (0 outside the radius).
fn blackman_harris(d: f32) -> f32 {
    let t = clamp(0.5 + 0.5 * d / RESOLVE_RADIUS, 0.0, 1.0);
    return 0.35875 - 0.48829 * cos(2.0 * PI * t) + 0.14128 * cos(4.0 * PI * t) - 0.01168 * cos(6.0 * PI * t);
}

@compute @workgroup_size(8, 8, 1)
fn main(@builtin(global_invocation_id) gid: vec3<u32>) {
    let out_size = textureDimensions(hdr_out);
    if (gid.x >= out_size.x || gid.y >= out_size.y) {
        return;
    }
    let src_size = vec2<i32>(textureDimensions(hdr_samples, 0));
    let scale = vec2<f32>(src_size) / vec2<f32>(out_size);  // source pixels per output pixel
    let centre = (vec2<f32>(gid.xy) + vec2<f32>(0.5)) * scale;  // in source pixels
    let reach = RESOLVE_RADIUS * scale;
    // source pixel j's centre j + 0.5 strictly inside (centre - reach, centre + reach)
    let lo = max(vec2<i32>(floor(centre - reach - vec2<f32>(0.5))) + vec2<i32>(1), vec2<i32>(0));
    let hi = min(vec2<i32>(ceil(centre + reach - vec2<f32>(0.5))) - vec2<i32>(1), src_size - vec2<i32>(1));
    var sum = vec4<f32>(0.0);
    var weight = 0.0;
    for (var y = lo.y; y <= hi.y; y++) {
        let wy = blackman_harris((f32(y) + 0.5 - centre.y) / scale.y);
        for (var x = lo.x; x <= hi.x; x++) {
            let w = wy * blackman_harris((f32(x) + 0.5 - centre.x) / scale.x);
            sum += w * textureLoad(hdr_samples, vec2<i32>(x, y), 0);
            weight += w;
        }
    }
    textureStore(hdr_out, vec2<i32>(gid.xy), sum / max(weight, 1e-20));
}
