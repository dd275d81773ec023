// The BRDF lookup table (benzin/render/brdf_lut.py: how it is computed): the one module that samples it.
// Bindings `brdf_lut` (rgba16float) and `lut_sampler` (bilinear, clamp) come from the including layout.
// Indexed (u = N.V, v = perceptual roughness) like the Khronos Sample Viewer's tables.

// Split-sum DFG of GGX: (A, B) with f0 * A + f90 * B the directional albedo of the specular lobe.
fn brdf_lut_ggx(n_dot_v: f32, roughness: f32) -> vec2<f32> {
    let uv = clamp(vec2<f32>(n_dot_v, roughness), vec2<f32>(0.0), vec2<f32>(1.0));
    return textureSampleLevel(brdf_lut, lut_sampler, uv, 0.0).rg;
}

// Directional albedo of the Charlie sheen lobe (sheen colour 1): the sheen IBL's DFG term and the
// KHR_materials_sheen albedo scaling 1 - max(sheenColor) E(N.V).
fn brdf_lut_sheen(n_dot_v: f32, sheen_roughness: f32) -> f32 {
    let uv = clamp(vec2<f32>(n_dot_v, sheen_roughness), vec2<f32>(0.0), vec2<f32>(1.0));
    return textureSampleLevel(brdf_lut, lut_sampler, uv, 0.0).b;
}
