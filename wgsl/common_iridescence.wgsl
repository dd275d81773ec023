// KHR_materials_iridescence: thin-film Fresnel of Belcour & Barla, "A Practical Extension to Microfacet
// Theory for the Modeling of Varying Iridescence" (2017), as the extension's reference implementation:
// Airy summation of the first two orders with the spectral sensitivity approximated by Gaussians in XYZ,
// converted to linear Rec.709. Input: outside ior, film ior, cos of the incidence angle, film thickness
// (nm), the base layer's F0. Used by common_brdf_ext.wgsl under IRIDESCENCE.

fn sq3(v: vec3<f32>) -> vec3<f32> {
    return v * v;
}

fn ior_to_f0(transmitted: vec3<f32>, incident: f32) -> vec3<f32> {
    return sq3((transmitted - vec3<f32>(incident)) / (transmitted + vec3<f32>(incident)));
}

fn f0_to_ior(f0: vec3<f32>) -> vec3<f32> {
    let s = sqrt(f0);
    return (vec3<f32>(1.0) + s) / (vec3<f32>(1.0) - s);
}

// Spectral sensitivity (the paper's Gaussian fit of the CIE XYZ curves), evaluated in Fourier space.
fn eval_sensitivity(opd: f32, shift: vec3<f32>) -> vec3<f32> {
    let phase = 2.0 * PI * opd * 1.0e-9;
    let val = vec3<f32>(5.4856e-13, 4.4201e-13, 5.2481e-13);
    let pos = vec3<f32>(1.6810e+06, 1.7953e+06, 2.2084e+06);
    let var_ = vec3<f32>(4.3278e+09, 9.3046e+09, 6.6121e+09);
    var xyz = val * sqrt(2.0 * PI * var_) * cos(pos * phase + shift) * exp(-(phase * phase) * var_);
    xyz.x = xyz.x + 9.7470e-14 * sqrt(2.0 * PI * 4.5282e+09) * cos(2.2399e+06 * phase + shift.x)
        * exp(-4.5282e+09 * phase * phase);
    xyz = xyz / 1.0685e-7;
    let xyz_to_rec709 = mat3x3<f32>(3.2404542, -0.9692660, 0.0556434, -1.5371385, 1.8760108, -0.2040259,
                                    -0.4985314, 0.0415560, 1.0572252);
    return xyz_to_rec709 * xyz;
}

fn eval_iridescence(outside_ior: f32, film_ior: f32, cos1: f32, thickness: f32, base_f0: vec3<f32>) -> vec3<f32> {
    // the film fades in over its first 30 nm (a zero-thickness film is no film)
    let ior2 = mix(outside_ior, film_ior, smoothstep(0.0, 0.03, thickness));
    let sin2_sq = (outside_ior / ior2) * (outside_ior / ior2) * (1.0 - cos1 * cos1);
    let cos2_sq = 1.0 - sin2_sq;
    if (cos2_sq < 0.0) {
        return vec3<f32>(1.0);  // total internal reflection
    }
    let cos2 = sqrt(cos2_sq);
    let r0 = ior_to_f0(vec3<f32>(ior2), outside_ior).x;
    let r12 = f_schlick(vec3<f32>(r0), cos1).x;
    let t121 = 1.0 - r12;
    let phi12 = select(0.0, PI, ior2 < outside_ior);
    let phi21 = PI - phi12;
    let base_ior = f0_to_ior(clamp(base_f0, vec3<f32>(0.0), vec3<f32>(0.9999)));
    let r1 = ior_to_f0(base_ior, ior2);
    let r23 = f_schlick(r1, cos2);
    let phi23 = select(vec3<f32>(0.0), vec3<f32>(PI), base_ior < vec3<f32>(ior2));
    let opd = 2.0 * ior2 * thickness * cos2;
    let phi = vec3<f32>(phi21) + phi23;
    let r123 = clamp(r12 * r23, vec3<f32>(1e-5), vec3<f32>(0.9999));
    let rr = sqrt(r123);
    let rs = t121 * t121 * r23 / (vec3<f32>(1.0) - r123);
    var i = vec3<f32>(r12) + rs;
    var cm = rs - vec3<f32>(t121);
    for (var m = 1; m <= 2; m = m + 1) {
        cm = cm * rr;
        i = i + cm * 2.0 * eval_sensitivity(f32(m) * opd, f32(m) * phi);
    }
    return max(i, vec3<f32>(0.0));
}
