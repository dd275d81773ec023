// The per-pixel KHR_materials_* texture values of a fragment and their G-buffer packing, shared by the
// geometry side (geometry_material_ext.wgsl) and the deferred lighting (common_brdf_ext.wgsl).
//
// G-buffer word layout (gb.ext, rgba32uint, 16 B/pixel; decoded in common_brdf_ext.wgsl):
//   x: material row (bits 0-15) | clearcoat texture R (16-23) | clearcoat roughness texture G (24-31)
//   y: sheen colour texture rgb (sqrt-encoded unorm8) | sheen roughness texture A    (sheen materials)
//      diffuse transmission colour texture rgb (sqrt-encoded) | its factor texture A  (else, diffuse transmission)
//      iridescence texture R | iridescence thickness texture G                        (else)
//      (a material whose lobes compete for y reads the later ones' textures as 1 in the deferred path)
//   z: specular colour texture rgb (sqrt-encoded) | specular texture A                (else)
//      anisotropy direction, world space, octahedral 2 x 16 bits (without an anisotropy texture), or
//      2 x 12 bits | strength texture B (with one)                                     (anisotropy materials;
//      with KHR_materials_specular too, its textures read 1 in the deferred path: its factors stay exact)
//   w: clearcoat normal, octahedral 2 x snorm16 (world space)
struct ExtSample {
    row: u32,
    cc: vec2<f32>,         // clearcoat factor and roughness texture values
    cc_normal: vec3<f32>,  // clearcoat normal (world, unit): the geometric normal without a texture
    sheen: vec4<f32>,      // sheen colour texture rgb, sheen roughness texture a
    specular: vec4<f32>,   // specular colour texture rgb, specular texture a
    tr: vec2<f32>,         // transmission texture R, thickness texture G
    irid: vec2<f32>,       // iridescence texture R, iridescence thickness texture G
    aniso_dir: vec3<f32>,  // anisotropy direction (world, unit, in the tangent plane of the geometric normal)
    aniso: f32,            // anisotropy strength texture B
    dt: vec4<f32>,         // diffuse transmission colour texture rgb, factor texture a
};

// A unit vector as octahedral 2 x 12 bits and an unorm8 (the anisotropy word): ~5e-4 rad steps.
fn pack_dir12_unorm8(d: vec3<f32>, a: f32) -> u32 {
    let o = vec2<u32>(round((oct_encode(d) * 0.5 + vec2<f32>(0.5)) * 4095.0));
    let q = u32(round(clamp(a, 0.0, 1.0) * 255.0));
    return min(o.x, 4095u) | (min(o.y, 4095u) << 12u) | (q << 24u);
}

// The anisotropy word: the direction in 2 x 16 bits (~3e-5 rad: alpha_b 0.01 turns 5e-4 rad into 18/255
// at the highlight) unless a strength texture needs 8 of them.
fn pack_aniso(x: ExtSample, textured: bool) -> u32 {
    if (textured) {
        return pack_dir12_unorm8(x.aniso_dir, x.aniso);
    }
    return pack2x16unorm(oct_encode(x.aniso_dir) * 0.5 + vec2<f32>(0.5));
}

fn unpack_dir12(w: u32) -> vec3<f32> {
    let o = vec2<f32>(f32(w & 4095u), f32((w >> 12u) & 4095u)) / 4095.0;
    return oct_decode(o * 2.0 - vec2<f32>(1.0));
}

fn pack_sqrt4(c: vec4<f32>) -> u32 {
    let v = clamp(c, vec4<f32>(0.0), vec4<f32>(1.0));
    return pack4x8unorm(vec4<f32>(sqrt(v.rgb), v.a));
}

fn unpack_sqrt4(w: u32) -> vec4<f32> {
    let v = unpack4x8unorm(w);
    return vec4<f32>(v.rgb * v.rgb, v.a);
}

// The gb.ext words of a sample (layout above); `flags` are the material's EXT_* bits.
fn pack_ext(x: ExtSample, flags: u32) -> vec4<u32> {
    let cc = vec2<u32>(round(clamp(x.cc, vec2<f32>(0.0), vec2<f32>(1.0)) * 255.0));
    let w0 = min(x.row, 65535u) | (cc.x << 16u) | (cc.y << 24u);
    var w1 = pack4x8unorm(vec4<f32>(x.irid, 0.0, 0.0));
    if ((flags & EXT_SHEEN) != 0u) {
        w1 = pack_sqrt4(x.sheen);
    } else if ((flags & EXT_DIFFUSE_TRANSMISSION) != 0u) {
        w1 = pack_sqrt4(x.dt);
    }
    var w2 = pack_sqrt4(x.specular);
    if ((flags & EXT_ANISOTROPY) != 0u) {
        w2 = pack_aniso(x, material_ext[x.row].tex[2].w != NO_TEXTURE);
    }
    return vec4<u32>(w0, w1, w2, pack2x16snorm(oct_encode(x.cc_normal)));
}

// The inverse: `flags` from the row in w.x & 0xffff.
fn unpack_ext(w: vec4<u32>, flags: u32) -> ExtSample {
    var x: ExtSample;
    x.row = w.x & 65535u;
    x.cc = vec2<f32>(f32((w.x >> 16u) & 255u), f32(w.x >> 24u)) / 255.0;
    x.sheen = vec4<f32>(1.0);
    x.irid = vec2<f32>(1.0);
    x.dt = vec4<f32>(1.0);
    if ((flags & EXT_SHEEN) != 0u) {
        x.sheen = unpack_sqrt4(w.y);
    } else if ((flags & EXT_DIFFUSE_TRANSMISSION) != 0u) {
        x.dt = unpack_sqrt4(w.y);
    } else {
        x.irid = unpack4x8unorm(w.y).xy;
    }
    x.specular = vec4<f32>(1.0);
    x.aniso_dir = vec3<f32>(0.0);
    x.aniso = 1.0;
    if ((flags & EXT_ANISOTROPY) != 0u) {
        if (material_ext[x.row].tex[2].w != NO_TEXTURE) {
            x.aniso_dir = unpack_dir12(w.z);
            x.aniso = f32(w.z >> 24u) / 255.0;
        } else {
            x.aniso_dir = oct_decode(unpack2x16unorm(w.z) * 2.0 - vec2<f32>(1.0));
        }
    } else {
        x.specular = unpack_sqrt4(w.z);
    }
    x.cc_normal = oct_decode(unpack2x16snorm(w.w));
    x.tr = vec2<f32>(1.0);
    return x;
}
