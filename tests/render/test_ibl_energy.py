"""Image-based lighting against the glTF BRDF's own energy, in float64 (issue #10 item 3).

White furnace: white spheres (base colour 1) in a uniform environment of radiance 1 reflect exactly the
glTF BRDF's directional albedo at each pixel's N.V: int brdf(l, v) n.l dl. The reference integrates
conftest's float64 ``brdf_direct`` (the Sample Viewer's mix form, with the dielectric's 1 - F(v.h) on
the diffuse lobe) by a stratified mixture of GGX half-vector and cosine sampling, independently of the
DFG table's own integrator (benzin/render/environment/dfg.py). Before: the Karis 2014 mobile fit was
18 % low for a metal at roughness 0.5 and up to 47 % off at 1, and the dielectric's diffuse lobe
lacked its (1 - F) weight (+4-5 %).
"""

import numpy as np
import pytest

from benzin.render.environment import dfg
from benzin.render.settings import Sun
from benzin.scene import Environment, Transform, uv_sphere

ROUGHNESS = (0.0, 0.25, 0.5, 0.75, 1.0)
SIZE = (200, 80)


def furnace_albedo(ref, metallic, roughness, n_dot_v, n_t=128, n_p=32):
    """Directional albedo (float64) of a white glTF material at each of ``n_dot_v`` (1-D)."""
    roughness = max(roughness, 0.01)  # roughness 0 is the delta lobe's limit (alpha 1e-4: 1e-7 off it)
    alpha = roughness ** 2
    u = (np.arange(n_t) + 0.5) / n_t
    phi = (np.arange(n_p) + 0.5) / n_p * 2 * np.pi
    uu, pp = (a.ravel() for a in np.meshgrid(u, phi, indexing="ij"))
    # GGX half vectors and cosine-weighted directions around n = +z
    ct_h = np.sqrt((1 - uu) / (1 + (alpha ** 2 - 1) * uu))
    st_h = np.sqrt(1 - ct_h ** 2)
    h = np.stack([st_h * np.cos(pp), st_h * np.sin(pp), ct_h], -1)
    l_cos = np.stack([np.sqrt(uu) * np.cos(pp), np.sqrt(uu) * np.sin(pp), np.sqrt(1 - uu)], -1)
    n = np.array([0.0, 0.0, 1.0])
    out = []
    for nv in n_dot_v:
        v = np.array([np.sqrt(1 - nv * nv), 0.0, nv])
        l_ggx = 2 * (h @ v)[:, None] * h - v
        ls = np.concatenate([l_ggx, l_cos])
        hv = ls + v
        hh = hv / np.linalg.norm(hv, axis=-1, keepdims=True)
        n_h, v_h, n_l = hh[:, 2], np.abs(hh @ v), ls[:, 2]
        pdf = 0.5 * ref.d_ggx(n_h, alpha) * n_h / np.maximum(4 * v_h, 1e-300) + 0.5 * np.maximum(n_l, 0) / np.pi
        f = ref.brdf_direct(1.0, metallic, roughness, n, v, ls, 1.0)[:, 0]
        with np.errstate(divide="ignore", invalid="ignore"):
            out.append(float(np.mean(np.where(n_l > 0, f / pdf, 0.0))))
    return np.array(out)


def test_dfg_table_matches_the_brdf(ref):
    """The shipped table (f16 on the GPU, read bilinearly) against the float64 directional albedo."""
    table = dfg.load_table().astype(np.float16).astype(np.float64)
    n = dfg.TABLE_SIZE
    nv = np.array([0.1, 0.13, 0.21, 0.37, 0.55, 0.8, 1.0])
    worst = 0.0
    for r in (0.0, 0.1, 0.3, 0.5, 0.7, 1.0):
        x, y = nv * (n - 1), np.full_like(nv, r) * (n - 1)
        x0, y0 = np.minimum(x.astype(int), n - 2), np.minimum(y.astype(int), n - 2)
        fx, fy = (x - x0)[:, None], (y - y0)[:, None]
        t = ((table[y0, x0] * (1 - fx) + table[y0, x0 + 1] * fx) * (1 - fy)
             + (table[y0 + 1, x0] * (1 - fx) + table[y0 + 1, x0 + 1] * fx) * fy)
        metal = t[:, 0] + t[:, 1]
        dielectric = 0.96 * t[:, 2] + 0.04 * t[:, 0] + t[:, 1]
        worst = max(worst, np.abs(metal / furnace_albedo(ref, 1.0, r, nv, 256, 48) - 1).max(),
                    np.abs(dielectric / furnace_albedo(ref, 0.0, r, nv, 256, 48) - 1).max())
    print(f"\nDFG table: worst relative error {worst:.2e}")
    assert worst < 0.005


def furnace_errors(ref, geometry, **settings) -> dict:
    """(metallic, roughness) -> the worst relative error of a white sphere's pixels with N.V > 0.1 in a
    uniform environment of radiance 1 against the float64 directional albedo."""
    cols = len(ROUGHNESS)
    cam = ref.camera((0.0, 0.0, 12.0), (0.0, 0.0, 0.0), yfov=np.radians(20.0), aspect=SIZE[0] / SIZE[1])
    items, centres = [], []
    for row, metallic in enumerate((1.0, 0.0)):
        for col, r in enumerate(ROUGHNESS):
            c = np.array([(col - (cols - 1) / 2) * 0.85, (0.5 - row) * 0.85, 0.0])
            items.append((uv_sphere(0.4, 96, 192), ref.material((1.0, 1.0, 1.0), metallic, r),
                          Transform(translation=c)))
            centres.append((metallic, r, c))
    world = ref.world_of(*items)
    world.create_entity(Environment(np.ones((16, 32, 3), np.float32)))
    rend = ref.renderer(SIZE, geometry=geometry, sun=Sun(intensity=0.0), cube_size=32, **settings)
    rend.render(world, cam, want_hdr=True)
    hdr = rend.read_hdr()[..., :3].astype(np.float64)
    rend.close()
    origins, dirs = ref.camera_rays(cam, *SIZE)
    errors = {}
    for metallic, r, c in centres:
        _, normal, hit = ref.ray_sphere(origins, dirs, c, 0.4)
        nv = np.sum(normal * -dirs, -1)
        mask = ref.erode(hit, 1) & (nv > 0.1)
        grid = np.linspace(0.09, 1.0, 48)
        want = np.interp(nv[mask], grid, furnace_albedo(ref, metallic, r, grid))
        errors[metallic, r] = float(np.abs(hdr[mask] / want[:, None] - 1).max())
        print(f"\n{geometry} {settings} metallic {metallic:g} roughness {r:g}: {mask.sum()} px, "
              f"worst {errors[metallic, r]:.4f}")
    return errors


@pytest.mark.gpu
@pytest.mark.parametrize("geometry", ["raster", "visibility"])
def test_white_furnace(ref, geometry):
    """Every sphere pixel with N.V > 0.1 within 1 % of the float64 directional albedo."""
    assert max(furnace_errors(ref, geometry).values()) < 0.01


@pytest.mark.gpu
def test_white_furnace_of_the_dfg_fit(ref):
    """The ``dfg="fit"`` knob (Karis 2014's analytic fit, made for another G term and roughness mapping)
    against the same analytic furnace: its error measured (metal 47 % at roughness 1: the issue's figure),
    and the table's < 1 % beside it, so the setting is what changes the image."""
    fit = furnace_errors(ref, "raster", dfg="fit")
    print(f"\nfit: worst {max(fit.values()):.4f}, metal roughness 1 {fit[1.0, 1.0]:.4f}")
    assert 0.3 < fit[1.0, 1.0] < 0.6 and max(fit.values()) < 0.6


# --- the environment build's energy: int L dw of every cube level against the float64 equirect ---------
def _energy_of_equirect(img):
    from benzin.render.environment.sh import equirect_solid_angles

    return float((img[..., 0].astype(np.float64) * equirect_solid_angles(*img.shape[:2])).sum())


def _energy_per_mip(device, tex, scale=1.0):
    from benzin.render.environment.readback import read_cube
    from benzin.render.environment.sh import cube_solid_angles

    out = []
    for m in range(tex.mips):
        c = read_cube(device, tex, m)[..., 0].astype(np.float64)
        out.append(float((c * cube_solid_angles(c.shape[1])).sum()) / scale)
    return np.array(out)


@pytest.fixture(scope="module")
def env_device():
    from benzin.gpu.device import default_device

    return default_device()


@pytest.mark.gpu
def test_sun_beyond_f16_keeps_its_energy_in_every_specular_mip(env_device):
    """A 1e8 sun (2x2 texels) over a sky of 1: every specular mip holds 99..105 % of int L dw (before: the
    f16 upload clipped it at 65000, 0.07 % kept; 1e6: 6.6 %). Measured with the default 32 samples: lavapipe
    99.8..103.2 %, GL llvmpipe 99.05..103.2 % (the excess: the sample pattern on a point source, inside the
    prefilter's +-5 %). Before, 64 samples at every mip: GL's 2x2-face mip 96.8 %, its reads of the 1x1 and
    2x2 levels filtered face by face (wgpu's GL cubes are not seamless)."""
    from benzin.render.environment import EnvironmentMaps

    img = np.ones((64, 128, 3), np.float32)
    img[21:23, 32:34] = 1e8
    env = EnvironmentMaps(env_device, img, cube_size=64, prefilter_samples=32).build()
    ratio = _energy_per_mip(env_device, env.specular, env.radiance_scale) / _energy_of_equirect(img)
    print("\n1e8 sun, specular energy / float64 per mip:", np.round(ratio, 4))
    assert ratio.min() >= 0.99 and ratio.max() <= 1.05
    env.destroy()


@pytest.mark.gpu
def test_prefilter_energy_per_mip_on_a_compact_source(env_device):
    """A 2x2-texel source on black: the radiance cube's mips within 1 % of the source's energy (their
    solid-angle-weighted downsample; the box average gained up to 14 %), every specular mip within
    +-5 % with the default 32 samples (measured 98.2..101.9 %; before the solid-angle mips: +10.7 % at roughness 1)."""
    from benzin.render.environment import EnvironmentMaps

    img = np.zeros((64, 128, 3), np.float32)
    img[20:22, 40:42] = 100.0
    want = _energy_of_equirect(img)
    env = EnvironmentMaps(env_device, img, cube_size=64, prefilter_samples=32).build()
    cube = _energy_per_mip(env_device, env.cube) / want
    spec = _energy_per_mip(env_device, env.specular) / want
    print("\ncompact source: cube mips", np.round(cube, 4), "specular mips", np.round(spec, 4))
    assert np.abs(cube[:-1] - 1).max() < 0.01  # the 1x1 level is one texel per face
    assert np.abs(spec - 1).max() < 0.05
    env.destroy()


@pytest.mark.gpu
def test_environment_brighter_than_f16_renders_as_scaled(ref):
    """The same environment x 1e5 (sky up to 2e5, past f16) at EV -log2(1e5): the 8-bit image of sky and
    spheres within 1 level of x 1 (before: reflections and sky clipped at 65000, 8-bit off by 60 levels)."""
    cam = ref.camera((0.0, 0.35, 3.5), (0.0, 0.0, 0.0))
    r = ref.renderer((48, 48), lighting="compute", sun=Sun(intensity=0.0), tonemap="neutral")
    sky = np.ones((16, 32, 3), np.float32) * np.linspace(2.0, 0.1, 16, dtype=np.float32)[:, None, None]
    images = {}
    for k in (1.0, 1e5):
        world = ref.world_of((uv_sphere(0.6, 32, 64), ref.material((0.9, 0.9, 0.9), 1.0, 0.1),
                              Transform(translation=np.array([-0.65, 0.0, 0.0]))),
                             (uv_sphere(0.6, 32, 64), ref.material((0.8, 0.3, 0.2), 0.0, 0.6),
                              Transform(translation=np.array([0.65, 0.0, 0.0]))))
        world.create_entity(Environment(sky * np.float32(k)))
        r.settings = r.settings.copy(exposure=-np.log2(k))
        images[k] = r.render(world, cam).read()[..., :3].astype(int)
    d = int(np.abs(images[1e5] - images[1.0]).max())
    print(f"\nenvironment x 1e5 at EV -16.6: max {d} levels from x 1")
    assert images[1.0].std() > 10 and d <= 1
