"""The geometry mode "forward" (passes/forward.py): opaque batches shaded in one pass, no G-buffer.

Its analytic and reference-renderer checks sit with the other paths' (test_render_analytic.py,
test_render_oracle.py); here: the image against the raster G-buffer path, empty pixels, and the frames
that need a G-buffer falling back to raster (render/forward_mode.py), as describe() says.
"""

import numpy as np
import pytest

from benzin.render.forward_mode import forward_fallback, resolve_geometry


def test_frames_that_read_a_gbuffer_fall_back():
    assert forward_fallback("final", ("color",)) is None
    assert forward_fallback("final", ("color", "hdr", "alpha", "depth", "range")) is None
    assert "view 'normal'" in forward_fallback("normal", ("color",))
    assert "'instance'" in forward_fallback("final", ("color", "instance"))
    assert "no lit output" in forward_fallback("final", ("depth",))
    assert "kept" in forward_fallback("final", ("color",), keep_gbuffer=True)
    assert "points" in forward_fallback("final", ("color",), point_lines=True)
    assert resolve_geometry("visibility", "normal", ("color",)) == ("visibility", None)
    assert resolve_geometry("forward", "cluster_error", ("color",))[0] == "raster"
    # the adapter's default (auto) runs forward without punctual lights or with the light window's loop (measured
    # slower with the clusters' loop)
    assert resolve_geometry("forward", "final", ("color",), auto=True, lights=0) == ("forward", None)
    assert "16 punctual lights" in resolve_geometry("forward", "final", ("color",), auto=True, lights=16)[1]
    assert resolve_geometry("forward", "final", ("color",), auto=True, lights=16, window=True) == ("forward", None)
    assert "17 punctual lights in the window" in resolve_geometry("forward", "final", ("color",), auto=True, lights=17,
                                                                  window=True)[1]
    assert resolve_geometry("forward", "normal", ("color",), auto=True, lights=6, window=True)[0] == "raster"
    assert resolve_geometry("forward", "final", ("color",), auto=False, lights=16) == ("forward", None)


@pytest.mark.gpu
def test_forward_matches_raster_gbuffer_on_damaged_helmet(ref):
    """DamagedHelmet (five textures, normal map with tangents, emission), a sun and ambient 0.3: 8-bit output of
    forward vs the raster G-buffer. They differ only by the G-buffer's storage (base colour sRGB8,
    roughness/metallic unorm8, normals rg16float octahedral), which forward never rounds. Measured on lavapipe:
    96x96 mean 0.12/255, max 2; 256x256, 3 views: mean 0.09-0.11, p99 1, max 3-7 (the default scene, 240x135,
    192 lights and the sky: mean 0.11, p99 1, max 24 in 4 pixels of a normal-mapped highlight, 8 with xyz16f
    normals; docs/benchmarks.md). Bounds: mean <= 0.3, p99 <= 1, max <= 8, coverage equal, and the plan
    really switched paths."""
    from benzin.bench.scenes import fit_transform
    from benzin.render.api.default_scene import asset_path
    from benzin.scene import DirectionalLight, ModelInstance, World, load_model
    from benzin.scene.diagnostics import quiet

    with quiet():
        model = load_model(asset_path("DamagedHelmet.glb"))
    world = World()
    world.create_entity(fit_transform(model, (0.0, 0.0, 0.0), 2.0), ModelInstance(model))  # the orbit job's
    world.create_entity(DirectionalLight((1.0, 0.96, 0.9), 3.0, (-0.4, -0.8, -0.45), shadow=False))
    cam = ref.camera((2.26, 0.6, 2.26), (0.0, 0.0, 0.0))
    r = ref.renderer((96, 96), keep_gbuffer=False, ambient=0.3, tonemap="neutral")
    out = {}
    for geometry in ("raster", "forward"):
        r.settings.geometry = geometry
        out[geometry] = r.render(world, cam).read().astype(np.int32)
        live = set(r.plan.live_passes)
        assert ("forward" in live) == (geometry == "forward")
        assert not {"gbuffer", "lighting"} & live if geometry == "forward" else {"gbuffer", "lighting"} <= live
    assert "geometry forward," in r.describe()
    d = np.abs(out["raster"][..., :3] - out["forward"][..., :3])
    print(f"\nraster vs forward 8-bit: mean {d.mean():.3f} p99 {np.percentile(d, 99):.1f} max {d.max()}; image mean "
          f"{out['raster'][..., :3].mean():.1f}")
    assert (out["forward"][..., 3] == 255).mean() > 0.3 and out["raster"][..., :3].mean() > 20  # a lit helmet
    assert d.mean() <= 0.3 and np.percentile(d, 99) <= 1 and d.max() <= 8
    assert np.array_equal(out["raster"][..., 3], out["forward"][..., 3])
    r.close()


@pytest.mark.gpu
def test_empty_pixels_and_fallback(ref):
    """Without an environment the empty pixels hold the pre-exposed background, alpha 0, as on the raster
    path (forward clears to it: no pass shades them); a debug view runs raster and describe() says why."""
    from benzin.scene import uv_sphere

    world = ref.world_of((uv_sphere(0.5, 16, 32), ref.material()))
    cam = ref.camera((0.0, 0.0, 3.0), (0.0, 0.0, 0.0))
    r = ref.renderer((32, 32), keep_gbuffer=False, background=(0.25, 0.5, 1.5), exposure=1.0)
    hdr = {}
    for geometry in ("raster", "forward"):
        r.settings.geometry = geometry
        r.render(world, cam, outputs=("hdr", "alpha"))
        hdr[geometry], alpha = r.read()["hdr"], r.read()["alpha"]
        empty = alpha == 0
        assert empty[0, 0] and not empty[16, 16]
        assert np.allclose(hdr[geometry][empty], (0.25, 0.5, 1.5))  # read back scene-referred (before exposure)
    assert np.allclose(hdr["raster"], hdr["forward"], atol=2e-2)
    r.settings.view = "normal"
    r.render(world, cam)
    assert "gbuffer" in r.plan.live_passes
    assert "geometry raster (forward falls back: view 'normal' reads the G-buffer)" in r.describe()
    r.close()


@pytest.mark.gpu
@pytest.mark.parametrize("camera", ["perspective", "orthographic", "scaled orthographic"])
def test_forward_view_direction_matches_raster(ref, camera):
    """forward.wgsl takes the view direction at the rasterized point (lighting_shade.wgsl view_dir_at_point),
    the deferred lighting from the pixel's ray: the same direction for perspective and orthographic cameras,
    also when the camera matrix carries a scale (an orthographic world_from_view scaled x2 gave max 131/255
    before the backward axis was normalised; now 2). A glossy sphere under a sun, forward against raster (the
    G-buffer's quantisation apart): mean <= 0.3, max <= 8 levels."""
    from benzin.scene import DirectionalLight, OrthographicCamera, uv_sphere

    world = ref.world_of((uv_sphere(0.5, 24, 48), ref.material(roughness=0.25)))
    world.create_entity(DirectionalLight((1.0, 1.0, 1.0), 3.0, (-0.3, -0.4, -0.9), shadow=False))
    if camera == "perspective":
        cam = ref.camera((0.3, 0.2, 2.5), (0.0, 0.0, 0.0))
    else:
        cam = OrthographicCamera(0.7, 0.7, 0.05, 10.0)
        cam.look_at((0.3, 0.2, 2.5), (0.0, 0.0, 0.0))
        if camera == "scaled orthographic":
            cam.world_from_view = cam.world_from_view @ np.diag([2.0, 2.0, 2.0, 1.0])
    r = ref.renderer((48, 48), keep_gbuffer=False, tonemap="neutral", ambient=0.1)
    out = {}
    for geometry in ("raster", "forward"):
        r.settings.geometry = geometry
        out[geometry] = r.render(world, cam).read().astype(np.int32)
        assert ("forward" in r.plan.live_passes) == (geometry == "forward")
    d = np.abs(out["raster"][..., :3] - out["forward"][..., :3])
    assert out["raster"][..., :3].max() > 150  # the highlight is in the frame
    assert d.mean() <= 0.3 and d.max() <= 8, (d.mean(), d.max())
    r.close()


@pytest.mark.gpu
def test_forward_matches_raster_with_sun_shadows_and_a_mask(ref):
    """The frames "auto" sends forward on llvmpipe include sun shadows and alpha-MASK cut-outs: a checker
    quad (4x4 alpha texture, nearest sampler, half its squares cut) 1 m above a floor under a shadowing sun,
    forward against the raster G-buffer. Both must show the cut-out squares and the checker shadow on the
    floor, and agree (the G-buffer's quantisation apart): mean <= 0.3, p99 <= 2, max <= 8 levels."""
    from benzin.bench import shadow_scenes as S
    from benzin.scene import DirectionalLight, ModelInstance, Transform, World, quad
    from benzin.scene.model import Image, Material, Mesh, MeshInstance, Model, Sampler, TextureRef

    prim = quad(2.0, plane="xz")
    prim.material = 0
    tex = np.full((4, 4, 4), 200, np.uint8)
    i, j = np.meshgrid(np.arange(4), np.arange(4), indexing="ij")
    tex[..., 3] = np.where((i + j) % 2 == 0, 255, 0)
    mat = Material(metallic_factor=0.0, roughness_factor=0.9, alpha_mode="MASK", double_sided=True,
                   base_color_texture=TextureRef(image=0, sampler=0))
    checker = Model(path="checker MASK", meshes=[Mesh("q", [prim])], materials=[mat], images=[Image("a", tex)],
                    samplers=[Sampler(mag_filter="nearest", min_filter="nearest", mipmap_filter="nearest",
                                      use_mipmaps=False)], instances=[MeshInstance(0, np.eye(4))])
    world = World()
    S.add(world, quad(16.0, plane="xz"), S.grey())
    world.create_entity(Transform(translation=np.array([0.0, 1.0, 0.0])), ModelInstance(checker))
    world.create_entity(DirectionalLight(intensity=3.0, direction=(1.0, -1.0, 0.0)))  # shadow=True: its default
    cam = ref.camera((4.0, 3.0, 3.0), (0.5, 0.3, 0.0), yfov=np.radians(50.0))
    r = ref.renderer((96, 72), keep_gbuffer=False, tonemap="neutral", ambient=0.1)
    out = {}
    for geometry in ("raster", "forward"):
        r.settings.geometry = geometry
        out[geometry] = r.render(world, cam).read().astype(np.int32)[..., :3]
        live = set(r.plan.live_passes)
        assert ("forward" in live) == (geometry == "forward") and "shadow" in " ".join(live), live
    d = np.abs(out["raster"] - out["forward"])
    lum = out["raster"].mean(-1)
    assert np.percentile(lum, 95) - np.percentile(lum, 5) > 60  # lit floor, its checker shadow, the quad
    assert d.mean() <= 0.3 and np.percentile(d, 99) <= 2 and d.max() <= 8, (d.mean(), np.percentile(d, 99), d.max())
    r.close()
