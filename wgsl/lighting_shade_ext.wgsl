// The environment's radiance for the extension lobes (shade_ibl_ext in common_brdf_ext.wgsl), scaled by
// the environment intensity; without an environment only the transmission's refracted light remains
// (as in the reference renderer, whose transmission block runs without IBL too).
// Sheen is lit from the Charlie-prefiltered sheen cube along the reflection, as the reference renderer
// (env_sheen, SHEEN_ENV: environment/sheen_cube.py; mip m = sheen roughness m / (mips - 1)).
fn ibl_ext_terms(s: Surface, v: vec3<f32>) -> vec3<f32> {
    var irradiance = vec3<f32>(0.0);
    var specular = vec3<f32>(0.0);
    var coat = vec3<f32>(0.0);
    var sheen = vec3<f32>(0.0);
    var irradiance_back = vec3<f32>(0.0);
#ifdef ENV
    var sh: array<vec4<f32>, 9>;
    sh[0] = env_sh.c0; sh[1] = env_sh.c1; sh[2] = env_sh.c2; sh[3] = env_sh.c3; sh[4] = env_sh.c4;
    sh[5] = env_sh.c5; sh[6] = env_sh.c6; sh[7] = env_sh.c7; sh[8] = env_sh.c8;
    let k = frame.env_intensity;
    irradiance = ibl_irradiance_sh(s.normal, sh) * k;
#ifdef DIFFUSE_TRANSMISSION
    irradiance_back = ibl_irradiance_sh(-s.normal, sh) * k;
#endif
#ifdef ANISOTROPY
    let r = aniso_reflect(s, v);  // the bent normal's reflection (common_brdf_ext.wgsl)
#else
    let r = reflect(-v, s.normal);
#endif
    specular = ibl_specular(env_cube, env_sampler, r, s.roughness, frame.env_mips) * k;
#ifdef CLEARCOAT
    let cn = s.ext.clearcoat_normal;
    coat = ibl_specular(env_cube, env_sampler, reflect(-v, cn), s.ext.clearcoat_roughness, frame.env_mips) * k;
#endif
#ifdef SHEEN
    // (env_sheen exists under SHEEN_ENV, which every pass sets with ENV + SHEEN: a pass without its sheen=
    // argument fails to compile here, loudly, rather than shading sheen from another cube)
    let sheen_mips = f32(textureNumLevels(env_sheen));
    sheen = ibl_specular(env_sheen, env_sampler, reflect(-v, s.normal), s.ext.sheen_roughness, sheen_mips) * k;
#endif
#endif
    return shade_ibl_ext(s, v, irradiance, specular, coat, sheen, irradiance_back);
}
