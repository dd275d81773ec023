"""The HDR target's format (``RenderSettings.hdr_format``, render/hdr_format.py) against the float64 glTF BRDF.

The 8-bit image needs no float32 target: pre-exposure keeps what reaches rgba16float near the displayed
value (test_render_exposure.py). What rgba16float cannot hold is the scene-referred HDR read back
(``read_hdr``, outputs "hdr", EXR) when radiance x 2^EV leaves 6e-5..65000: a sphere under the sun and a
point light, intensities x k for k = 1e-8..1e8 at EV 0 (uncompensated), every lit pixel against float64:
  * rgba32float: within 2 % of float64 at every k (measured 1.06 % at every k: the worst, dim pixel's
    shading error, the same at every k), and the k-image / k within 1e-5 of the k = 1 image (measured 2.1e-7);
  * rgba16float (pixels 5e-4..1.2 x k): right only for k = 1e-2..1e4 (max 1.0 %), lost beyond: k = 1e8 is
    clamped to 65000 (99.9 % of the pixels > 2 % off), k = 1e-4 leaves the dimmest pixels below f16's
    smallest subnormal 6e-8 (read 0: 5.4 % of the pixels > 2 % off), k = 1e-8 reads 0 everywhere.
Every pass that writes or reads the HDR target (compute / fragment lighting, sky, transparent, transmission,
SSAA resolve, tonemap) runs with rgba32float and draws the rgba16float image within 1 level. Adapters without
float32-filterable / -blendable (OpenGL llvmpipe) refuse rgba32float with a ConfigError naming the setting.
"""

import numpy as np
import pytest

from benzin.errors import ConfigError
from benzin.render.settings import Sun
from benzin.scene import Environment, PointLight, Transform, uv_sphere
from benzin.scene.material_ext import Transmission

SIZE = (32, 32)
BASE = (0.8, 0.3, 0.2)
SUN_DIR = (-0.3, -1.0, -0.4)
LIGHT = np.array([1.4, 1.1, 2.0])
SWEEP = (1e-8, 1e-4, 1.0, 1e4, 1e8)


def supports_f32(device) -> bool:
    return device.has("float32-filterable") and device.has("float32-blendable")


def lit_sphere(ref, k, *extra):
    w = ref.world_of((uv_sphere(1.0, 64, 128), ref.material(BASE, 0.0, 0.5)), *extra)
    w.create_entity(Transform(translation=LIGHT.copy()), PointLight((1.0, 0.9, 0.8), 6.0 * k))
    return w, Sun(direction=SUN_DIR, color=(1.0, 1.0, 1.0), intensity=3.0 * k)


def reference(ref, cam):
    """Float64 radiance at k = 1 and the mask of lit sphere pixels (away from the silhouette)."""
    origins, dirs = ref.camera_rays(cam, *SIZE)
    eye, rough = ref.eye_of(cam), float(ref.unorm8(0.5))
    p, n, hit = ref.ray_sphere(origins, dirs, np.zeros(3), 1.0)
    b = ref.srgb8_roundtrip(BASE)
    want = (ref.shade_sun(b, 0.0, rough, p, n, eye, SUN_DIR, (1, 1, 1), 3.0)
            + ref.shade_point(b, 0.0, rough, p, n, eye, LIGHT, (1.0, 0.9, 0.8), 6.0))
    mask = ref.erode(hit & (-np.sum(n * dirs, -1) > 0.2), 2) & (want.max(-1) > 1e-3 * want.max())
    return want, mask


def read_hdr(r, world, cam, sun):
    r.settings = r.settings.copy(sun=sun)
    r.render(world, cam, want_hdr=True)
    return r.read_hdr()[..., :3].astype(np.float64)


@pytest.mark.gpu
def test_hdr_readback_over_the_radiance_range(ref, device):
    cam = ref.camera((0.0, 0.35, 3.5), (0.0, 0.0, 0.0))
    want, mask = reference(ref, cam)
    assert mask.sum() > 200
    errors = {}
    for fmt in ("rgba16float", "rgba32float"):
        if fmt == "rgba32float" and not supports_f32(device):
            with pytest.raises(ConfigError, match="hdr_format"):  # refused before anything is built ...
                ref.renderer(SIZE, lighting="compute", shadows="none", hdr_format=fmt)
            r = ref.renderer(SIZE, lighting="compute", shadows="none")
            r.settings = r.settings.copy(hdr_format=fmt)  # ... and when a live renderer is switched to it
            with pytest.raises(ConfigError, match="hdr_format"):
                r.render(*lit_sphere(ref, 1.0)[:1], cam)
            r.close()
            continue
        r = ref.renderer(SIZE, lighting="compute", shadows="none", hdr_format=fmt)
        images = {k: read_hdr(r, w, cam, sun) for k in SWEEP for w, sun in [lit_sphere(ref, k)]}
        assert r.plan.texture("hdr").format == fmt
        w, sun = lit_sphere(ref, 1e8)
        r.settings = r.settings.copy(sun=sun)
        r.render(w, cam, outputs=("hdr",))
        out = r.read()["hdr"]  # the outputs path: float32 either way, divided by 2^EV as read_hdr
        assert out.dtype == np.float32 and np.array_equal(out, images[1e8].astype(np.float32))
        for k, img in images.items():
            truth = float((np.abs(img[mask] / k - want[mask]) / want[mask]).max())
            same = float((np.abs(img[mask] / k - images[1.0][mask]) / images[1.0][mask]).max())
            errors[fmt, k] = truth
            print(f"\n{fmt} intensity x {k:g} at EV 0: max relative {truth:.2e} from float64, {same:.2e} from x 1")
            if fmt == "rgba32float":
                assert truth < 2e-2 and same < 1e-5, f"{fmt} x {k:g}: {truth:.2e} from float64, {same:.2e} from x 1"
        r.close()
    # what the 16-bit target loses (and so why the knob exists): clamped above 65000, flushed below 6e-8
    assert min(errors["rgba16float", k] for k in (1e-8, 1e-4, 1e8)) > 0.9
    assert max(errors["rgba16float", k] for k in (1.0, 1e4)) < 2e-2


@pytest.mark.gpu
@pytest.mark.parametrize("geometry, lighting, antialias",
                         [("raster", "compute", "ssaa4"), ("raster", "fragment", "none"),
                          ("forward", "compute", "ssaa4")])
def test_every_hdr_pass_with_rgba32float(ref, device, geometry, lighting, antialias):
    """Sky, BLEND, transmission, SSAA resolve, tonemap and the forward opaque pass on the 32-bit target: the
    16-bit image within 1 level, every HDR texture of the plan (hdr, hdr.samples, hdr.opaque) in the format."""
    if not supports_f32(device):
        with pytest.raises(ConfigError, match="hdr_format 'rgba32float'"):
            ref.renderer(SIZE, hdr_format="rgba32float").render(lit_sphere(ref, 1.0)[0],
                                                                 ref.camera((0, 0, 3), (0, 0, 0)))
        return
    sky = np.ones((8, 16, 3), np.float32) * np.linspace(2.0, 0.1, 8, dtype=np.float32)[:, None, None]
    cam = ref.camera((0.0, 0.35, 3.5), (0.0, 0.0, 0.0))
    images = {}
    for fmt in ("rgba16float", "rgba32float"):
        glass = ref.material((0.2, 0.5, 0.9), 0.0, 0.3, alpha_mode="BLEND")
        thin = ref.material((0.9, 1.0, 0.8), 0.0, 0.2, transmission=Transmission(1.0))
        w, sun = lit_sphere(ref, 1.0, *((uv_sphere(0.3, 16, 32), mat, Transform(translation=(x, 0.0, 1.4)))
                                        for mat, x in ((glass, -0.6), (thin, 0.6))))
        w.create_entity(Environment(sky))
        r = ref.renderer(SIZE, keep_gbuffer=geometry == "raster", geometry=geometry, lighting=lighting,
                         antialias=antialias, shadows="none", hdr_format=fmt, tonemap="neutral", sun=sun)
        images[fmt] = r.render(w, cam).read()[..., :3].astype(int)
        wanted = {"transparent", "transmission", "transmission.copy"} | (
            {"aa.resolve"} if antialias != "none" else set()) | (
            {"sky"} if lighting == "fragment" or geometry == "forward" else set()) | (
            {"forward"} if geometry == "forward" else set())
        assert wanted <= set(r.plan.live_passes), sorted(r.plan.live_passes)
        for name in ("hdr", "hdr.opaque") + (("hdr.samples",) if antialias != "none" else ()):
            assert r.plan.texture(name).format == fmt, name
        r.close()
    assert images["rgba16float"].std() > 10
    d = int(np.abs(images["rgba32float"] - images["rgba16float"]).max())
    print(f"\n{lighting} / {antialias}: rgba32float vs rgba16float max {d} levels")
    assert d <= 1


def test_hdr_files_keep_the_float32_range(tmp_path):
    """An HDR output is written half float only when that loses nothing (an rgba16float image), else float32."""
    from benzin.render.api.exr import hdr_half
    from benzin.render.api.files import _exr

    f16 = np.array([[[0.5, 65504.0, 6e-8]]], np.float16).astype(np.float32)
    f32 = np.array([[[1e6, 1.0 / 3.0, 1e-30]]], np.float32)
    assert hdr_half(f16) is True and hdr_half(f32) is None
    OpenEXR = pytest.importorskip("OpenEXR")  # float32 files need the exr extra
    _exr(tmp_path / "h.exr", f32, "hdr")
    with OpenEXR.File(str(tmp_path / "h.exr")) as f:
        assert np.array_equal(f.channels()["RGB"].pixels, f32)


def test_rgba32float_refused_without_the_features():
    from benzin.render.hdr_format import checked_hdr_format

    class NoF32:
        name = "test adapter"

        @staticmethod
        def has(feature):
            return feature != "float32-blendable"

    assert checked_hdr_format(NoF32, "rgba16float") == "rgba16float"
    with pytest.raises(ConfigError, match="hdr_format 'rgba32float' needs .*float32-blendable.*test adapter"):
        checked_hdr_format(NoF32, "rgba32float")
    with pytest.raises(ConfigError, match="unknown HDR format 'rgba8unorm'"):
        from benzin.render.settings import RenderSettings
        RenderSettings(hdr_format="rgba8unorm").validated()


@pytest.mark.gpu
@pytest.mark.parametrize("geometry", ["forward", "raster"])
def test_emission_keeps_the_float32_range_where_it_is_shaded_forward(ref, device, geometry):
    """An emitter of 1e8 (emissive_strength) reads back 1e8 on rgba32float when shaded forward; the deferred
    paths store emission in the G-buffer's half-float target and keep 65000 (the documented limit)."""
    if not supports_f32(device):
        pytest.skip("rgba32float needs float32-filterable and -blendable (refused on this adapter: tested above)")
    w = ref.world_of((uv_sphere(1.0, 16, 32), ref.material((0, 0, 0), 0.0, 0.5, emissive_factor=(1.0, 1.0, 1.0),
                                                            emissive_strength=1e8)))
    r = ref.renderer((16, 16), keep_gbuffer=geometry == "raster", geometry=geometry, hdr_format="rgba32float",
                     shadows="none")
    r.render(w, ref.camera((0.0, 0.0, 3.0), (0.0, 0.0, 0.0)), want_hdr=True)
    centre = float(r.read_hdr()[8, 8, 0])
    assert ("forward" in r.plan.live_passes) == (geometry == "forward")
    r.close()
    # (raster: 65000 stored in the emissive target, rg11b10ufloat where the adapter has it: 64512, its step there)
    want, tol = (1e8, 1e-3) if geometry == "forward" else (65000.0, 0.01)
    assert abs(centre / want - 1) < tol, centre
