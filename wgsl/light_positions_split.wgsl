// split_positions: float64 light positions (as numpy holds them: two u32 words each, low word first)
// into the Light records' camera-independent hi/lo pair, bit for bit what the CPU writes
// (extraction/light_records.py pack_positions: hi = float32(x), lo = float32(x - hi), both round to nearest
// even). WGSL has no f64, so the split is done on the words: hi keeps the top 23 of the 52 mantissa
// bits (rounded), and x - hi is exactly (the other 29 bits - the rounding's carry) x 2^(e - 52), an
// integer of at most 2^28 in magnitude, converted to f32 in two exact halves whose one addition is
// the correctly rounded result. |x| below 2^-126 gives (+-0, 0) (1e-38 m); |x| below 2^-74 a zero lo
// (ldexp may flush it). Positions are within float32's range here: light_records.py checks or clips.
// Bindings: declared in benzin/render/extraction/light_split.py.
#include "gen_layout_light_positions_split.wgsl"

struct SplitParams {
    first: u32,  // the segment's first light in the light buffer
    count: u32,
    row: u32,  // lights per row of workgroups (dispatches wider than 65,535 workgroups use y)
    _pad: u32,
};

fn split_f64(lo_word: u32, hi_word: u32) -> vec2<f32> {
    let e = i32((hi_word >> 20u) & 0x7FFu) - 1023;
    let sign = hi_word & 0x80000000u;
    if (e < -126) {
        return vec2<f32>(bitcast<f32>(sign), 0.0);  // a signed zero, as float32(-0.0)
    }
    let m23 = ((hi_word & 0xFFFFFu) << 3u) | (lo_word >> 29u);
    let rest = lo_word & 0x1FFFFFFFu;
    let up = rest > 0x10000000u || (rest == 0x10000000u && (m23 & 1u) == 1u);
    // a carry out of the mantissa moves into the exponent, as float rounding does
    let hi = bitcast<f32>(sign | ((u32(e + 127) << 23u) + m23 + select(0u, 1u, up)));
    let diff = i32(rest) - select(0, 0x20000000, up);
    let exact = f32(diff & ~0xFF) + f32(diff & 0xFF);  // two exactly representable parts, one rounding
    let lo = ldexp(exact, e - 52);
    return vec2<f32>(hi, select(lo, -lo, sign != 0u && diff != 0));  // x - hi = +0 when exact
}

@compute @workgroup_size(256, 1, 1)
fn split_positions(@builtin(global_invocation_id) id: vec3<u32>) {
    let i = id.y * params.row + id.x;
    if (i >= params.count) {
        return;
    }
    let r = (params.first + i) * 12u;  // a Light record is 12 words: position_hi, range, position_lo, ...
    for (var k = 0u; k < 3u; k = k + 1u) {
        let s = split_f64(positions[i * 6u + 2u * k], positions[i * 6u + 2u * k + 1u]);
        records[r + k] = bitcast<u32>(s.x);
        records[r + 4u + k] = bitcast<u32>(s.y);
    }
}
