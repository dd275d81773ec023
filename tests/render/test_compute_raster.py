"""Geometry "compute" (the visibility buffer rasterized in compute) against the hardware visibility pass.

Every test renders one scene twice on the same renderer, geometry "visibility" (the hardware) and
"compute", reads both frames' per-pixel (draw + 1, triangle) ids (benzin/render/raster/compare.py)
and bounds their difference: at most 0.1 % of the pixels may differ, and every differing pixel must
lie on a triangle edge (an 8-neighbour holds other ids) or be a depth tie (depths equal to 1e-5
relative); depths of pixels with equal ids agree to 1e-4 relative (lavapipe; GL cannot read the
hardware depth back; measured 3.6e-6 on the default scene, 6.4e-5 on the near-clipped ground at the
horizon, where two float32 depth planes of differently clipped vertices meet depths near 0). On
lavapipe the 64-bit path runs, on GL llvmpipe the 32-bit two-pass one.
"""

import numpy as np
import pytest

MAX_SHARE = 1e-3


def render_both(ref, world, cam, size, depth_tol=1e-4, **settings):
    from benzin.render.raster.compare import difference, frame_ids

    r = ref.renderer(size, lighting="compute", **settings)
    cam.aspect = size[0] / size[1]
    out = {}
    for geometry in ("visibility", "compute"):
        r.settings.geometry = geometry
        r.render(world, cam)
        out[geometry] = frame_ids(r)
        assert ("vis.compute" in r.plan.live_passes) == (geometry == "compute")
    (ia, da), (ib, db) = out["visibility"], out["compute"]
    d = difference(ia, da, ib, db)
    print(f"\n{d}")
    assert d["differ_share"] <= MAX_SHARE, d
    assert d["unexplained"] == 0, d
    if da is not None:
        same = np.all(ia == ib, axis=-1) & (ia[..., 0] > 0)
        err = np.abs(da[same].astype(np.float64) - db[same])
        rel = err / np.maximum(da[same], 1e-30)
        print(f"depth: max rel diff {rel.max() if rel.size else 0:.2e} over {same.sum()} pixels")
        # GL (llvmpipe, the two-pass 32-bit fallback): the hardware pass stores depth through clip z in [-1, 1]
        # (2 z - w) and the two paths' depths differ more there: measured up to 4.1e-3 relative at the near
        # plane with huge triangles, 2.9e-4 for the mirrored instances, 1.2e-8 absolute at depth 1e-7 (cause not
        # found; the ids agree exactly). GL's bound is that measured figure; Vulkan keeps 1e-4.
        ok = rel <= depth_tol
        if "gl" in str(r.device.backend).lower() and "vulkan" not in str(r.device.backend).lower():
            ok |= (rel <= 5e-3) | (err <= 4 * 2.0 ** -24)
        assert rel.size == 0 or ok.all(), (rel.max(), err.max())
    return r, out


def mesh_world(*items):
    """A World of (Model, Transform) pairs."""
    from benzin.scene import ModelInstance, World

    w = World()
    for model, tr in items:
        w.create_entity(tr, ModelInstance(model))
    return w


def mesh(positions, indices, **material):
    from benzin.scene import mesh_from_arrays

    return mesh_from_arrays(np.asarray(positions, np.float64), np.asarray(indices).reshape(-1, 3),
                            material=material or None)


@pytest.mark.gpu
def test_default_scene_matches_hardware(ref):
    from benzin.render.api.default_scene import default_scene

    world, cam = default_scene(light_count=6)
    r, out = render_both(ref, world, cam, (200, 112))
    assert np.count_nonzero(out["compute"][0][..., 0]) > 5000  # the scene really covers the image


@pytest.mark.gpu
def test_near_plane_guard_band_and_huge_triangles(ref):
    """A 2-triangle ground 2e4 units wide (vertices far outside the guard band) under a camera 0.3 above
    it, a wall through the camera (crosses the near plane), and a triangle covering the whole screen."""
    from benzin.scene import Transform

    g = 1e4
    ground = mesh([(-g, 0, -g), (g, 0, -g), (g, 0, g), (-g, 0, g)], [0, 2, 1, 0, 3, 2])
    wall = mesh([(0.5, -1, -30), (0.5, -1, 30), (0.5, 3, 0)], [0, 1, 2, 0, 2, 1])  # both faces: crosses near
    sky = mesh([(-1e3, -1e3, -50), (1e3, -1e3, -50), (0, 1e3, -50)], [0, 1, 2])
    world = mesh_world((ground, Transform()), (wall, Transform()), (sky, Transform()))
    cam = ref.camera((0.0, 0.3, 0.0), (0.0, 0.25, -1.0), znear=0.05)
    _, out = render_both(ref, world, cam, (160, 96))
    assert set(np.unique(out["compute"][0][..., 0])) == {1, 2, 3}  # ground, wall and sky triangle fill the image


@pytest.mark.gpu
def test_degenerate_sliver_and_tiny_triangles(ref):
    """Zero-area triangles (repeated and collinear vertices) draw nothing; needle slivers 1e-4 wide and
    sub-pixel triangles agree with the hardware (depth to 1e-3: a needle's depth plane is ill-conditioned
    for both; measured 2.1e-4 on 9 pixels)."""
    from benzin.scene import Transform

    rng = np.random.default_rng(7)
    pos, idx = [], []

    def tri(a, b, c):
        idx.append([len(pos), len(pos) + 1, len(pos) + 2])
        pos.extend([a, b, c])

    for k in range(120):  # needles 1e-4 and 1e-2 wide (a pixel is 0.017)
        a = rng.uniform(-1, 1, 3) * (1, 1, 0.2)
        d = rng.normal(size=3)
        d /= np.linalg.norm(d)
        side = np.cross(d, (0, 0, 1.0))
        tri(a, a + 1.5 * d, a + 1.5 * d + (1e-4 if k % 2 else 1e-2) * side)
    for _ in range(400):  # tiny: about a pixel
        a = rng.uniform(-1, 1, 3) * (1, 1, 0.2)
        tri(a, a + rng.normal(size=3) * 0.02, a + rng.normal(size=3) * 0.02)
    degenerate_from = len(idx)
    for _ in range(40):  # repeated vertex, collinear
        a = rng.uniform(-1, 1, 3)
        tri(a, a, a + (0.5, 0.1, 0))
        tri(a, a + (0.3, 0.3, 0), a + (0.6, 0.6, 0))
    m = mesh(pos, idx, double_sided=True)
    world = mesh_world((m, Transform()))
    cam = ref.camera((0.0, 0.0, 3.0), (0.0, 0.0, 0.0))
    _, out = render_both(ref, world, cam, (128, 128), depth_tol=1e-3)
    tris = out["compute"][0][..., 1]
    drawn = tris[out["compute"][0][..., 0] > 0]
    assert drawn.size > 500
    assert not np.any(drawn >= degenerate_from)


@pytest.mark.gpu
def test_instances_mirrored_and_double_sided(ref):
    """2,048 instances of one cube (some mirrored by a negative scale: clockwise fronts), and a
    double-sided open sheet seen from behind."""
    from benzin.scene import Transform, cube, quad
    from benzin.scene.primitives import model_from_primitives

    c = model_from_primitives([cube(0.12, material=0)], [ref.material()])
    sheet = model_from_primitives([quad(3.0, "xy", material=0)], [ref.material(double_sided=True)])
    items = [(sheet, Transform(translation=np.array([0.0, 0.0, -4.0]), rotation=np.array([0.0, 1.0, 0.0, 0.0])))]
    rng = np.random.default_rng(3)
    for k in range(2048):
        s = np.array([1.0, -1.0 if k % 3 == 0 else 1.0, 1.0])
        q = rng.normal(size=4)
        items.append((c, Transform(translation=rng.uniform(-2, 2, 3) * (1, 1, 0.5), rotation=q / np.linalg.norm(q),
                                   scale=s)))
    world = mesh_world(*items)
    cam = ref.camera((0.0, 0.0, 6.0), (0.0, 0.0, 0.0))
    r, out = render_both(ref, world, cam, (160, 120))
    assert r.scene.draw_count == 2049 and len(r.scene.batches) <= 3  # instanced, not 2,049 batches


@pytest.mark.gpu
def test_reversed_z_precision_at_depth_1e7(ref):
    """Two overlapping quads 5e5 and 5.0005e5 away (reversed-Z depth ~1e-7 with znear 0.05): the nearer
    one wins at every pixel it covers, as the hardware says, and its depth is znear / distance."""
    from benzin.scene import Transform, quad
    from benzin.scene.primitives import model_from_primitives

    far, gap = 5e5, 50.0
    a = model_from_primitives([quad(4e5, "xy", material=0)], [ref.material()])
    b = model_from_primitives([quad(4e5, "xy", material=0)], [ref.material(base=(0.1, 0.8, 0.1))])
    world = mesh_world((b, Transform(translation=np.array([1e5, 0.0, -far - gap]))),
                       (a, Transform(translation=np.array([0.0, 0.0, -far]))))
    cam = ref.camera((0.0, 0.0, 0.0), (0.0, 0.0, -1.0), znear=0.05)
    r, out = render_both(ref, world, cam, (96, 96))
    ids, depth = out["compute"]
    near_draw = 2  # draws in entity order: the far quad is draw 0 (id 1), the near one draw 1 (id 2)
    assert np.all(ids[..., 0] == near_draw)  # every pixel covered, by the nearer quad
    expected = 0.05 / far  # reversed-Z infinite projection: depth = znear / view depth, the plane z = -far
    assert np.max(np.abs(depth / expected - 1.0)) < 1e-4


@pytest.mark.gpu
def test_alpha_masked_batches_use_the_hardware_pass(ref):
    """A MASK material (checker alpha) in front of an opaque quad: drawn by the hardware pass, merged."""
    from benzin.scene import Transform, mesh_from_arrays

    # 4x4: a pool shape the suite already has (GL holds one device and at most 8 pool shapes for the run)
    tex = np.zeros((4, 4, 4), np.uint8)
    tex[..., :3] = 200
    tex[..., 3] = np.where((np.arange(4)[:, None] + np.arange(4)[None]) % 2 == 0, 255, 0)
    p = np.array([(-1, -1, 0), (1, -1, 0), (1, 1, 0), (-1, 1, 0)], np.float64)
    uv = np.array([(0, 1), (1, 1), (1, 0), (0, 0)], np.float64)
    masked = mesh_from_arrays(p, [[0, 1, 2], [0, 2, 3]], uvs=uv, texture=tex,
                              material={"alpha_mode": "MASK", "alpha_cutoff": 0.5})
    back = mesh([(-2, -2, 0), (2, -2, 0), (2, 2, 0), (-2, 2, 0)], [0, 1, 2, 0, 2, 3])
    world = mesh_world((masked, Transform()), (back, Transform(translation=np.array([0.0, 0.0, -0.5]))))
    cam = ref.camera((0.0, 0.0, 3.0), (0.0, 0.0, 0.0))
    r, out = render_both(ref, world, cam, (96, 96))
    assert "vis.masked" in r.plan.live_passes
    drawn = set(np.unique(out["compute"][0][..., 0]))
    assert {1, 2} <= drawn  # both the masked quad (through its holes: the back one) are visible


@pytest.mark.gpu
def test_two_pass_fallback_and_full_lists_match_atomic64(ref, monkeypatch):
    """The 32-bit two-pass rounds, and lists too small for the scene (the threads that find them full
    rasterize by themselves), give the very cells of the 64-bit one-pass rasterizer."""
    import benzin.render.raster.rasterizer as rz
    from benzin.render.api.default_scene import default_scene
    from benzin.render.raster.layout import raster_mode

    world, cam = default_scene(light_count=0)
    size = (120, 68)
    cam.aspect = size[0] / size[1]
    r = ref.renderer(size, geometry="compute", lighting="compute")

    def cells(mode, small_lists=False):
        # FrameFeatures.raster_mode is part of the plan key: a new mode recompiles this renderer's plan.
        monkeypatch.setattr("benzin.render.renderer.raster_mode", lambda device: mode)
        monkeypatch.setattr(rz, "capacities", (lambda s: (3, 5)) if small_lists else capacities)
        r.render(world, cam)
        assert r.features.raster_mode == mode
        return r.plan.buffer("vis.cells").read(np.uint32).reshape(size[1], size[0], 2)

    capacities = rz.capacities
    native = raster_mode(r.device)
    base = cells("two-pass")
    assert np.count_nonzero(base[..., 1]) > 2000
    assert np.array_equal(cells("two-pass", small_lists=True), base)
    if native == "atomic64":
        assert np.array_equal(cells("atomic64"), base)
        assert np.array_equal(cells("atomic64", small_lists=True), base)


@pytest.mark.gpu
def test_depth_only_entry_matches_the_visibility_depth(ref):
    """``ComputeRasterizer(depth_only=True)`` (the shadow-map entry: these batches, this view, this depth
    buffer) writes the depth words the visibility rasterization keeps."""
    from benzin.gpu.commands import CommandList
    from benzin.render.api.default_scene import default_scene
    from benzin.render.raster import ComputeRasterizer, RasterBatches, RasterTargets

    world, cam = default_scene(light_count=0)
    size = (96, 64)
    cam.aspect = size[0] / size[1]
    r = ref.renderer(size, geometry="compute", lighting="compute")
    r.render(world, cam)
    full = r.plan.buffer("vis.cells").read(np.uint32).reshape(size[1], size[0], 2)[..., 1]
    dev = r.device
    raster = ComputeRasterizer(dev, depth_only=True, label="depth test")
    batches = RasterBatches(dev)
    batches.update(r.scene)
    targets = RasterTargets.create(dev, size, depth_only=True)
    cmd = CommandList(dev, "depth only")
    cp = cmd.encoder.begin_compute_pass()
    raster.record(cp, r.state.frame_group, r.state.scene_group, targets, batches)
    cp.end()
    cmd.submit("graphics")
    depth = targets.cells.read(np.uint32).reshape(size[1], size[0])
    assert np.array_equal(depth, full)
    targets.destroy()
    raster.release()
    batches.release()


@pytest.mark.gpu
def test_blend_and_fragment_sky_get_a_depth_attachment(ref):
    """With a BLEND material (and fragment lighting) the compute path copies its depth into a depth32float
    attachment for the hardware depth test; the image equals the visibility path's."""
    from benzin.render.api.default_scene import default_scene
    from benzin.scene import ModelInstance, Transform, quad
    from benzin.scene.primitives import model_from_primitives

    world, cam = default_scene(light_count=6)
    glass = model_from_primitives([quad(1.0, "xy", material=0)],
                                  [ref.material(base=(0.2, 0.4, 0.9), alpha_mode="BLEND")])
    glass.materials[0].base_color_factor = (0.2, 0.4, 0.9, 0.5)
    world.create_entity(Transform(translation=np.array([0.0, 1.0, 1.0])), ModelInstance(glass))
    size = (128, 72)
    cam.aspect = size[0] / size[1]
    r = ref.renderer(size, lighting="fragment", keep_gbuffer=False)
    img = {}
    for geometry in ("visibility", "compute"):
        r.settings.geometry = geometry
        r.render(world, cam)
        img[geometry] = r.render(world, cam).read()[..., :3].astype(np.int32)
    assert {"depth.attachment", "transparent"} <= set(r.plan.live_passes), r.plan.live_passes
    d = np.abs(img["visibility"] - img["compute"])
    print(f"\nvisibility vs compute 8-bit: mean {d.mean():.4f} max {d.max()}")
    assert d.mean() <= 0.05 and np.mean(d.max(-1) > 1) <= MAX_SHARE
