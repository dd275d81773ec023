// Deferred lighting as a compute kernel with tiled light culling (one 16x16 tile per workgroup):
//  1. the tile's depth range (atomic min/max of the reversed-Z depths),
//  2. every light's bounding sphere tested against the tile's view-space box, survivors kept in
//     workgroup memory (up to MAX_TILE_LIGHTS; beyond that the tile falls back to all lights, so the
//     image stays exact, only slower),
//  3. each pixel shaded with its tile's lights.
// Compute runs on the whole chip; on GPUs whose raster units are a small part of the chip (the H100:
// 2 of 66 TPCs) this is far faster than the fullscreen-triangle variant (see docs/benchmarks.md).
// Empty pixels get the sky (when ENV) or the background here, saving the fullscreen sky pass.
#include "gen_layout_lighting_cs.wgsl"
#include "lighting_common.wgsl"
#ifdef SKY
#include "common_sky.wgsl"
#endif

const TILE: u32 = 16u;
const MAX_TILE_LIGHTS: u32 = 256u;

var<workgroup> tile_min: atomic<u32>;
var<workgroup> tile_max: atomic<u32>;
var<workgroup> tile_count: atomic<u32>;
var<workgroup> tile_lights: array<u32, 256>;

fn sky(pixel: vec2<f32>) -> vec3<f32> {
#ifdef SKY
    return sky_radiance(pixel + vec2<f32>(0.5));
#else
    return frame.background;
#endif
}

@compute @workgroup_size(16, 16, 1)
fn main(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(local_invocation_index) lid: u32,
        @builtin(workgroup_id) wid: vec3<u32>) {
    let size = vec2<u32>(view.viewport.xy);
    let inside = gid.x < size.x && gid.y < size.y;
    let p = vec2<i32>(min(gid.xy, size - vec2<u32>(1u)));
    let depth = textureLoad(gb_depth, p, 0).r;
#ifdef LIGHTS
    if (lid == 0u) {
        atomicStore(&tile_min, 0x7f7fffffu);
        atomicStore(&tile_max, 0u);
        atomicStore(&tile_count, 0u);
    }
    workgroupBarrier();
    if (inside && depth > 0.0) {
        // Positive floats order like their bit patterns.
        atomicMin(&tile_min, bitcast<u32>(depth));
        atomicMax(&tile_max, bitcast<u32>(depth));
    }
    workgroupBarrier();
    let dmin_bits = atomicLoad(&tile_min);
    let dmax_bits = atomicLoad(&tile_max);
    let any_geometry = dmax_bits > 0u;
    if (any_geometry) {
        // View-space box of the tile between its nearest and farthest depth.
        let t0 = vec2<f32>(wid.xy * TILE);
        let t1 = min(t0 + vec2<f32>(f32(TILE)), view.viewport.xy) - vec2<f32>(0.5);
        let dnear = bitcast<f32>(dmax_bits);
        let dfar = bitcast<f32>(dmin_bits);
        var lo = vec3<f32>(1e30);
        var hi = vec3<f32>(-1e30);
        for (var c = 0u; c < 8u; c = c + 1u) {
            let px = select(t0.x - 0.5, t1.x, (c & 1u) == 1u);
            let py = select(t0.y - 0.5, t1.y, (c & 2u) == 2u);
            let dz = select(dfar, dnear, (c & 4u) == 4u);
            let q = view_position(vec2<f32>(px, py), dz);
            lo = min(lo, q);
            hi = max(hi, q);
        }
        for (var i = lid; i < frame.light_count; i = i + TILE * TILE) {
            let light = lights[i];
            var hit = light.cull_radius <= 0.0;
            if (!hit) {
                let c = (view.view_from_rel * vec4<f32>(light_position_rel(light), 1.0)).xyz;
                let d = c - clamp(c, lo, hi);
                hit = dot(d, d) <= light.cull_radius * light.cull_radius;
            }
            if (hit) {
                let slot = atomicAdd(&tile_count, 1u);
                if (slot < MAX_TILE_LIGHTS) {
                    tile_lights[slot] = i;
                }
            }
        }
    }
    let count = workgroupUniformLoad(&tile_count);
#endif
    if (!inside) {
        return;
    }
    if (depth <= 0.0) {
        textureStore(hdr_out, p, vec4<f32>(sky(vec2<f32>(p)), 0.0));  // alpha = coverage (0: background)
        return;
    }
    let s = read_surface(p);
    if (textureLoad(gb_material, p, 0).b > 0.5) {  // KHR_materials_unlit
        textureStore(hdr_out, p, vec4<f32>(clamp_hdr(s.base_color * frame.exposure + s.emissive), 1.0));
        return;
    }
    let vp = view_position(vec2<f32>(p), depth);
    let pos_rel = rel_of_view(vp);
    let v = view_dir_at_pixel(vec2<f32>(p) + vec2<f32>(0.5));
    var c = shade_base(s, v);
#ifdef LIGHTS
    if (count <= MAX_TILE_LIGHTS) {
        for (var k = 0u; k < count; k = k + 1u) {
            c = c + shade_light(s, pos_rel, v, lights[tile_lights[k]]);
        }
    } else {
        for (var i = 0u; i < frame.light_count; i = i + 1u) {
            c = c + shade_light(s, pos_rel, v, lights[i]);
        }
    }
#endif
    textureStore(hdr_out, p, vec4<f32>(clamp_hdr(c), 1.0));
}
