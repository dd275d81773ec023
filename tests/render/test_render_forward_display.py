"""The forward pass writing the display target itself (FrameFeatures.forward_display; passes/forward.py
ForwardDisplay): the tonemap's operator and encode run in the forward fragment shader, the background comes from
the attachment's clear. Checked against the same forward frame drawn through the HDR target and the tonemap pass
(``want_hdr`` keeps the HDR image, so that frame takes the two-pass path), for every operator, an sRGB target
(hardware encode) and an rgba8unorm one (the shader's encode), an opaque and a transparent background. They
differ by the HDR target's f16 rounding (the two-pass path rounds before the tonemap) and the background's
float64 tonemap: measured on lavapipe, max 1 level, in 0.4-8.9 % of the shaded channels (ACES into rgba8unorm
the most: its curve is steep where the f16 rounding moves values across an 8-bit step; bound 10 %)."""

import numpy as np
import pytest

from benzin.render.frame_graph import DISPLAY_OUTPUTS
from benzin.render.passes.forward import ForwardDisplay


def test_clear_value_is_the_tonemapped_background():
    """The background's display value as the tonemap pass makes it: linear for an sRGB target (the GPU encodes
    the clear), encoded for others, zero with alpha 0 for a transparent background."""
    from benzin.color import linear_to_srgb
    from benzin.render.api.tonemap_cpu import tonemap

    bg = (0.2, 0.9, 3.0)
    lin = tonemap(np.array(bg), 0.0, "aces")
    assert np.allclose(ForwardDisplay("rgba8unorm-srgb", "aces").clear_value(bg)[:3], lin)
    assert np.allclose(ForwardDisplay("rgba8unorm", "aces").clear_value(bg)[:3], linear_to_srgb(lin))
    assert ForwardDisplay("bgra8unorm-srgb", "none").clear_value(bg) == (0.2, 0.9, 1.0, 1.0)
    assert ForwardDisplay("rgba8unorm", "neutral", transparent=True).clear_value(bg) == (0.0, 0.0, 0.0, 0.0)
    assert ForwardDisplay("rgba8unorm-srgb").defines().keys() == {"DISPLAY_OUT", "TONEMAP_OP"}
    assert "MANUAL_SRGB" in ForwardDisplay("rgba8unorm").defines()
    assert DISPLAY_OUTPUTS == {"color", "depth", "range"}


@pytest.mark.gpu
@pytest.mark.parametrize("tonemap", ["none", "reinhard", "aces", "neutral"])
@pytest.mark.parametrize("fmt", ["rgba8unorm-srgb", "rgba8unorm"])
@pytest.mark.parametrize("transparent", [False, True])
def test_fused_display_matches_the_tonemap_pass(ref, tonemap, fmt, transparent):
    from benzin.gpu.texture import COPY_SRC, SAMPLED, STORAGE, TARGET, Texture
    from benzin.scene import uv_sphere

    # a bright sun (highlights past 1 where the operators differ), a coloured background past 1 too
    world = ref.world_of((uv_sphere(0.6, 16, 32), ref.material(base=(0.9, 0.5, 0.2), roughness=0.3)))
    cam = ref.camera((0.0, 0.3, 3.0), (0.0, 0.0, 0.0), aspect=48 / 32)
    r = ref.renderer((48, 32), keep_gbuffer=False, geometry="forward", tonemap=tonemap, ambient=0.2,
                     background=(0.3, 0.6, 1.8), exposure=0.5, transparent_background=transparent)
    r.settings.sun.intensity = 6.0
    usage = TARGET | SAMPLED | COPY_SRC | (STORAGE if fmt == "rgba8unorm" else 0)
    target = Texture(r.device, 48, 32, fmt, usage)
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
