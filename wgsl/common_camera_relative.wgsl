// Camera-relative positions (benzin/render/camera_relative.py). No shader holds an absolute world
// position: absolute ones (a draw's translation, a light's position, the eye) arrive as hi/lo float32
// pairs and are made relative to the bound View's eye here, at float64 precision. "rel" space has the
// world's axes and its origin at the eye; every position after the vertex shader is in it. The
// including file declares `view` (FRAME_GROUP); WGSL needs no declaration order.
#include "gen_structs.wgsl"
#include "common_brdf.wgsl"

// hi/lo -> relative to the eye. The hi difference is exact near the eye (Sterbenz), so the sum is the
// float64 difference rounded once: float32 precision relative to the distance from the eye.
fn rel_from_hi_lo(hi: vec3<f32>, lo: vec3<f32>) -> vec3<f32> {
    return (hi - view.eye_hi) + (lo - view.eye_lo);
}

// A direction (tangent, model-space offset) through a draw's 3x3: no translation.
fn draw_vector(d: Draw, v: vec3<f32>) -> vec3<f32> {
    return vec3<f32>(dot(d.model_x.xyz, v), dot(d.model_y.xyz, v), dot(d.model_z.xyz, v));
}

// A draw's mean axis scale (model_x/y/z are the rows of its 3x4 world-from-model matrix: an axis is a column):
// what KHR_materials_volume's thickness, given in the mesh's space, is scaled by (the reference renderer's).
fn draw_mean_scale(d: Draw) -> f32 {
    let axes = vec3<f32>(length(vec3<f32>(d.model_x.x, d.model_y.x, d.model_z.x)),
                         length(vec3<f32>(d.model_x.y, d.model_y.y, d.model_z.y)),
                         length(vec3<f32>(d.model_x.z, d.model_y.z, d.model_z.z)));
    return (axes.x + axes.y + axes.z) / 3.0;
}

// A draw's translation relative to the eye.
fn draw_translation_rel(d: Draw) -> vec3<f32> {
    return rel_from_hi_lo(vec3<f32>(d.model_x.w, d.model_y.w, d.model_z.w), d.translation_lo);
}

// A model-space point of a draw, relative to the eye (what every geometry pass rasterises).
fn draw_point_rel(d: Draw, p: vec3<f32>) -> vec3<f32> {
    return draw_vector(d, p) + draw_translation_rel(d);
}

// A punctual light's position relative to the eye: the one accessor light loops and light culling use.
fn light_position_rel(l: Light) -> vec3<f32> {
    return rel_from_hi_lo(l.position_hi, l.position_lo);
}

// The point at reversed-Z depth `depth` on the ray through pixel position `px` (pixels of the view's
// targets), relative to the eye.
fn rel_at_pixel(px: vec2<f32>, depth: f32) -> vec3<f32> {
    let uv = px * view.viewport.zw;
    let h = view.rel_from_clip * vec4<f32>(uv.x * 2.0 - 1.0, 1.0 - uv.y * 2.0, depth, 1.0);
    return h.xyz / h.w;
}

struct PixelRay {
    origin: vec3<f32>,  // the eye (0) for a perspective view; the near-plane point for an orthographic one
    dir: vec3<f32>,     // unit length
};

// The camera ray through pixel position `px`, from two of its points (reversed-Z depths 1 and 0.5), so
// perspective (rays from the eye) and orthographic (parallel rays) views alike avoid the w = 0 of an
// infinite far plane. Scale-free: right for a 1e-8 m scene as for a 1e8 m one.
fn pixel_ray_rel(px: vec2<f32>) -> PixelRay {
    let a = rel_at_pixel(px, 1.0);
    let b = rel_at_pixel(px, 0.5);
    let forward = -view.rel_from_view[2].xyz;  // the view's -Z axis
    var r: PixelRay;
    r.dir = safe_normalize(b - a, forward);
    r.origin = select(a, vec3<f32>(0.0), view.perspective == 1u);
    return r;
}

// fract(world position) without forming the (imprecise) absolute position: fract(eye + rel) from the
// exact fractional parts of the eye's hi and lo halves (the debug view's 1-unit grid).
fn world_fract(rel: vec3<f32>) -> vec3<f32> {
    return fract(fract(view.eye_hi) + fract(view.eye_lo) + rel);
}
