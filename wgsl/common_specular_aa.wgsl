// Geometric specular anti-aliasing: Tokuyoshi & Kaplanyan, "Improved Geometric Specular Antialiasing"
// (I3D 2019; its deferred form in JCGT 2021). A pixel integrates the BRDF over the normals its footprint
// covers; a highlight narrower than that (low roughness on a curved surface) is sampled at one normal and
// becomes a firefly with several times its energy, or nothing. The filter widens the GGX lobe by the
// variance of the normal over a Gaussian pixel filter of variance SIGMA2 = 1/(2 pi) (the unit pixel's
// area), estimated from the normal's screen-space derivatives and clamped to KAPPA:
//   alpha^2' = clamp(alpha^2 + min(2 SIGMA2 (|dn/dx|^2 + |dn/dy|^2), KAPPA), 0, 1)
// `variance` is Frame.specular_aa_variance: SIGMA2 when RenderSettings.specular_aa is on, 0 off. The
// derivatives are the interpolated vertex normal's (as Unity HDRP's GeometricNormalFiltering): the raster
// path takes them from dpdx/dpdy, the visibility resolve from the neighbouring pixels' barycentrics, so
// both paths filter alike (a normal map's detail would need its own, texture-space, filtering).
const SPECULAR_AA_KAPPA: f32 = 0.18;

// Perceptual roughness in, perceptual roughness out (the G-buffer stores it; alpha = roughness^2).
fn specular_aa_roughness(roughness: f32, dn_dx: vec3<f32>, dn_dy: vec3<f32>, variance: f32) -> f32 {
    let kernel = 2.0 * variance * (dot(dn_dx, dn_dx) + dot(dn_dy, dn_dy));
    let widen = min(select(0.0, kernel, kernel == kernel), SPECULAR_AA_KAPPA);  // NaN derivatives: none
    let a = roughness * roughness;
    let a2 = clamp(a * a + widen, 0.0, 1.0);
    return select(roughness, sqrt(sqrt(a2)), widen > 0.0);
}
