// Image-based lighting helpers shared by the environment build, the sky and the lighting shader.
// Declares no bindings: textures and samplers come in as parameters so any shader can #include it.
//
// Conventions (docs/environment.md): world is right-handed, +Y up, the camera looks down -Z.
//   equirect:  u = 0.5 + atan2(d.x, -d.z) / (2*pi)   (u = 0.5 is -Z, u = 0.75 is +X)
//              v = acos(d.y) / pi                     (v = 0 is +Y, the top row of the image)
//   cube:      WebGPU/Vulkan/D3D faces +X, -X, +Y, -Y, +Z, -Z (layers 0..5), s right, t down.

const IBL_PI: f32 = 3.14159265358979;
const IBL_F16_MAX: f32 = 65000.0;  // just under f16's 65504, so HDR overflow never becomes Inf

// Direction of a point on a cube face. `uv` in [0,1]^2 with uv.y down (texel row 0 at the top).
// Inverse of the WebGPU face selection table (same as the OpenGL/Vulkan spec's sc/tc table).
fn ibl_cube_dir(face: u32, uv: vec2<f32>) -> vec3<f32> {
    let s = uv.x * 2.0 - 1.0;
    let t = uv.y * 2.0 - 1.0;
    switch face {
        case 0u: { return vec3<f32>(1.0, -t, -s); }
        case 1u: { return vec3<f32>(-1.0, -t, s); }
        case 2u: { return vec3<f32>(s, 1.0, t); }
        case 3u: { return vec3<f32>(s, -1.0, -t); }
        case 4u: { return vec3<f32>(s, -t, 1.0); }
        default: { return vec3<f32>(-s, -t, -1.0); }
    }
}

// Equirect texture coordinate of a unit direction (see the header).
fn ibl_equirect_uv(d: vec3<f32>) -> vec2<f32> {
    let u = 0.5 + atan2(d.x, -d.z) * (0.5 / IBL_PI);
    let v = acos(clamp(d.y, -1.0, 1.0)) / IBL_PI;
    return vec2<f32>(u, v);
}

// Diffuse irradiance from 9 L2 SH coefficients (Ramamoorthi & Hanrahan 2001).
// `sh[i].xyz` are the coefficients benzin packs (EnvironmentMaps.sh_packed): projections of the
// radiance already multiplied by the clamped-cosine kernel A_l and divided by pi, times intensity.
// Returns E(n) / pi: the outgoing radiance of a white Lambertian surface with normal n, so
// `diffuse_albedo * ibl_irradiance_sh(n, sh)` is the diffuse IBL term. A constant environment of
// radiance L returns L. Clamped at 0 because L2 ringing can go negative behind bright lights.
fn ibl_irradiance_sh(n: vec3<f32>, sh: array<vec4<f32>, 9>) -> vec3<f32> {
    let len = length(n);
    let d = select(vec3<f32>(0.0, 1.0, 0.0), n / max(len, 1e-20), len > 1e-20);
    let x = d.x;
    let y = d.y;
    let z = d.z;
    var e = sh[0].xyz * 0.282095
        + sh[1].xyz * (0.488603 * y)
        + sh[2].xyz * (0.488603 * z)
        + sh[3].xyz * (0.488603 * x)
        + sh[4].xyz * (1.092548 * x * y)
        + sh[5].xyz * (1.092548 * y * z)
        + sh[6].xyz * (0.315392 * (3.0 * z * z - 1.0))
        + sh[7].xyz * (1.092548 * x * z)
        + sh[8].xyz * (0.546274 * (x * x - y * y));
    return clamp(e, vec3<f32>(0.0), vec3<f32>(IBL_F16_MAX));
}

// Prefiltered specular radiance along the reflection vector r (any length but zero).
// Mip m of the prefiltered cube holds perceptual roughness m / (mips - 1), so the level is linear
// in roughness. Returns radiance (unscaled by intensity: multiply by sh[0].w, see sh_packed) to be
// weighted by the split-sum DFG term, f0 * A + B from ibl_dfg().
fn ibl_specular(cube: texture_cube<f32>, samp: sampler, r: vec3<f32>, perceptual_roughness: f32,
                mips: f32) -> vec3<f32> {
    let dir = select(vec3<f32>(0.0, 1.0, 0.0), r, dot(r, r) > 1e-30);
    let lod = clamp(perceptual_roughness, 0.0, 1.0) * max(mips - 1.0, 0.0);
    let c = textureSampleLevel(cube, samp, dir, lod).rgb;
    return clamp(c, vec3<f32>(0.0), vec3<f32>(IBL_F16_MAX));
}

// The split-sum environment BRDF of the glTF BRDF from the float64 table (benzin/render/environment/dfg.py):
// returns (A, B, W): specular reflectance f0 * A + B, and W, the dielectric diffuse lobe's (1 - F(v.h))
// weight per unit (1 - f0). Table entry j holds x = j / (N - 1), so the end points are exact.
fn ibl_dfg(table: texture_2d<f32>, samp: sampler, n_dot_v: f32, perceptual_roughness: f32) -> vec3<f32> {
    let n = f32(textureDimensions(table).x);
    let x = vec2<f32>(clamp(n_dot_v, 0.0, 1.0), clamp(perceptual_roughness, 0.0, 1.0));
    return textureSampleLevel(table, samp, (x * (n - 1.0) + 0.5) / n, 0.0).rgb;
}
