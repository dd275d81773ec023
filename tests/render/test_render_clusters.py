"""Clustered light culling is exact: for every pixel, the clustered sum of the punctual lights equals the
brute-force sum over every light (the "cluster_error" view computes both in float32 in the consumers
themselves: compute lighting, fragment lighting, transparent forward pass), on random light fields and
the stiff cases: lights without range, of range 1e-6, behind the eye and across the near plane, the eye
inside light spheres, thousands of lights at one point, ranges reaching every pixel, orthographic
cameras, reversed-Z with an infinite and a finite far plane, the irradiance cutoff, a field 1e6 m from the
origin (camera-relative light positions: dropping their lo halves there misses lights, 2.3e-2). Tolerance: 1e-4
relative per channel (float32 summation order gives ~1e-6). Plus: the lit image against the float64
glTF BRDF, the memory bound, and the lights-per-pixel statistics and heat map against float64 counts.
"""

from __future__ import annotations

import zlib

import numpy as np
import pytest

from benzin.render.clusters import ClusterGrid, index_capacity, light_capacity
from benzin.scene import OrthographicCamera, PointLightArray, SpotLight, Transform, World, ModelInstance
from benzin.scene.primitives import model_from_primitives, quad, uv_sphere

pytestmark = pytest.mark.gpu
SIZE = (48, 36)
TOL = 1e-4


def field_world(ref, lights: dict, spots: int = 0, blend: bool = False, offset=(0.0, 0.0, 0.0)):
    """A 12 m floor, three spheres and the PointLightArray ``lights`` (positions, colors, intensities, ranges);
    the floor and spheres moved by ``offset`` (the lights' positions are taken as given)."""
    offset = np.asarray(offset, np.float64)
    floor = quad(12.0, plane="xz")
    sphere = uv_sphere(0.5, 12, 24)
    items = [(floor, ref.material((0.7, 0.7, 0.7), roughness=0.6), Transform(translation=offset))]
    items += [(sphere, ref.material((0.8, 0.4, 0.2), metallic=0.5, roughness=0.3),
               Transform(translation=np.array([x, 0.5, 0.0]) + offset)) for x in (-1.5, 0.0, 1.5)]
    if blend:
        glass = quad(3.0, plane="xy")
        items.append((glass, ref.material((0.3, 0.6, 0.9), roughness=0.2, alpha_mode="BLEND"),
                      Transform(translation=np.array([0.0, 1.0, 2.0]))))
    w = ref.world_of(*items)
    w.create_entity(Transform(), PointLightArray(**lights))
    for k in range(spots):
        w.create_entity(Transform.from_euler(-1.2, 0.3 * k, translation=np.array([k - 1.0, 2.5, 1.0])),
                        SpotLight(color=(1.0, 0.9, 0.7), intensity=8.0, range=6.0, inner_cone_angle=0.2,
                                  outer_cone_angle=0.6))
    return w


def random_lights(rng, n, spread=5.0, lo=0.2, hi=2.0, height=(0.0, 2.0)):
    return {"positions": np.column_stack([rng.uniform(-spread, spread, n), rng.uniform(*height, n),
                                          rng.uniform(-spread, spread, n)]),
            "colors": rng.uniform(0.2, 1.0, (n, 3)), "intensities": rng.uniform(0.05, 0.5, n),
            "ranges": rng.uniform(lo, hi, n)}


def stiff_lights(rng, eye, forward):
    """Unranged, range 1e-6 and 0, behind the eye, across the near plane, around the eye, plus a random field."""
    parts = [random_lights(rng, 600)]
    unranged = random_lights(rng, 30)
    unranged["ranges"][:] = 0.0
    unranged["intensities"] *= 0.2
    tiny = random_lights(rng, 200, lo=1e-6, hi=1e-6)
    tiny["positions"][:100] = eye + forward * 0.06 + rng.normal(0, 0.01, (100, 3))  # at the near plane
    behind = random_lights(rng, 300, lo=0.5, hi=3.0)
    behind["positions"] = eye - forward * rng.uniform(0.1, 2.5, (300, 1)) + rng.normal(0, 0.5, (300, 3))
    near = random_lights(rng, 200, lo=0.01, hi=0.6)
    near["positions"] = eye + forward * rng.uniform(-0.1, 0.2, (200, 1)) + rng.normal(0, 0.2, (200, 3))
    around = random_lights(rng, 60, lo=3.0, hi=8.0)  # the eye is inside every one of these spheres
    around["positions"] = eye + rng.normal(0, 0.3, (60, 3))
    parts += [unranged, tiny, behind, near, around]
    return {k: np.concatenate([p[k] for p in parts]) for k in parts[0]}


def cluster_error(ref, world, cam, lighting="compute", size=SIZE, **settings):
    r = ref.renderer(size, lighting=lighting, view="cluster_error", **settings)
    r.render(world, cam, want_hdr=True)
    err = r.read_hdr()[..., :3].astype(np.float64)
    r.close()
    return err


def light_stats(ref, world, cam, size=SIZE, **settings):
    from benzin.render.renderer import Renderer
    from benzin.render.settings import RenderSettings

    r = Renderer(None, size, RenderSettings(**settings), timers=False, cluster_stats=True)
    r.render(world, cam)
    stats = r.cluster_statistics()
    r.close()
    return stats


def _case(ref, name):
    rng = np.random.default_rng(zlib.crc32(name.encode()))
    cam = ref.camera((0.0, 3.0, 6.0), (0.0, 0.5, 0.0), aspect=SIZE[0] / SIZE[1], znear=0.05)
    settings = {}
    if name == "random field":
        lights = random_lights(rng, 3000)
    elif name == "stiff cases":
        eye = np.array([0.0, 3.0, 6.0])
        fwd = np.array([0.0, -2.5, -6.0]) / np.linalg.norm([0.0, -2.5, -6.0])
        lights = stiff_lights(rng, eye, fwd)
        return field_world(ref, lights, spots=3), cam, settings, 60
    elif name == "5000 lights at one point":
        lights = random_lights(rng, 5000, lo=1.5, hi=1.5)
        lights["positions"][:] = (0.3, 0.8, 0.9)
        lights["intensities"] *= 0.01
        return field_world(ref, lights), cam, settings, 5000
    elif name == "every light reaches every pixel":
        lights = random_lights(rng, 400, lo=1e6, hi=1e6)
        lights["intensities"] *= 0.05
        return field_world(ref, lights), cam, settings, 400
    elif name == "orthographic":
        lights = random_lights(rng, 2000)
        cam = OrthographicCamera(5.0, 5.0 * SIZE[1] / SIZE[0], 0.0, 40.0)
        cam.look_at((3.0, 8.0, 6.0), (0.0, 0.0, 0.0))
    elif name == "finite far, cutoff":
        lights = random_lights(rng, 1500)
        lights["ranges"][::3] = 0.0  # unranged: culled where I / d^2 < cutoff
        cam = ref.camera((0.0, 3.0, 6.0), (0.0, 0.5, 0.0), aspect=SIZE[0] / SIZE[1], znear=0.05, zfar=9.0)
        settings = {"light_cutoff": 0.05}
    elif name == "1e6 m from the origin":  # camera-relative: the lists stay exact far out
        offset = np.array([1e6 + 0.37, 2e5, -7e5 + 0.11])
        lights = random_lights(rng, 3000)
        lights["positions"] += offset
        cam = ref.camera(offset + (0.0, 3.0, 6.0), offset + (0.0, 0.5, 0.0), aspect=SIZE[0] / SIZE[1], znear=0.05)
        return field_world(ref, lights, offset=offset), cam, settings, 1
    elif name == "grazing, far field":
        lights = random_lights(rng, 4000, spread=6.0, lo=0.1, hi=0.8, height=(0.0, 0.3))
        cam = ref.camera((0.0, 0.4, 6.5), (0.0, 0.2, -6.0), aspect=SIZE[0] / SIZE[1], znear=0.01)
    return field_world(ref, lights), cam, settings, 1


CASES = ["random field", "stiff cases", "5000 lights at one point", "every light reaches every pixel", "orthographic",
         "finite far, cutoff", "grazing, far field", "1e6 m from the origin"]


@pytest.mark.parametrize("name", CASES)
def test_compute_lighting_equals_brute_force(ref, name):
    world, cam, settings, max_at_least = _case(ref, name)
    stats = light_stats(ref, world, cam, **settings)
    assert stats["lights_mean"] >= 1.0 and stats["lights_max"] >= max_at_least, stats  # the lights do reach
    err = cluster_error(ref, world, cam, "compute", light_loop="direct", **settings)
    assert err.max() <= TOL, f"{name}: clustered vs brute force, max relative error {err.max():.3g}"


@pytest.mark.parametrize("name, lighting, loop", [("random field", "compute", "compacted"),
                                                  ("stiff cases", "compute", "compacted"),
                                                  ("5000 lights at one point", "compute", "compacted"),
                                                  ("random field", "fragment", "direct"),
                                                  ("stiff cases", "fragment", "compacted"),
                                                  ("orthographic", "fragment", "direct")])
def test_other_consumers_and_light_loops_equal_brute_force(ref, name, lighting, loop):
    world, cam, settings, _ = _case(ref, name)
    err = cluster_error(ref, world, cam, lighting, light_loop=loop, **settings)
    assert err.max() <= TOL, f"{name}: clustered vs brute force, max relative error {err.max():.3g}"


def test_transparent_forward_pass_equals_brute_force(ref):
    rng = np.random.default_rng(7)
    world = field_world(ref, random_lights(rng, 2000), blend=True)
    cam = ref.camera((0.0, 1.5, 6.0), (0.0, 0.8, 0.0), aspect=SIZE[0] / SIZE[1], znear=0.05)
    for loop in ("direct", "compacted"):  # the glass layer adds its own error to the opaque one
        err = cluster_error(ref, world, cam, "compute", light_loop=loop)
        assert err.max() <= 2 * TOL, f"{loop}: max relative error {err.max():.3g}"


def test_a_cluster_beyond_65535_lights_is_exact(ref):
    """llvmpipe stops an invocation's loops after 65,535 iterations: the candidate loops take four a turn."""
    rng = np.random.default_rng(3)
    lights = random_lights(rng, 66_000, lo=2.0, hi=2.0)
    lights["positions"][:] = (0.0, 0.6, 0.8)
    lights["intensities"] *= 1e-4
    world = field_world(ref, lights)
    cam = ref.camera((0.0, 2.0, 3.0), (0.0, 0.5, 0.0), aspect=1.0, znear=0.05)
    for loop in ("direct", "compacted"):
        err = cluster_error(ref, world, cam, "compute", size=(8, 8), light_loop=loop)
        assert err.max() <= TOL, f"{loop}: max relative error {err.max():.3g}"


def test_compute_rasterized_frame_with_glass_equals_brute_force(ref):
    """Geometry "compute" (ids rasterized in compute, the cells resolve): the lighting reads its G-buffer,
    the transparent pass tests against the resolve's depth copy; both loops still match brute force."""
    rng = np.random.default_rng(13)
    world = field_world(ref, random_lights(rng, 2000), blend=True)
    cam = ref.camera((0.0, 1.5, 6.0), (0.0, 0.8, 0.0), aspect=SIZE[0] / SIZE[1], znear=0.05)
    for lighting, loop in (("compute", "compacted"), ("fragment", "direct")):
        err = cluster_error(ref, world, cam, lighting, geometry="compute", light_loop=loop)
        assert err.max() <= 2 * TOL, f"{lighting}, {loop}: max relative error {err.max():.3g}"


@pytest.mark.parametrize("lighting, geometry", [("compute", "auto"), ("fragment", "auto"), ("compute", "compute")])
def test_lit_floor_matches_float64_brdf(ref, lighting, geometry):
    """The clustered image against the glTF BRDF in float64, summed over every light that reaches."""
    rng = np.random.default_rng(11)
    n = 400
    lights = {"positions": np.column_stack([rng.uniform(-3, 3, n), rng.uniform(0.05, 0.6, n), rng.uniform(-3, 3, n)]),
              "colors": rng.uniform(0.2, 1.0, (n, 3)), "intensities": rng.uniform(0.05, 0.3, n),
              "ranges": rng.uniform(0.3, 1.5, n)}
    from benzin.color import srgb_to_linear

    base, rough = tuple(srgb_to_linear(np.array([200, 170, 140]) / 255.0)), 0.6  # exact 8-bit sRGB codes
    w = ref.world_of((quad(8.0, plane="xz"), ref.material(base, roughness=rough)))
    w.create_entity(Transform(), PointLightArray(**lights))
    size = (40, 30)
    cam = ref.camera((0.0, 4.0, 3.0), (0.0, 0.0, -0.5), aspect=size[0] / size[1], znear=0.05)
    r = ref.renderer(size, lighting=lighting, geometry=geometry)
    r.render(w, cam, want_hdr=True)
    img = r.read_hdr()[..., :3].astype(np.float64)
    r.close()
    eye, d = ref.pixel_rays(cam, *size)
    t = -eye[1] / d[..., 1]
    p = eye + d * t[..., None]
    on = (t > 0) & (np.abs(p[..., 0]) < 3.9) & (np.abs(p[..., 2]) < 3.9)
    n_up = np.broadcast_to([0.0, 1.0, 0.0], p.shape)
    expect = np.zeros_like(p)
    base8 = ref.srgb8_roundtrip(base)
    for i in range(n):
        to_l = lights["positions"][i] - p
        near = np.sum(to_l * to_l, axis=-1) < lights["ranges"][i] ** 2
        if near.any():
            expect[near] += ref.shade_point(base8, 0.0, ref.unorm8(rough), p[near], n_up[near], eye,
                                            lights["positions"][i], lights["colors"][i], lights["intensities"][i],
                                            rng=lights["ranges"][i])
    mask = ref.erode(on, 1)
    rel = np.abs(img - expect)[mask] / np.maximum(expect[mask], 1e-3)
    assert expect[mask].mean() > 0.05 and np.percentile(rel, 99) < 4e-3 and rel.max() < 1e-2, (rel.max(), rel.mean())


def test_index_buffer_holds_every_frame_and_unranged_lights_go_to_the_top_cell(ref):
    """Lights reaching everything are listed once (the top cell), whatever their number; a field's total
    stays within the index capacity, which no frame can exceed."""
    rng = np.random.default_rng(5)
    cam = ref.camera((0.0, 3.0, 6.0), (0.0, 0.5, 0.0), aspect=SIZE[0] / SIZE[1], znear=0.05)
    for lights, top_only in ((random_lights(rng, 2000, lo=0.0, hi=0.0), True), (random_lights(rng, 2000), False)):
        world = field_world(ref, lights)
        r = ref.renderer(SIZE, lighting="compute")
        r.render(world, cam)
        grid = ClusterGrid(*SIZE)
        offsets = r.plan.buffer("clusters.offsets").read(np.uint32)
        total, mask = int(offsets[grid.cells]), int(offsets[grid.cells + 1])
        assert total <= index_capacity(grid, light_capacity(2000))
        if top_only:
            assert total == 2000 and mask == 1 << (grid.levels - 1)
            top = grid.level_bases[-1]
            assert offsets[top + 1] - offsets[top] == 2000
        else:
            assert total >= 2000 and mask & 1
        r.close()


def test_statistics_and_heat_map_count_the_lights_that_reach(ref):
    from benzin.render.renderer import Renderer
    from benzin.render.settings import RenderSettings

    rng = np.random.default_rng(9)
    n = 300
    lights = {"positions": np.column_stack([rng.uniform(-3, 3, n), np.full(n, 0.1), rng.uniform(-3, 3, n)]),
              "colors": np.ones((n, 3)), "intensities": np.full(n, 0.1), "ranges": rng.uniform(0.4, 1.2, n)}
    w = ref.world_of((quad(8.0, plane="xz"), ref.material()))
    w.create_entity(Transform(), PointLightArray(**lights))
    size = (40, 30)
    cam = ref.camera((0.0, 5.0, 2.0), (0.0, 0.0, -0.3), aspect=size[0] / size[1], znear=0.05)
    eye, d = ref.pixel_rays(cam, *size)
    t = -eye[1] / d[..., 1]
    p = eye + d * t[..., None]
    on = (t > 0) & (np.abs(p[..., 0]) < 4) & (np.abs(p[..., 2]) < 4)
    d2 = np.sum((p[..., None, :] - lights["positions"]) ** 2, axis=-1)
    count = np.sum(d2 <= lights["ranges"] ** 2, axis=-1)
    r = Renderer(None, size, RenderSettings(view="lights", tonemap="none"), timers=False, cluster_stats=True)
    heat = r.render(w, cam).read()[..., :3].astype(np.float64) / 255.0
    r.settings.view = "final"
    r.render(w, cam)
    stats = r.cluster_statistics()
    r.close()
    assert abs(stats["pixels"] - int(on.sum())) <= 0.01 * on.sum()
    assert abs(stats["lights_mean"] - count[on].mean()) <= 0.01 * count[on].mean(), (stats, count[on].mean())
    assert stats["candidates_mean"] >= stats["lights_mean"]
    # The heat map: black off the floor, else the documented ramp (log2(n) / 10 across blue-cyan-green-yellow-red).
    t4 = np.clip(np.log2(np.maximum(count, 1)) / 10.0, 0, 1) * 4.0
    stops = np.array([[0, 0, 1], [0, 1, 1], [0, 1, 0], [1, 1, 0], [1, 0, 0]], np.float64)
    i = np.minimum(t4.astype(int), 3)
    ramp = stops[i] + (stops[i + 1] - stops[i]) * (t4 - i)[..., None]
    ramp[count == 0] = 0.0  # data views store the value itself as the 8-bit code (common_output.encode_data)
    close = np.all(np.abs(heat - np.where(on[..., None], ramp, 0.0)) <= 3 / 255, axis=-1)
    assert close.mean() >= 0.97, close.mean()


def test_more_lights_than_a_storage_binding_holds_is_one_clear_error():
    from benzin.errors import ConfigError
    from benzin.render.clusters import check_limits

    device = type("Limited", (), {"limits": {"max-storage-buffer-binding-size": 1 << 20}, "name": "tiny GPU"})()
    grid = ClusterGrid(64, 64)
    check_limits(device, grid, light_capacity(10_000), 10_000)
    with pytest.raises(ConfigError, match="50,000 punctual lights .* at most 16,384 lights"):
        check_limits(device, grid, light_capacity(50_000), 50_000)


@pytest.mark.parametrize("lighting", ["compute", "fragment"])
def test_light_window_equals_brute_force(ref, lighting):
    """light_loop "window" (clusters.py): up to WINDOW_LIGHTS lights copied on the GPU into a uniform array and
    every one shaded for every pixel from there, against the brute-force sum over the storage records: ranged and
    unranged points and spot cones (their records' every field), and the transparent pass (``blend``)."""
    from benzin.render.clusters import WINDOW_LIGHTS

    rng = np.random.default_rng(21)
    lights = random_lights(rng, WINDOW_LIGHTS - 3, spread=3.0, lo=1.0, hi=4.0)
    lights["ranges"][::4] = 0.0  # unranged
    world = field_world(ref, lights, spots=3, blend=True)
    cam = ref.camera((0.0, 1.5, 6.0), (0.0, 0.8, 0.0), aspect=SIZE[0] / SIZE[1], znear=0.05)
    r = ref.renderer(SIZE, lighting=lighting, view="cluster_error", light_loop="window")
    r.render(world, cam, want_hdr=True)
    err = r.read_hdr()[..., :3].astype(np.float64)
    assert r.lights.count == WINDOW_LIGHTS and r.features.light_loop == "window"  # (the frame took the window)
    r.close()
    assert err.max() <= 2 * TOL, f"max relative error {err.max():.3g}"  # (the glass layer adds its own, as above)


def test_light_window_follows_the_lights_from_frame_to_frame(ref):
    """One renderer: 1 light, then 5 moved and recoloured between frames, then WINDOW_LIGHTS + 1 (past the window:
    the clusters' loop), then WINDOW_LIGHTS again; each frame's sum against the brute-force sum of the same frame's
    records."""
    from benzin.render.clusters import WINDOW_LIGHTS, default_light_loop

    rng = np.random.default_rng(5)
    cam = ref.camera((0.0, 1.5, 6.0), (0.0, 0.8, 0.0), aspect=SIZE[0] / SIZE[1], znear=0.05)
    r = ref.renderer(SIZE, lighting="compute", view="cluster_error", light_loop="window")
    for n in (1, 5, 5, WINDOW_LIGHTS + 1, WINDOW_LIGHTS):
        world = field_world(ref, random_lights(rng, n, spread=3.0, lo=1.5, hi=4.0))  # (new records every frame)
        r.render(world, cam, want_hdr=True)
        err = r.read_hdr()[..., :3].astype(np.float64)
        want = "window" if n <= WINDOW_LIGHTS else default_light_loop(r.device)
        assert r.lights.count == n and r.features.light_loop == want
        # a window frame builds no clusters (nothing reads them); past the window the clusters' passes come back
        assert any(p.startswith("clusters.") for p in r.plan.live_passes) == (want != "window")
        assert err.max() <= TOL, f"{n} lights: max relative error {err.max():.3g}"
    r.close()


def test_light_window_is_chosen_for_small_sets_where_measured(device):
    """"auto" takes the window on llvmpipe for 1..WINDOW_LIGHTS lights only; asked for with more, the adapter's own
    loop."""
    from benzin.render.clusters import WINDOW_LIGHTS, default_light_loop, resolve_light_loop
    from benzin.render.lighting_mode import adapter_key

    window = "llvmpipe" in adapter_key(device)
    own = default_light_loop(device)
    assert resolve_light_loop(device, "auto", 0) == own and resolve_light_loop(device, "auto", WINDOW_LIGHTS + 1) == own
    assert resolve_light_loop(device, "auto", WINDOW_LIGHTS) == ("window" if window else own)
    assert resolve_light_loop(device, "window", 1) == "window"
    assert resolve_light_loop(device, "window", WINDOW_LIGHTS + 1) == own
    assert resolve_light_loop(device, "compacted", 3) == "compacted"
    # a frame that reads the clusters (the heat views, the statistics) never takes the window
    assert resolve_light_loop(device, "window", 1, reads_clusters=True) == own
    assert resolve_light_loop(device, "auto", 1, reads_clusters=True) == own
