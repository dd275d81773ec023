"""Compute (tiled, in-kernel sky) and fragment (fullscreen triangle + raster sky) lighting agree on the
default scene (192 point lights, the environment, emissive markers, the helmet's textures).

One renderer renders both (switching ``settings.lighting`` recompiles the plan, the scene upload is
shared). Bounds on the HDR buffers (float32 readback of rgba16float):
  * surfaces: |compute - fragment| <= 1e-3 x max(1, value) per channel (the same shader code path);
  * sky pixels (depth 0): <= 5e-3 x max(1, value) (two different sky implementations sampling the
    same cube; measured 9.4e-4 on lavapipe).
"""

import numpy as np
import pytest


@pytest.mark.gpu
def test_compute_and_fragment_agree_on_default_scene(ref):
    from benzin.render.api.default_scene import default_scene
    from benzin.render.renderer import Renderer
    from benzin.render.settings import RenderSettings

    world, cam = default_scene(light_count=192)
    size = (160, 90)
    cam.aspect = size[0] / size[1]
    r = Renderer(None, size, RenderSettings(lighting="compute", cube_size=64), timers=False, keep_gbuffer=True)
    out = {}
    for mode in ("compute", "fragment"):
        r.settings.lighting = mode
        r.render(world, cam, want_hdr=True)
        r.render(world, cam, want_hdr=True)  # second frame: cubes built, steady-state plan
        assert ("sky" in r.plan.live_passes) == (mode == "fragment")
        out[mode] = r.read_hdr()[..., :3].astype(np.float64)
        ref.assert_finite_hdr(out[mode], mode)
    covered = r.plan.texture("gb.material").read()[..., 3] == 255  # coverage channel (depth is not readable on GL)
    rel = np.abs(out["compute"] - out["fragment"]) / np.maximum(1.0, np.maximum(out["compute"], out["fragment"]))
    surf, sky = rel[covered], rel[~covered]
    print(f"\ncompute vs fragment: surfaces max {surf.max():.2e} mean {surf.mean():.2e}; "
          f"sky max {sky.max() if sky.size else 0:.2e} (x max(1, value))")
    assert surf.max() <= 1e-3
    assert sky.size == 0 or sky.max() <= 5e-3


@pytest.mark.gpu
def test_visibility_buffer_matches_raster_gbuffer_on_default_scene(ref):
    """The visibility-buffer path (raster ids + compute resolve) gives the raster G-buffer's image.

    Same scene as above (textured helmet with normal maps and tangents, emissive markers, sphere grid,
    192 lights). The paths differ only in storage precision (albedo rgba16float vs sRGB8, normals
    rgba16float vs rg16float), derivative estimation for texture LOD (analytic rays vs 2x2 quads) and
    sub-pixel coverage at triangle edges. Bounds on the 8-bit output: mean |diff| <= 0.5/255 and the
    99th percentile <= 3/255 (measured 0.09 and 1 on lavapipe); and the plan really switched paths.
    """
    from benzin.render.api.default_scene import default_scene
    from benzin.render.renderer import Renderer
    from benzin.render.settings import RenderSettings

    world, cam = default_scene(light_count=192)
    size = (240, 135)
    cam.aspect = size[0] / size[1]
    r = Renderer(None, size, RenderSettings(lighting="compute", cube_size=64), timers=False)
    out = {}
    for geometry in ("raster", "visibility"):
        r.settings.geometry = geometry
        r.render(world, cam)
        out[geometry] = r.render(world, cam).read()[..., :3].astype(np.int32)
        assert ("vis.resolve" in r.plan.live_passes) == (geometry == "visibility")
        assert ("gbuffer" in r.plan.live_passes) == (geometry == "raster")
    d = np.abs(out["raster"] - out["visibility"])
    print(f"\nraster vs visibility 8-bit: mean {d.mean():.3f} p99 {np.percentile(d, 99):.1f} max {d.max()}")
    assert d.mean() <= 0.5
    assert np.percentile(d, 99) <= 3
