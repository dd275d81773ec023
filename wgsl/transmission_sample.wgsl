// KHR_materials_transmission + _volume (+ _dispersion): the opaque scene behind a transmissive surface,
// refracted through a slab of the material's thickness, as the reference renderer does (screen space):
// the exit point wp + normalize(refract(-v, n, 1 / ior)) * thickness is projected into the lit opaque
// image (transmission_src, mip-mapped), sampled at a blur growing with the roughness, attenuated by
// Beer-Lambert over the path (attenuationColor ^ (d / attenuationDistance)) and weighted by
// (1 - the specular reflectance) x base colour. Thin-walled (thickness 0) looks straight through.
// Blur: the reference picks mip log2(1024) x r' of its 1024^2 copy (r' = roughness x clamp(2 ior - 2, 0, 1)),
// a footprint of 1024^(r' - 1) of the screen; the same footprint here is mip log2(width) + 10 (r' - 1).

fn transmission_uv(exit: vec3<f32>) -> vec2<f32> {
    let clip = view.clip_from_rel * vec4<f32>(exit, 1.0);  // exit: camera-relative, as the fragment position
    let ndc = clip.xy / max(abs(clip.w), 1e-20) * sign(clip.w);
    return vec2<f32>(ndc.x * 0.5 + 0.5, 0.5 - ndc.y * 0.5);
}

fn transmission_fetch(wp: vec3<f32>, ray: vec3<f32>, lod: f32) -> vec3<f32> {
    return textureSampleLevel(transmission_src, lut_sampler, transmission_uv(wp + ray), lod).rgb;
}

fn refracted_radiance(s: Surface, v: vec3<f32>, wp: vec3<f32>) -> vec3<f32> {
    let x = s.ext;
    let n = s.normal;
    let r_ior = s.roughness * clamp(x.ior * 2.0 - 2.0, 0.0, 1.0);
    let width = f32(textureDimensions(transmission_src).x);
    let lod = max(log2(width) + 10.0 * (r_ior - 1.0), 0.0);
    let eta = 1.0 / max(x.ior, 1.0);
    var ray = safe_normalize(refract(-v, n, eta), -v) * x.thickness;
    var light = transmission_fetch(wp, ray, lod);
#ifdef DISPERSION
    // one ior per channel, spread (ior - 1) x 0.025 x dispersion around the ior (Abbe-number model)
    let half_spread = (x.ior - 1.0) * 0.025 * x.dispersion;
    let iors = vec3<f32>(x.ior - half_spread, x.ior, x.ior + half_spread);
    for (var i = 0; i < 3; i = i + 1) {
        let r_i = safe_normalize(refract(-v, n, 1.0 / max(iors[i], 1.0)), -v) * x.thickness;
        light[i] = transmission_fetch(wp, r_i, lod)[i];
        ray = r_i;
    }
#endif
    let attenuated = light * attenuation_ext(x, length(ray));
    let n_dot_v = max(dot(n, v), MIN_DOT);
    let ab = brdf_lut_ggx(n_dot_v, s.roughness);
    let reflectance = x.f0 * ab.x + vec3<f32>(ab.y);
    return (vec3<f32>(1.0) - reflectance) * attenuated * s.base_color;
}
