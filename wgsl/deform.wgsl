// GPU skinning and morphing (passes/deform.py): one thread per vertex of the jobs whose pose moved this
// frame, reading the rest vertex from the geometry pool and writing the deformed copy the draws use.
// Per vertex, as benzin.scene.skinning_reference (glTF 2.0 3.7.2.2 and 3.7.3; docs/animation.md):
//   morph:  p = p0 + sum_t w_t dP_t,  n = n0 + sum_t w_t dN_t,  t = t0 + sum_t w_t dT_t
//   skin:   M = sum_i W_i palette[J_i]   (3x4 affine rows, anchor-relative, so float32 keeps the precision)
//           N = sum_i W_i inverse-transpose(M_i 3x3)   (cofactors / det; the cofactors where det = 0)
//           p' = M p,  n' = normalize(N n),  t' = normalize(M3 t), t'.w = t0.w
// Flat-normal primitives (un-welded triangle lists) get n' from their deformed triangle instead.
#include "gen_layout_deform.wgsl"

const WG: u32 = 64u;

struct Morphed {
    p: vec3<f32>,
    n: vec3<f32>,
    t: vec3<f32>,
};

fn weight(i: u32) -> f32 {
    return deform_pose[i / 4u][i % 4u];
}

fn delta(base: u32, target_: u32, count: u32, v: u32) -> vec3<f32> {
    let o = base + (target_ * count + v) * 3u;
    return vec3<f32>(deform_deltas[o], deform_deltas[o + 1u], deform_deltas[o + 2u]);
}

// Morph targets of vertex v of ``job`` (positions only when ``full`` is false: flat-normal corners).
// Only the fields deformation changes are read and written (uvs, colours and the tangent sign were
// copied into the deformed region once, GeometryPool.write_copies): 36 + 36 bytes a vertex, not 64 + 64.
fn morph(job: DeformJob, v: u32, full: bool) -> Morphed {
    let i = job.src + v;
    var m = Morphed(vec3<f32>(vertices[i].px, vertices[i].py, vertices[i].pz), vec3<f32>(0.0), vec3<f32>(0.0));
    if (full) {
        m.n = vec3<f32>(vertices[i].nx, vertices[i].ny, vertices[i].nz);
        m.t = vec3<f32>(vertices[i].tx, vertices[i].ty, vertices[i].tz);
    }
    for (var t = 0u; t < job.targets; t = t + 1u) {
        let w = weight(job.weights + t);
        if (w == 0.0) {
            continue;  // the same weight for every thread of the job: a uniform branch
        }
        m.p = m.p + w * delta(job.dpos, t, job.count, v);
        if (full && job.dnrm != DEFORM_NONE) {
            m.n = m.n + w * delta(job.dnrm, t, job.count, v);
        }
        if (full && job.dtan != DEFORM_NONE) {
            m.t = m.t + w * delta(job.dtan, t, job.count, v);
        }
    }
    return m;
}

struct Skin {
    r0: vec4<f32>,  // rows of the blended 3x4 joint matrix
    r1: vec4<f32>,
    r2: vec4<f32>,
    n0: vec3<f32>,  // rows of the blended normal matrix
    n1: vec3<f32>,
    n2: vec3<f32>,
};

fn skin(job: DeformJob, v: u32, normals: bool) -> Skin {
    var s = Skin(vec4<f32>(0.0), vec4<f32>(0.0), vec4<f32>(0.0), vec3<f32>(0.0), vec3<f32>(0.0), vec3<f32>(0.0));
    let half = job.k / 2u;
    let base = job.influences + v * (half + job.k);
    for (var i = 0u; i < job.k; i = i + 1u) {
        let w = bitcast<f32>(deform_influences[base + half + i]);
        if (w == 0.0) {
            continue;
        }
        let j = (deform_influences[base + i / 2u] >> (16u * (i & 1u))) & 0xFFFFu;
        let row = (job.palette + j) * 3u;
        let a0 = deform_pose[row];
        let a1 = deform_pose[row + 1u];
        let a2 = deform_pose[row + 2u];
        s.r0 = s.r0 + w * a0;
        s.r1 = s.r1 + w * a1;
        s.r2 = s.r2 + w * a2;
        if (normals) {
            // inverse-transpose of the rows a0, a1, a2: (a1 x a2, a2 x a0, a0 x a1) / det
            let c0 = cross(a1.xyz, a2.xyz);
            let c1 = cross(a2.xyz, a0.xyz);
            let c2 = cross(a0.xyz, a1.xyz);
            let det = dot(a0.xyz, c0);
            let f = w * select(1.0, 1.0 / det, abs(det) > 1e-30);
            s.n0 = s.n0 + f * c0;
            s.n1 = s.n1 + f * c1;
            s.n2 = s.n2 + f * c2;
        }
    }
    return s;
}

fn affine(s: Skin, p: vec3<f32>) -> vec3<f32> {
    return vec3<f32>(dot(s.r0.xyz, p) + s.r0.w, dot(s.r1.xyz, p) + s.r1.w, dot(s.r2.xyz, p) + s.r2.w);
}

fn linear(s: Skin, d: vec3<f32>) -> vec3<f32> {
    return vec3<f32>(dot(s.r0.xyz, d), dot(s.r1.xyz, d), dot(s.r2.xyz, d));
}

fn unit(v: vec3<f32>) -> vec3<f32> {
    let l2 = dot(v, v);
    return select(vec3<f32>(0.0), v * inverseSqrt(l2), l2 > 0.0);
}

// The deformed position of vertex v (a flat-normal triangle's corner).
fn position(job: DeformJob, v: u32) -> vec3<f32> {
    let m = morph(job, v, false);
    if (job.k == 0u) {
        return m.p;
    }
    return affine(skin(job, v, false), m.p);
}

@compute @workgroup_size(64, 1, 1)
fn main(@builtin(workgroup_id) wg: vec3<u32>, @builtin(num_workgroups) groups: vec3<u32>,
        @builtin(local_invocation_index) li: u32) {
    let thread = (wg.y * groups.x + wg.x) * WG + li;
    let head = deform_dirty[0];
    if (thread >= head.y) {
        return;
    }
    // the last job whose first thread is <= this thread (entries 1..n, first threads ascending)
    var lo = 0u;
    var hi = head.x;
    loop {
        if (hi - lo <= 1u) {
            break;
        }
        let mid = (lo + hi) / 2u;
        if (deform_dirty[1u + mid].x <= thread) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let entry = deform_dirty[1u + lo];
    let job = deform_jobs[entry.y];
    let v = thread - entry.x;
    let flat = (job.flags & 1u) != 0u;

    var m = morph(job, v, true);
    var p = m.p;
    var n = m.n;
    var t = m.t;
    if (job.k > 0u) {
        let s = skin(job, v, !flat);
        p = affine(s, m.p);
        n = vec3<f32>(dot(s.n0, m.n), dot(s.n1, m.n), dot(s.n2, m.n));
        t = linear(s, m.t);
    }
    if (flat) {
        let c = v - v % 3u;  // un-welded: vertex v belongs to triangle v / 3
        var q: array<vec3<f32>, 3>;
        for (var i = 0u; i < 3u; i = i + 1u) {
            if (c + i == v) {
                q[i] = p;
            } else {
                q[i] = position(job, c + i);
            }
        }
        n = cross(q[1] - q[0], q[2] - q[0]);
    }
    let o = job.dst + v;
    vertices[o].px = p.x;
    vertices[o].py = p.y;
    vertices[o].pz = p.z;
    n = unit(n);
    vertices[o].nx = n.x;
    vertices[o].ny = n.y;
    vertices[o].nz = n.z;
    t = unit(t);
    vertices[o].tx = t.x;
    vertices[o].ty = t.y;
    vertices[o].tz = t.z;
}
