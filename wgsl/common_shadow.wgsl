// Shadow sampling: how much of a light reaches a shaded point (1 lit, 0 shadowed), from the shadow
// atlas written by the shadow pass (benzin/render/passes/shadow.py, render/shadows/). Included by
// lighting_shade.wgsl under SHADOWS; the includer binds shadow_atlas, shadow_compare, shadow_info,
// shadow_views (and shadow_depth under SHADOW_RAW) and calls shadow_begin() once per pixel before
// shading; then shade_base asks sun_shadow() and shade_light asks light_shadow(light, l).
//
// Positions are in the camera's view space (ShadowView.light_from_view was composed in float64 on
// the CPU: light_from_world @ world_from_view, which is camera_relative.rebase's translation between
// the two eyes), so nothing here sees a large world coordinate, wherever the scene lies. Each view stores
// reversed-Z depth: ortho (sun cascades) depth = (far - dist) / (far - near); perspective depth =
// near / dist, dist being the distance along the light's axis.
//
// Bias (ShadowInfo.bias, in texels of the view at the receiver; theta = angle between normal and light):
//   normal offset: the receiver moves along its normal by normal_bias x texel x sin(theta);
//   depth bias:    the receiver moves towards the light by texel x (bias + slope_bias x min(tan(theta), max));
//   every filter tap also follows the receiver's plane to the tap's position (receiver-plane depth),
//   so wide filters on sloped receivers need no extra bias.
// Filters: PCF of `taps` bilinear comparisons on a Vogel disc of `radius` texels, rotated per pixel
// (interleaved gradient noise); PCSS (SHADOW_PCSS): a blocker search over the region the light's
// size subtends, then PCF with the penumbra width of similar triangles (Fernando 2005).

const SHADOW_ORTHO: u32 = 0u;
const SHADOW_PERSPECTIVE: u32 = 1u;
const SHADOW_CUBE: u32 = 2u;
const GOLDEN_ANGLE: f32 = 2.39996323;

struct ShadowPixel {
    p: vec3<f32>,    // camera view space position
    n: vec3<f32>,    // unit shading normal, camera view space
    depth: f32,      // view depth (distance in front of the camera)
    spin: f32,       // per-pixel rotation of the filter disc (radians)
};

var<private> shadow_px: ShadowPixel;

// Call once per shaded pixel: view-space position, the shading normal (world), the pixel (for the
// noise). Bias and the receiver plane follow the shading normal: measured against the ray-traced
// reference it beats the geometric normal rebuilt from depth (which bends at every depth edge) on
// every test scene, normal-mapped DamagedHelmet included (docs/shadows.md).
fn shadow_begin(vp: vec3<f32>, n_world: vec3<f32>, pixel: vec2<f32>) {
    shadow_px.p = vp;
    shadow_px.n = safe_normalize((view.view_from_rel * vec4<f32>(n_world, 0.0)).xyz, vec3<f32>(0.0, 0.0, 1.0));
    shadow_px.depth = -vp.z;
    // Interleaved gradient noise (Jimenez 2014): a different disc rotation per pixel, no banding.
    shadow_px.spin = 6.2831853 * fract(52.9829189 * fract(dot(pixel, vec2<f32>(0.06711056, 0.00583715))));
}

// Light-space distance -> the view's stored (reversed-Z) depth.
fn shadow_depth_of(v: ShadowView, dist: f32) -> f32 {
    if (v.kind == SHADOW_ORTHO) {
        return clamp((v.far - dist) / max(v.far - v.near, 1e-30), 0.0, 1.0);
    }
    return clamp(v.near / max(dist, v.near), 0.0, 1.0);
}

fn shadow_dist_of(v: ShadowView, depth: f32) -> f32 {
    if (v.kind == SHADOW_ORTHO) {
        return v.far - depth * (v.far - v.near);
    }
    return v.near / max(depth, 1e-30);
}

// Atlas uv of a light-space point (x, y and the distance along the axis).
fn shadow_uv(v: ShadowView, q: vec3<f32>, dist: f32) -> vec2<f32> {
    var ndc = q.xy * v.scale;
    if (v.kind != SHADOW_ORTHO) {
        ndc = ndc / max(dist, 1e-30);
    }
    return v.rect.xy + (vec2<f32>(ndc.x, -ndc.y) * 0.5 + vec2<f32>(0.5)) * v.rect.zw;
}

fn vogel(k: u32, n: u32, spin: f32) -> vec2<f32> {
    let r = sqrt((f32(k) + 0.5) / f32(n));
    let a = f32(k) * GOLDEN_ANGLE + spin;
    return r * vec2<f32>(cos(a), sin(a));
}

// Visibility of the pixel from one view; `l` is the unit direction towards the light (view space).
fn shadow_view_visibility(v: ShadowView, l: vec3<f32>) -> f32 {
    let n = shadow_px.n;
    let cos_t = clamp(dot(n, l), 1e-4, 1.0);
    let sin_t = sqrt(max(1.0 - cos_t * cos_t, 0.0));
    let tan_t = min(sin_t / cos_t, shadow_info.bias.w);
    var q = (v.light_from_view * vec4<f32>(shadow_px.p, 1.0)).xyz;
    // A texel's world size at the receiver (perspective: grows with the distance from the light).
    var texel = v.texel;
    if (v.kind != SHADOW_ORTHO) {
        texel = v.texel * max(-q.z, v.near);
    }
    q = (v.light_from_view * vec4<f32>(shadow_px.p + n * (shadow_info.bias.z * texel * sin_t), 1.0)).xyz;
    let dist = -q.z;
    if (v.kind != SHADOW_ORTHO && dist <= v.near) {
        return 1.0;  // between the light and its near plane: nothing can be in the way
    }
    let uv = shadow_uv(v, q, dist);
    let ref_dist = dist - texel * (shadow_info.bias.x + shadow_info.bias.y * tan_t);
    // Receiver plane in light space: distance change per texel of tap offset (x right, y up in the map).
    // A tap moves along the map by d(xy) at the receiver's distance; the receiver's plane n.(dq) = 0
    // then lies d(dist) = (n.xy . d(xy)) / (n . r) further along the tap's ray, r = the ray towards
    // the light per unit of distance: (0, 0, 1) for ortho, (-x / dist, -y / dist, 1) for perspective
    // (to first order in the offset).
    let nl = (v.light_from_view * vec4<f32>(n, 0.0)).xyz;
    var towards = vec3<f32>(0.0, 0.0, 1.0);
    if (v.kind != SHADOW_ORTHO) {
        towards = vec3<f32>(-q.xy / dist, 1.0);
    }
    var grad = nl.xy / max(dot(nl, towards), 1e-4);
    let g = length(grad);
    if (g > shadow_info.bias.w) {
        grad = grad * (shadow_info.bias.w / g);
    }
    grad = grad * texel;
    let texel_uv = shadow_info.atlas.zw;
    let lo = v.rect.xy + texel_uv * 0.5;
    let hi = v.rect.xy + v.rect.zw - texel_uv * 0.5;
    var radius = shadow_info.kernel.x;
    let taps = max(u32(shadow_info.kernel.y), 1u);
#ifdef SHADOW_PCSS
    radius = pcss_radius(v, uv, dist, texel, grad, lo, hi, taps, radius);
#endif
    if (taps == 1u || radius <= 0.0) {
        let d = shadow_depth_of(v, ref_dist);
        return textureSampleCompareLevel(shadow_atlas, shadow_compare, clamp(uv, lo, hi), d);
    }
    var lit = 0.0;
    for (var k = 0u; k < taps; k = k + 1u) {
        let o = vogel(k, taps, shadow_px.spin) * radius;  // texels (x right, y up)
        let tap_uv = clamp(uv + vec2<f32>(o.x, -o.y) * texel_uv, lo, hi);
        let d = shadow_depth_of(v, ref_dist + dot(grad, o));
        lit = lit + textureSampleCompareLevel(shadow_atlas, shadow_compare, tap_uv, d);
    }
    return lit / f32(taps);
}

#ifdef SHADOW_PCSS
// Percentage-closer soft shadows: the mean distance of the blockers found within the region the
// light subtends gives the penumbra width; returns the PCF radius in texels (>= the PCF radius knob).
fn pcss_radius(v: ShadowView, uv: vec2<f32>, dist: f32, texel: f32, grad: vec2<f32>, lo: vec2<f32>,
               hi: vec2<f32>, taps: u32, min_radius: f32) -> f32 {
    let max_radius = shadow_info.fade.z;
    // Search radius: the light's extent seen from the receiver, projected to the map (texels).
    var search = 0.0;
    if (v.kind == SHADOW_ORTHO) {
        search = dist * shadow_info.kernel.z / texel;  // tan(sun angular radius) x depth of the receiver
    } else {
        search = shadow_info.kernel.w * (dist - v.near) / (dist * texel);
    }
    search = clamp(search, min_radius, max_radius);
    let size = vec2<f32>(textureDimensions(shadow_depth));
    var blockers = 0.0;
    var blocker_dist = 0.0;
    let n = max(taps, 8u);
    for (var k = 0u; k < n; k = k + 1u) {
        let o = vogel(k, n, shadow_px.spin + 1.0) * search;
        let tap_uv = clamp(uv + vec2<f32>(o.x, -o.y) * shadow_info.atlas.zw, lo, hi);
        let texel_xy = vec2<i32>(clamp(tap_uv * size, vec2<f32>(0.0), size - vec2<f32>(1.0)));
        let stored = textureLoad(shadow_depth, texel_xy, 0).r;
        let sd = shadow_dist_of(v, stored);
        if (stored > 0.0 && sd < dist + dot(grad, o) - texel) {
            blockers = blockers + 1.0;
            blocker_dist = blocker_dist + sd;
        }
    }
    if (blockers == 0.0) {
        return min_radius;
    }
    let b = blocker_dist / blockers;
    var penumbra = 0.0;  // half-width in texels
    if (v.kind == SHADOW_ORTHO) {
        penumbra = (dist - b) * shadow_info.kernel.z / texel;
    } else {
        penumbra = (dist - b) * shadow_info.kernel.w / (max(b, v.near) * texel);
    }
    return clamp(penumbra, min_radius, max_radius);
}
#endif

// The sun: the cascade holding the pixel's view depth, faded out towards the last one's far end.
fn sun_shadow() -> f32 {
    let count = shadow_info.cascades;
    if (count == 0u) {
        return 1.0;
    }
    let z = shadow_px.depth;
    var c = count;
    for (var k = 0u; k < count; k = k + 1u) {
        if (z <= shadow_info.splits[k]) {
            c = k;
            break;
        }
    }
    if (c >= count) {
        return 1.0;
    }
    let vis = shadow_view_visibility(shadow_views[c], shadow_info.sun_dir);
    return mix(vis, 1.0, smoothstep(shadow_info.fade.x, shadow_info.fade.y, z));
}

// A spot or point light with a shadow (light.shadow: its first view, NO_SHADOW for none); `l_world`
// towards the light.
fn light_shadow(light: Light, l_world: vec3<f32>) -> f32 {
    if (light.shadow == NO_SHADOW) {
        return 1.0;
    }
    var i = light.shadow;
    let l = (view.view_from_rel * vec4<f32>(l_world, 0.0)).xyz;
    if (shadow_views[i].kind == SHADOW_CUBE) {
        // Face 2 x axis + (negative): the major axis of the light -> point offset (world-aligned axes).
        let o = (shadow_views[i].light_from_view * vec4<f32>(shadow_px.p, 1.0)).xyz;
        let a = abs(o);
        var axis = 2u;
        if (a.x >= a.y && a.x >= a.z) {
            axis = 0u;
        } else if (a.y >= a.z) {
            axis = 1u;
        }
        i = i + 1u + 2u * axis + select(0u, 1u, o[axis] < 0.0);
    }
    return shadow_view_visibility(shadow_views[i], l);
}
