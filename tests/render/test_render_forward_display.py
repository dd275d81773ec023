"""The forward pass writing the display target itself (FrameFeatures.forward_display; passes/forward.py
ForwardDisplay): the tonemap's operator and encode run in the forward fragment shader, the background comes from the
attachment's clear (under an environment: the sky, the pass's last draw). Checked against the same forward frame
drawn through the HDR target and the tonemap pass (``want_hdr`` keeps the HDR image, so that frame takes the
two-pass path), for every operator, an sRGB target (hardware encode) and an rgba8unorm one (the shader's encode), an
opaque and a transparent background. They differ by the HDR target's f16 rounding (the two-pass path rounds before
the tonemap) and the background's float64 tonemap: measured on lavapipe, max 1 level, in 0.4-8.9 % of the shaded
channels (ACES into rgba8unorm the most: its curve is steep where the f16 rounding moves values across an 8-bit
step; bound 10 %)."""

import numpy as np
import pytest

from benzin.render.frame_graph import DISPLAY_OUTPUTS
from benzin.render.passes.forward import ForwardDisplay


def test_clear_value_is_the_tonemapped_background():
    """The background's display value as the tonemap pass makes it: linear for an sRGB target (the GPU encodes
    the clear), encoded for others, zero with alpha 0 for a transparent background."""
    from benzin.color import linear_to_srgb
    from benzin.render.api.tonemap_cpu import tonemap

    bg = (0.2, 0.9, 3.0)  # as the HDR target stores it: f16 (default) or f32, then the operator
    lin = tonemap(np.float16(bg).astype(np.float64), 0.0, "aces")
    assert not np.allclose(lin, tonemap(np.array(bg), 0.0, "aces"), rtol=0, atol=1e-5)  # (the rounding shows)
    assert np.allclose(ForwardDisplay("rgba8unorm-srgb", "aces").clear_value(bg)[:3], lin, rtol=0, atol=1e-12)
    assert np.allclose(ForwardDisplay("rgba8unorm", "aces").clear_value(bg)[:3], linear_to_srgb(lin), atol=1e-12)
    lin32 = tonemap(np.float32(bg).astype(np.float64), 0.0, "aces")
    assert np.allclose(ForwardDisplay("rgba8unorm-srgb", "aces", hdr_format="rgba32float").clear_value(bg)[:3],
                       lin32, rtol=0, atol=1e-12)
    f16 = tuple(float(np.float16(x)) for x in bg[:2])
    assert ForwardDisplay("bgra8unorm-srgb", "none").clear_value(bg) == (*f16, 1.0, 1.0)
    assert ForwardDisplay("rgba8unorm", "neutral", transparent=True).clear_value(bg) == (0.0, 0.0, 0.0, 0.0)
    assert ForwardDisplay("rgba8unorm-srgb").defines().keys() == {"DISPLAY_OUT", "TONEMAP_OP"}
    assert "MANUAL_SRGB" in ForwardDisplay("rgba8unorm").defines()
    assert DISPLAY_OUTPUTS == {"color", "depth", "range"}


@pytest.mark.gpu
@pytest.mark.parametrize("tonemap", ["none", "reinhard", "aces", "neutral"])
@pytest.mark.parametrize("fmt", ["rgba8unorm-srgb", "rgba8unorm"])
@pytest.mark.parametrize("transparent", [False, True])
def test_fused_display_matches_the_tonemap_pass(ref, tonemap, fmt, transparent):
    from benzin.gpu.texture import COPY_SRC, SAMPLED, TARGET, Texture
    from benzin.scene import uv_sphere

    # a bright sun (highlights past 1 where the operators differ), a coloured background past 1 too
    world = ref.world_of((uv_sphere(0.6, 16, 32), ref.material(base=(0.9, 0.5, 0.2), roughness=0.3)))
    cam = ref.camera((0.0, 0.3, 3.0), (0.0, 0.0, 0.0), aspect=48 / 32)
    r = ref.renderer((48, 32), keep_gbuffer=False, geometry="forward", tonemap=tonemap, ambient=0.2,
                     background=(0.3, 0.6, 1.8), exposure=0.5, transparent_background=transparent)
    r.settings.sun.intensity = 6.0
    target = Texture(r.device, 48, 32, fmt, TARGET | SAMPLED | COPY_SRC)  # (with STORAGE: the compute tonemap's)
    fused = r.render(world, cam, target).read().astype(np.int32)
    assert r.plan.live_passes == ["shadow", "forward"]  # (the default sun casts) no HDR target, no tonemap pass
    two_pass = r.render(world, cam, target, want_hdr=True).read().astype(np.int32)
    assert r.plan.live_passes == ["shadow", "forward", "tonemap"]
    covered = np.any(two_pass[..., :3] != two_pass[0, 0, :3], axis=-1)  # (the corner is background)
    assert 0.1 < covered.mean() < 0.9 and two_pass[covered][:, :3].max() >= 200  # a sphere, bright somewhere
    d = np.abs(fused - two_pass)
    shaded = d[covered][:, :3]
    print(f"\n{tonemap} {fmt} transparent={transparent}: max {d.max()}, shaded channels differing "
          f"{(shaded > 0).mean():.4f}, background {d[~covered].max()}")
    # the background's two values are the same colour tonemapped in float64 and (after f16 rounding) float32: a
    # channel may sit one level apart everywhere (aces and neutral into sRGB did, 0.3 0.6 1.8 x 2^0.5)
    assert d.max() <= 1 and (shaded > 0).mean() <= 0.10
    assert np.array_equal(fused[..., 3], two_pass[..., 3])  # alpha: coverage, or opaque, as the tonemap writes
    if transparent:
        assert not fused[~covered].any() and (fused[covered][:, 3] == 255).all()  # background: colour 0, alpha 0
    else:
        assert (fused[..., 3] == 255).all() and fused[0, 0, :3].max() > 100  # the opaque, tonemapped background
    r.close()


@pytest.mark.gpu
def test_background_edits_target_swaps_and_a_storage_output(ref):
    """One plan through a new background (the clear is recomputed, not re-planned), a swapped target (the same
    image), and a storage output (the compute tonemap's, which may lack render-attachment usage) that keeps the
    tonemap pass: its image is the fused one within one level."""
    from benzin.gpu.texture import COPY_SRC, SAMPLED, STORAGE, TARGET, Texture
    from benzin.render.api.tonemap_cpu import tonemap
    from benzin.color import linear_to_srgb
    from benzin.scene import uv_sphere

    world = ref.world_of((uv_sphere(0.5, 12, 24), ref.material()))
    cam = ref.camera((0.0, 0.0, 3.0), (0.0, 0.0, 0.0))
    r = ref.renderer((24, 24), keep_gbuffer=False, geometry="forward", tonemap="aces", ambient=0.3)
    targets = [Texture(r.device, 24, 24, "rgba8unorm-srgb", TARGET | SAMPLED | COPY_SRC) for _ in range(2)]
    images = []
    for bg in ((0.1, 0.2, 0.3), (2.0, 0.05, 0.6)):
        r.settings.background = bg
        img = r.render(world, cam, targets[0]).read().astype(np.int32)
        want = np.round(linear_to_srgb(tonemap(np.float16(bg).astype(np.float64), 0.0, "aces")) * 255)
        assert np.abs(img[0, 0, :3] - want).max() <= 1 and img[0, 0, 3] == 255
        images.append(img)
        plan = r.plan
    assert r.plan is plan and "tonemap" not in r.plan.live_passes
    assert not np.array_equal(images[0][0, 0], images[1][0, 0])
    swapped = r.render(world, cam, targets[1]).read().astype(np.int32)
    assert np.array_equal(swapped, images[1])
    storage = Texture(r.device, 24, 24, "rgba8unorm", TARGET | SAMPLED | COPY_SRC | STORAGE)
    two_pass = r.render(world, cam, storage).read().astype(np.int32)
    assert "tonemap" in r.plan.live_passes
    assert np.abs(two_pass - images[1]).max() <= 1
    r.close()


@pytest.mark.gpu
@pytest.mark.parametrize("fmt", ["rgba8unorm-srgb", "rgba8unorm"])
def test_sky_is_the_fused_pass_last_draw(ref, fmt):
    """Under an environment the fused pass draws the sky itself, last (sky.wgsl with DISPLAY_OUT: the sky pass's
    triangle and depth test, tonemapped and encoded as the tonemap pass would): no sky or tonemap pass, and the
    image within one level of the HDR target + sky pass + tonemap pass frame, sky pixels and shaded ones alike."""
    from benzin.gpu.texture import COPY_SRC, SAMPLED, TARGET, Texture
    from benzin.scene import Environment, uv_sphere

    h, w = 16, 32  # a sky with a gradient and a bright band (values past 1: the operator matters)
    sky = np.zeros((h, w, 3), np.float32)
    sky[..., 0] = np.linspace(0.05, 2.5, w)[None, :]
    sky[..., 1] = np.linspace(0.3, 0.05, h)[:, None]
    sky[h // 2 - 2:h // 2 + 2, :, 2] = 4.0
    world = ref.world_of((uv_sphere(0.6, 16, 32), ref.material(base=(0.9, 0.5, 0.2), roughness=0.3)))
    world.create_entity(Environment(sky))
    cam = ref.camera((0.0, 0.3, 3.0), (0.0, 0.0, 0.0), aspect=48 / 32)
    r = ref.renderer((48, 32), keep_gbuffer=False, geometry="forward", tonemap="aces", shadows="none")
    target = Texture(r.device, 48, 32, fmt, TARGET | SAMPLED | COPY_SRC)
    first = r.render(world, cam, target).read().astype(np.int32)
    assert r.plan.live_passes == ["env.cubemap", "forward"]  # (the first frame builds the environment)
    fused = r.render(world, cam, target).read().astype(np.int32)
    assert r.plan.live_passes == ["forward"] and np.array_equal(first, fused)
    two_pass = r.render(world, cam, target, want_hdr=True).read().astype(np.int32)
    assert r.plan.live_passes == ["forward", "sky", "tonemap"]
    differs = np.any(fused[..., :3] != two_pass[..., :3], axis=-1)
    sky_px = two_pass[0:4, :, :3]  # the top rows: sky only
    assert np.ptp(sky_px[..., 0]) >= 8 and sky_px.max() > 150  # a sky with structure, bright somewhere
    d = np.abs(fused - two_pass)
    print(f"\nsky {fmt}: max {d.max()}, pixels differing {differs.mean():.4f}")
    assert d.max() <= 1 and differs.mean() <= 0.10 and (fused[..., 3] == 255).all()
    r.close()
