// Display transforms shared by the tonemap and debug-view passes.

// Exact sRGB transfer functions (IEC 61966-2-1).
fn linear_to_srgb(c: vec3<f32>) -> vec3<f32> {
    let x = clamp(c, vec3<f32>(0.0), vec3<f32>(1.0));
    let lo = x * 12.92;
    let hi = 1.055 * pow(x, vec3<f32>(1.0 / 2.4)) - vec3<f32>(0.055);
    return select(hi, lo, x <= vec3<f32>(0.0031308));
}

fn srgb_to_linear(c: vec3<f32>) -> vec3<f32> {
    let x = clamp(c, vec3<f32>(0.0), vec3<f32>(1.0));
    let lo = x / 12.92;
    let hi = pow((x + vec3<f32>(0.055)) / 1.055, vec3<f32>(2.4));
    return select(hi, lo, x <= vec3<f32>(0.04045));
}

// ACES filmic, Stephen Hill's fit of the RRT+ODT (the Khronos Sample Viewer's "ACES Hill").
fn tonemap_aces_hill(c: vec3<f32>) -> vec3<f32> {
    let input_m = mat3x3<f32>(   // columns of the sRGB -> RRT-input matrix
        vec3<f32>(0.59719, 0.07600, 0.02840),
        vec3<f32>(0.35458, 0.90834, 0.13383),
        vec3<f32>(0.04823, 0.01566, 0.83777));
    let output_m = mat3x3<f32>(  // columns of the ODT-output -> sRGB matrix
        vec3<f32>(1.60475, -0.10208, -0.00327),
        vec3<f32>(-0.53108, 1.10813, -0.07276),
        vec3<f32>(-0.07367, -0.00605, 1.07602));
    let v = input_m * c;
    let a = v * (v + vec3<f32>(0.0245786)) - vec3<f32>(0.000090537);
    let b = v * (0.983729 * v + vec3<f32>(0.4329510)) + vec3<f32>(0.238081);
    return clamp(output_m * (a / b), vec3<f32>(0.0), vec3<f32>(1.0));
}

// Khronos PBR Neutral (https://github.com/KhronosGroup/ToneMapping, PBR_Neutral spec).
fn tonemap_pbr_neutral(color: vec3<f32>) -> vec3<f32> {
    let start_compression = 0.8 - 0.04;
    let desaturation = 0.15;
    var c = color;
    let x = min(c.r, min(c.g, c.b));
    let offset = select(0.04, x - 6.25 * x * x, x < 0.08);
    c = c - vec3<f32>(offset);
    let peak = max(c.r, max(c.g, c.b));
    if (peak < start_compression) {
        return c;
    }
    let d = 1.0 - start_compression;
    let new_peak = 1.0 - d * d / (peak + d - start_compression);
    c = c * (new_peak / peak);
    let g = 1.0 - 1.0 / (desaturation * (peak - new_peak) + 1.0);
    return mix(c, vec3<f32>(new_peak), g);
}

// Pre-exposed HDR radiance (radiance x 2^EV: the lighting applied the exposure, gpu_structs.py Frame)
// -> display-linear [0, 1] with the chosen operator. Its input is clamped to 65504 first (the HDR target
// holds up to 1e36 with rgba32float), so every operator is evaluated far from float32 overflow whatever
// the exposure (ACES's v * v at 2^126 would be Inf / Inf = NaN).
fn tonemap(exposed: vec3<f32>, op: u32) -> vec3<f32> {
    let c = clamp(exposed, vec3<f32>(0.0), vec3<f32>(65504.0));
    switch op {
        case TONEMAP_REINHARD: { return c / (vec3<f32>(1.0) + c); }
        case TONEMAP_ACES: { return tonemap_aces_hill(c); }
        case TONEMAP_NEUTRAL: { return clamp(tonemap_pbr_neutral(c), vec3<f32>(0.0), vec3<f32>(1.0)); }
        default: { return clamp(c, vec3<f32>(0.0), vec3<f32>(1.0)); }
    }
}

// The value to write to the output target: sRGB targets encode in hardware, others need it here.
fn encode_output(display_linear: vec3<f32>) -> vec3<f32> {
#ifdef MANUAL_SRGB
    return linear_to_srgb(display_linear);
#else
    return display_linear;
#endif
}

// Raw data (normals, roughness...) shown as-is in the 8-bit image, whatever the target's encoding.
fn encode_data(v: vec3<f32>) -> vec3<f32> {
#ifdef MANUAL_SRGB
    return clamp(v, vec3<f32>(0.0), vec3<f32>(1.0));
#else
    return srgb_to_linear(v);
#endif
}
