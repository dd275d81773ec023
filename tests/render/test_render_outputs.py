"""The frame's outputs against analytic scenes (render/outputs.py has the contract of each).

Depth and range: a tilted plane seen by perspective (infinite and finite far plane) and orthographic
cameras; the truth is the float64 ray/plane intersection through each pixel centre. Ids: two boxes,
one in front of the other; the truth is the convex hull of each box's projected corners, pixel
centres inside it (the rasteriser's rule) -- exact outside a 0.05-pixel band around the edges.
Alpha: coverage, 0 on background, and a transparent background's straight colour.
"""

import numpy as np
import pytest

from benzin.render.outputs import OUTPUTS
from benzin.scene import OrthographicCamera, Semantic, Transform, cube, quad

W, H = 48, 40


def quat_from_axis_angle(axis, angle):
    a = np.asarray(axis, np.float64) / np.linalg.norm(axis)
    return np.array([*(a * np.sin(angle / 2)), np.cos(angle / 2)])


def _tilted_plane(ref, base=(0.2, 0.5, 0.8), roughness=0.3, metallic=0.7):
    q = quat_from_axis_angle((1.0, 0.0, 0.0), np.radians(35.0))
    mat = ref.material(base, metallic=metallic, roughness=roughness)
    return ref.world_of((quad(40.0, plane="xy"), mat, Transform(rotation=q))), q


def _truth(cam, q, w, h):
    """Per pixel: (depth along the axis, range, hit mask) of the plane z' = 0 rotated by q, float64."""
    from benzin.scene.mathutil import quat_to_matrix

    n = quat_to_matrix(q)[:3, :3] @ np.array([0.0, 0.0, 1.0])
    x = (np.arange(w) + 0.5) / w * 2 - 1
    y = 1 - (np.arange(h) + 0.5) / h * 2
    xx, yy = np.meshgrid(x, y)
    inv = np.asarray(cam.world_from_clip, np.float64)

    def at(z):
        p = np.stack([xx, yy, np.full_like(xx, z), np.ones_like(xx)], -1) @ inv.T
        return p[..., :3] / p[..., 3:]

    o, f = at(1.0), at(0.5)
    d = f - o
    d /= np.linalg.norm(d, axis=-1, keepdims=True)
    t = -(o @ n) / (d @ n)
    p = o + d * t[..., None]
    view = np.asarray(cam.view_from_world, np.float64)
    depth = -(p @ view[:3, :3].T + view[:3, 3])[..., 2]
    eye = np.linalg.inv(view)[:3, 3]
    return depth, np.linalg.norm(p - eye, axis=-1), t > 0, n


CAMERAS = {
    "perspective": lambda ref: ref.camera((0.0, 0.4, 3.0), (0.0, 0.0, 0.0), aspect=W / H, znear=0.05),
    "finite far": lambda ref: ref.camera((0.0, 0.4, 3.0), (0.0, 0.0, 0.0), aspect=W / H, znear=0.05, zfar=20.0),
    "orthographic": lambda ref: _ortho(),
}


def _ortho():
    c = OrthographicCamera(xmag=1.2 * W / H, ymag=1.2, znear=0.1, zfar=10.0)
    c.look_at((0.0, 0.4, 3.0), (0.0, 0.0, 0.0))
    return c


@pytest.mark.gpu
@pytest.mark.parametrize("kind, geometry", [(k, "raster") for k in CAMERAS] + [("perspective", "compute")])
def test_depth_and_range_of_a_plane_are_exact(ref, backend, kind, geometry):
    """depth / range within 1e-5 relative of the analytic intersection at every pixel (float32 depth).
    The compute rasterizer's depth is its own float32 plane of z/w (raster_cs.wgsl), measured here at
    1.9e-5 (lavapipe, 64-bit atomics) and 2.4e-4 (GL llvmpipe, two-pass): its bound is the issue-19 one."""
    tol = 1e-5 if geometry == "raster" else (3e-4 if "gl" in backend else 3e-5)
    world, q = _tilted_plane(ref)
    cam = CAMERAS[kind](ref)
    r = ref.renderer((W, H), keep_gbuffer=False, geometry=geometry)
    r.render(world, cam, outputs=("depth", "range", "normal", "normal_camera"))
    out = r.read()
    depth, rng, hit, n = _truth(cam, q, W, H)
    assert hit.all() and out["depth"].dtype == np.float32 and out["depth"].shape == (H, W)
    err = np.abs(out["depth"] - depth) / depth
    print(f"\n{kind}: depth max rel err {err.max():.2e}")
    assert err.max() < tol
    want_range = depth if kind == "orthographic" else rng  # orthographic rays are parallel: range = depth
    assert (np.abs(out["range"] - want_range) / want_range).max() < tol
    # the plane's normal, world and camera space (rg16float octahedral G-buffer: ~1e-3)
    assert np.abs(out["normal"] - n).max() < 2e-3
    n_cam = np.asarray(cam.view_from_world, np.float64)[:3, :3] @ n
    assert np.abs(out["normal_camera"] - n_cam).max() < 2e-3
    r.close()


@pytest.mark.gpu
def test_background_depth_is_inf_and_material_outputs_match(ref):
    world = ref.world_of((quad(1.0, plane="xy"), ref.material((0.2, 0.5, 0.8), metallic=0.7, roughness=0.3)))
    cam = ref.camera((0.0, 0.0, 3.0), (0.0, 0.0, 0.0), aspect=W / H, znear=0.05)
    r = ref.renderer((W, H), keep_gbuffer=False)
    r.render(world, cam, outputs=("depth", "albedo", "roughness", "metallic", "normal", "alpha"))
    out = r.read()
    for name, a in out.items():
        assert a.dtype == np.dtype(OUTPUTS[name].dtype) and a.shape == OUTPUTS[name].shape(W, H), name
    covered = np.isfinite(out["depth"])
    assert 100 < covered.sum() < W * H / 2
    assert np.all(out["depth"][~covered] == np.inf)
    assert np.array_equal(out["alpha"] > 0, covered) and set(np.unique(out["alpha"])) == {0, 255}
    assert np.abs(out["depth"][covered] - 3.0).max() < 3e-5
    from benzin.color import linear_to_srgb

    codes = linear_to_srgb(out["albedo"][covered]) * 255  # the 8-bit sRGB target: within one code
    assert np.abs(codes - linear_to_srgb(np.array([0.2, 0.5, 0.8])) * 255).max() <= 1.0 + 1e-3
    assert np.all(out["albedo"][~covered] == 0) and np.all(out["normal"][~covered] == 0)
    assert np.allclose(out["roughness"][covered], ref.unorm8(0.3)) and np.allclose(out["metallic"][covered],
                                                                                   ref.unorm8(0.7))
    r.close()


def _cross2(a, b):
    return a[0] * b[1] - a[1] * b[0]


def _hull(p):
    """Counter-clockwise convex hull (Andrew's monotone chain) of 2D points."""
    p = sorted(map(tuple, p))

    def half(pts):
        out = []
        for q in pts:
            while len(out) >= 2 and _cross2(np.subtract(out[-1], out[-2]), np.subtract(q, out[-2])) <= 0:
                out.pop()
            out.append(q)
        return out[:-1]

    return np.array(half(p) + half(p[::-1]))


def _inside(hull, w, h):
    """(inside, near an edge) masks of pixel centres (OpenCV pixels: centre of pixel (u, v) at (u, v))."""
    v, u = np.indices((h, w)).astype(np.float64)
    d = np.full((h, w), np.inf)
    for a, b in zip(hull, np.roll(hull, -1, axis=0)):
        e = b - a
        # pixel v grows downwards: a hull counter-clockwise in (u, v) is clockwise on screen; use |.|
        d = np.minimum(d, (e[0] * (v - a[1]) - e[1] * (u - a[0])) / np.linalg.norm(e))
    inside = d > 0
    if not inside.any():
        inside, d = d < 0, -d
    return inside, np.abs(d) < 0.05


@pytest.mark.gpu
@pytest.mark.parametrize("geometry", ["raster", "visibility", "compute"])
def test_two_boxes_give_two_ids_with_exact_pixel_counts(ref, geometry):
    back_t, front_t = np.array([-0.35, 0.1, -1.0]), np.array([0.3, -0.1, 0.6])
    world = ref.world_of((cube(1.0), ref.material((0.8, 0.2, 0.2)), Transform(translation=back_t)),
                         (cube(0.8), ref.material((0.2, 0.8, 0.2)), Transform(translation=front_t)))
    back, front = [e for e, _ in world.get_component(Transform)][:2]
    world.add_component(back, Semantic("chair"))
    world.add_component(front, Semantic("table", id=7))
    cam = ref.camera((0.6, 0.9, 4.0), (0.0, 0.0, 0.0), aspect=W / H, znear=0.05)
    r = ref.renderer((W, H), keep_gbuffer=False, geometry=geometry)
    r.render(world, cam, outputs=("instance", "semantic"))
    out = r.read()
    corners = np.array([[x, y, z] for x in (-.5, .5) for y in (-.5, .5) for z in (-.5, .5)])
    masks = {}
    for e, t, s in ((back, back_t, 1.0), (front, front_t, 0.8)):
        masks[e] = _inside(_hull(cam.project_pixels(corners * s + t, W, H)), W, H)
    want = np.zeros((H, W), np.uint32)
    want[masks[back][0]] = back
    want[masks[front][0]] = front  # the front box is nearer everywhere it covers
    band = masks[back][1] | masks[front][1]
    got = out["instance"]
    assert got.dtype == np.uint32 and set(np.unique(got)) == {0, back, front}
    assert np.array_equal(got[~band], want[~band])
    for e in (back, front):
        assert abs(int((got == e).sum()) - int((want == e).sum())) <= int(band.sum())
    assert (got == front).sum() > 150 and (got == back).sum() > 100  # both visible, the back one in part
    sem = out["semantic"]
    assert np.array_equal(sem == 7, got == front) and np.array_equal(sem == 1, got == back)
    assert r.record.semantic_names == {1: "chair", 7: "table"}
    assert r.record.instance_names.keys() == {back, front}
    r.close()


@pytest.mark.gpu
@pytest.mark.parametrize("compute_tonemap", [False, True])
@pytest.mark.parametrize("transparent", [False, True])
def test_alpha_is_coverage_and_a_transparent_background_is_straight_alpha(ref, transparent, compute_tonemap,
                                                                          monkeypatch):
    """(Both tonemap variants, whatever the adapter's default: lighting_mode.default_compute_tonemap.)"""
    monkeypatch.setattr("benzin.render.renderer.default_compute_tonemap", lambda device: compute_tonemap)
    opaque = ref.material((0.8, 0.3, 0.2), unlit=True)
    glass = ref.material((0.1, 0.4, 0.9), unlit=True, alpha_mode="BLEND")
    glass.base_color_factor = (0.1, 0.4, 0.9, 0.25)
    world = ref.world_of((quad(1.0, plane="xy"), opaque, Transform(translation=np.array([-0.4, 0.0, 0.0]))),
                         (quad(1.0, plane="xy"), glass, Transform(translation=np.array([0.4, 0.0, 0.5]))))
    cam = ref.camera((0.0, 0.0, 3.0), (0.0, 0.0, 0.0), aspect=W / H, znear=0.05)
    r = ref.renderer((W, H), keep_gbuffer=False, transparent_background=transparent, background=(0.3, 0.3, 0.3))
    r.render(world, cam, outputs=("color", "alpha", "depth"))
    assert ("TONEMAP_CS" in r.plan.permutations["tonemap"][0].defines) == compute_tonemap
    out = r.read()
    alpha, color = out["alpha"].astype(int), out["color"]
    solid = np.isfinite(out["depth"])
    glass_only = (alpha > 0) & ~solid
    assert solid.sum() > 100 and glass_only.sum() > 100
    assert np.all(alpha[solid] == 255) and np.all(alpha[(alpha > 0) == False] == 0)  # noqa: E712
    assert np.all(np.abs(alpha[glass_only] - 64) <= 1)  # 0.25 over nothing
    from benzin.color import linear_to_srgb

    if transparent:
        assert np.array_equal(color[..., 3], out["alpha"])
        assert np.all(color[alpha == 0] == 0)
        straight = np.round(linear_to_srgb(np.array([0.1, 0.4, 0.9])) * 255)
        assert np.abs(color[glass_only][:, :3] - straight).max() <= 2  # un-premultiplied glass colour
    else:
        assert np.all(color[..., 3] == 255)
        assert np.all(np.abs(color[alpha == 0][:, :3].astype(int) - round(linear_to_srgb(0.3) * 255)) <= 1)
    r.close()


@pytest.mark.gpu
def test_a_depth_only_frame_runs_no_lighting_or_tonemap(ref):
    world, _ = _tilted_plane(ref)
    r = ref.renderer((W, H), keep_gbuffer=False)
    r.render(world, CAMERAS["perspective"](ref), outputs=("depth",))
    live = set(r.plan.live_passes)
    assert live == {"gbuffer", "depth.linear"}, live
    assert {"lighting", "tonemap"} <= set(r.plan.culled_passes) and "culled:" in r.describe()
    with pytest.raises(Exception, match="not rendered in the last frame"):
        r.read(("color",))
    r.close()


@pytest.mark.gpu
def test_depth_reprojects_onto_the_mesh(ref):
    """Rendered depth of a rotated box, lifted back to 3D with the OpenCV intrinsics and extrinsics of
    camera_cv (x = depth * K^-1 [u, v, 1], then world_from_camera_opencv), lies on the box: distance
    to its surface < 1e-4 of its size at every covered pixel away from the silhouette."""
    size = 1.3
    q = quat_from_axis_angle(np.array([0.3, 1.0, 0.2]) / np.linalg.norm([0.3, 1.0, 0.2]), 0.7)
    t = np.array([0.1, -0.2, 0.3])
    world = ref.world_of((cube(size), ref.material(), Transform(translation=t, rotation=q)))
    cam = ref.camera((1.0, 1.4, 4.2), (0.0, 0.0, 0.0), aspect=W / H, znear=0.05)
    r = ref.renderer((W, H), keep_gbuffer=False)
    r.render(world, cam, outputs=("depth",))
    z = r.read()["depth"].astype(np.float64)
    K = cam.intrinsics(W, H)
    v, u = np.indices((H, W)).astype(np.float64)
    rays = np.stack([u, v, np.ones_like(u)], -1) @ np.linalg.inv(K).T
    p_cam = rays * z[..., None]
    pose = cam.world_from_camera_opencv
    ok = ref.erode(np.isfinite(z), 1)
    p = p_cam[ok] @ pose[:3, :3].T + pose[:3, 3]
    from benzin.scene.mathutil import quat_to_matrix

    local = (p - t) @ quat_to_matrix(q)[:3, :3]  # into the box's frame
    dist = np.abs(np.abs(local).max(axis=1) - size / 2)  # distance to the surface, for points on it
    print(f"\nreprojection: max {dist.max() / size:.2e} of the size over {ok.sum()} pixels")
    assert ok.sum() > 300 and dist.max() < 1e-4 * size
    r.close()


@pytest.mark.gpu
def test_ssaa_leaves_depth_and_ids_unfiltered_and_filters_colour(ref, aa_ref):
    """antialias="ssaa4": depth, normals and ids are one sample of each 2x2 block -- exactly the values of
    a one-sample render at twice the size, at the sample under the pixel centre ([1::2, 1::2]), never a
    mean -- while hdr is the Blackman-Harris resolve of those samples and colour its tonemap."""
    from benzin.color import linear_to_srgb

    back_t, front_t = np.array([-0.35, 0.1, -1.0]), np.array([0.3, -0.1, 0.6])
    world = ref.world_of((cube(1.0), ref.material((0.8, 0.2, 0.2), unlit=True), Transform(translation=back_t)),
                         (cube(0.8), ref.material((0.2, 0.8, 0.2), unlit=True), Transform(translation=front_t)))
    world.add_component([e for e, _ in world.get_component(Transform)][0], Semantic("chair"))
    cam = ref.camera((0.6, 0.9, 4.0), (0.0, 0.0, 0.0), aspect=W / H, znear=0.05)
    names = ("color", "hdr", "depth", "normal", "instance", "semantic")
    one = ref.renderer((2 * W, 2 * H), keep_gbuffer=False)
    one.render(world, cam, outputs=names)
    big = one.read()
    one.close()
    r = ref.renderer((W, H), keep_gbuffer=False, antialias="ssaa4")
    r.render(world, cam, outputs=names)
    out = r.read()
    assert r.supersampling == 2 and "aa.resolve" in r.plan.live_passes
    r.close()
    for n in ("depth", "normal", "instance", "semantic"):
        assert out[n].shape[:2] == (H, W) and out[n].dtype == big[n].dtype, n
        assert np.array_equal(out[n], big[n][1::2, 1::2]), n  # bit for bit: the sample, not a mean
    ids = big["instance"].reshape(H, 2, W, 2)
    mixed = (ids.min(axis=(1, 3)) != ids.max(axis=(1, 3)))  # blocks where a mean of ids would be wrong
    assert mixed.sum() > 20
    want = aa_ref.ssaa_resolve(big["hdr"], 2)
    assert np.abs(out["hdr"] - want).max() <= 2e-3 * max(1.0, float(want.max()))  # fp16 target
    assert np.abs(out["hdr"] - big["hdr"][1::2, 1::2]).max() > 0.1  # edges mixed: a real filter
    srgb = np.round(linear_to_srgb(np.clip(want, 0.0, 1.0)) * 255)  # tonemap "none"
    assert np.abs(out["color"][..., :3].astype(np.float64) - srgb).max() <= 1


@pytest.mark.gpu
@pytest.mark.parametrize("geometry", ["raster", "visibility"])
def test_ids_beside_the_material_extension_target(ref, geometry):
    """Ids with a clearcoat (gb.ext) and an emissive (gb.emissive) material: the ids attachment comes after
    every G-buffer target (GB_IDS_LOCATION), so the instance image equals the one without extensions."""
    from benzin.scene.material_ext import Clearcoat

    def boxes(ext):
        kw = dict(clearcoat=Clearcoat(1.0, roughness=0.3)) if ext else {}
        return ref.world_of((cube(1.0), ref.material((0.8, 0.2, 0.2), **kw), Transform(translation=(-0.35, 0.1, -1.0))),
                            (cube(0.8), ref.material((0.2, 0.8, 0.2), emissive_factor=(0.5, 0.5, 0.5) if ext else
                                                     (0.0, 0.0, 0.0)), Transform(translation=(0.3, -0.1, 0.6))))

    cam = ref.camera((0.6, 0.9, 4.0), (0.0, 0.0, 0.0), aspect=W / H, znear=0.05)
    got = {}
    for ext in (False, True):
        r = ref.renderer((W, H), keep_gbuffer=False, geometry=geometry)
        r.render(boxes(ext), cam, outputs=("color", "instance"))
        assert ("gb.ext" in r.describe()) == ext
        got[ext] = r.read()["instance"]
        r.close()
    assert len(np.unique(got[True])) == 3 and np.array_equal(got[True] > 0, got[False] > 0)
    assert np.array_equal(np.unique(got[True], return_inverse=True)[1], np.unique(got[False], return_inverse=True)[1])
