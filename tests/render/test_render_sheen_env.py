"""KHR_materials_sheen under an environment: the Charlie-prefiltered sheen cube (environment/sheen_cube.py)
against the closed form of its definition, and its place in the plan.

A mip of the sheen cube is S(n) = E[L(l)] over the Charlie lobe's weight D(h) (n.l) (h = normalize(n + l),
V = N). That weight depends on theta (the angle from n to l) only; with x = sin(theta / 2) it is
x^(1/alpha + 1) (1 - 2 x^2) dx on [0, 1/sqrt 2], a polynomial, so the lobe's moments E[cos theta] and
E[cos^2 theta] are exact rationals (fractions.Fraction: at roughness 0, alpha = 1e-12, float64 cancels).
For an environment quadratic in the direction, L(d) = a + b.d + d'Qd, the azimuthal mean gives exactly
    S(n) = a + (b.n) E[cos] + E[cos^2] n'Qn + (1 - E[cos^2]) / 2 (tr Q - n'Qn).
The GPU cube (taps from the radiance cube's box-filtered mips, stored as f16) is held to that closed form.
"""

import importlib.util
from fractions import Fraction
from math import comb
from pathlib import Path

import numpy as np
import pytest

_spec = importlib.util.spec_from_file_location("brdf_ext_reference", Path(__file__).parent / "brdf_ext_reference.py")
ref_ext = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(ref_ext)

A, B = 1.0, np.array([0.3, 0.5, -0.2])
Q = np.array([[0.2, 0.1, 0.0], [0.1, -0.1, 0.05], [0.0, 0.05, 0.15]])
TINT = np.array([1.0, 0.8, 0.6])


def lobe_moments(roughness: float):
    """(E[cos theta], E[cos^2 theta]) of the Charlie lobe's direction weight, exactly."""
    alpha = Fraction(max(roughness, 1e-6)) ** 2
    m = 1 / alpha + 1

    def integral(k):  # integral of x^m (1 - 2x^2)^k dx on [0, X] over X^(m + 1), with 2 X^2 = 1
        return sum(Fraction(comb(k, j) * (-1) ** j) / (m + 2 * j + 1) for j in range(k + 1))

    z = integral(1)
    return float(integral(2) / z), float(integral(3) / z)


def closed_form(n, roughness):
    c1, c2 = lobe_moments(roughness)
    nqn = np.einsum("...i,ij,...j->...", n, Q, n)
    s = A + (n @ B) * c1 + c2 * nqn + (1 - c2) / 2 * (np.trace(Q) - nqn)
    return s[..., None] * TINT


def environment(h=128, w=256):
    """The quadratic environment as an equirect (benzin's convention, common_ibl.wgsl)."""
    theta = (np.arange(h) + 0.5) / h * np.pi
    phi = ((np.arange(w) + 0.5) / w - 0.5) * 2 * np.pi
    t, p = np.meshgrid(theta, phi, indexing="ij")
    d = np.stack([np.sin(t) * np.sin(p), np.cos(t), -np.sin(t) * np.cos(p)], axis=-1)
    L = A + d @ B + np.einsum("...i,ij,...j->...", d, Q, d)
    return (L[..., None] * TINT).astype(np.float32)


def built_sheen_cube(device, env):
    """The environment's sheen cube, its build recorded and submitted."""
    from benzin.gpu.commands import CommandList
    from benzin.render.environment.sheen_cube import sheen_cube

    cube = sheen_cube(env)
    commands = CommandList(device, "sheen cube")
    cube.record_build(commands.encoder)
    commands.submit()
    return cube


def cube_dirs(size):
    """(6, S, S, 3) texel-centre directions (ibl_cube_dir: faces +X, -X, +Y, -Y, +Z, -Z, t down)."""
    c = (np.arange(size) + 0.5) / size * 2 - 1
    t, s = np.meshgrid(c, c, indexing="ij")
    one = np.ones_like(s)
    faces = [(one, -t, -s), (-one, -t, s), (s, one, t), (s, -one, -t), (s, -t, one), (-s, -t, -one)]
    d = np.stack([np.stack(f, axis=-1) for f in faces])
    return d / np.linalg.norm(d, axis=-1, keepdims=True)


def test_lobe_strata_carry_the_lobes_moments():
    """The float64 strata the shader taps reproduce the exact moments (a midpoint rule in the lobe's CDF)."""
    from benzin.render.environment.sheen_cube import MIPS, charlie_nodes, mip_roughness

    for m in range(MIPS):
        r = mip_roughness(m)
        theta = charlie_nodes(r)[:, 0]
        c1, c2 = lobe_moments(r)
        assert abs(np.mean(np.cos(theta)) - c1) < 2e-3, (r, np.mean(np.cos(theta)), c1)
        assert abs(np.mean(np.cos(theta) ** 2) - c2) < 2e-3, (r, np.mean(np.cos(theta) ** 2), c2)
    assert lobe_moments(0.0)[0] < 1e-9  # roughness 0: the ring at the horizon of n


@pytest.mark.gpu
def test_sheen_cube_matches_the_closed_form(device):
    from benzin.render.environment import EnvironmentMaps
    from benzin.render.environment.readback import read_cube
    from benzin.render.environment.sheen_cube import MIPS, SIZE, mip_roughness

    env = EnvironmentMaps(device, environment(), cube_size=64).build()
    try:
        cube = built_sheen_cube(device, env)
        worst = []
        for m in range(MIPS):
            size = max(1, SIZE >> m)
            got = read_cube(device, cube.texture, m)[..., :3] / env.radiance_scale
            want = closed_form(cube_dirs(size), mip_roughness(m))
            rel = np.abs(got - want) / want
            worst.append(float(rel.max()))
            # the lobe's own variation over the sphere, which the bound must be far under
            spread = float((want.max() - want.min()) / want.mean())
            print(f"mip {m} roughness {mip_roughness(m):.3f}: max rel error {rel.max():.4f} "
                  f"mean {rel.mean():.4f}; the filtered environment spans {spread:.2f} of its mean")
        assert max(worst) < 0.025, worst
    finally:
        env.destroy()
    assert env.sheen is None  # destroyed with its environment


SUN_DIR = np.array([0.3, 0.8, 0.5]) / np.linalg.norm([0.3, 0.8, 0.5])
SUN_RADIUS, SUN_L, SKY_L = np.radians(6.0), 40.0, 0.2


def sun_environment(h=256, w=512):
    """A 6-degree sun disc of radiance 40 on a sky of 0.2 (the sharp case the quadratic one cannot show)."""
    theta = (np.arange(h) + 0.5) / h * np.pi
    phi = ((np.arange(w) + 0.5) / w - 0.5) * 2 * np.pi
    t, p = np.meshgrid(theta, phi, indexing="ij")
    d = np.stack([np.sin(t) * np.sin(p), np.cos(t), -np.sin(t) * np.cos(p)], axis=-1)
    L = np.where(d @ SUN_DIR >= np.cos(SUN_RADIUS), SUN_L, SKY_L)
    return np.repeat(L[..., None], 3, axis=-1).astype(np.float32)


@pytest.mark.gpu
def test_sheen_cube_under_a_sun_at_roughness_0(device):
    """Roughness 0 (mip 0): the lobe is the ring of directions perpendicular to n, so the exact value is the sky
    plus the sun's share of that ring, acos(cos r / sqrt(1 - (n.s)^2)) / pi. Measured where the sun matters
    (share > 2 %): median relative error of the sun's part 93 % when every theta stratum tapped the same 16
    azimuths (they alias on the ring), 4.9 % with the strata's azimuths rotated (lavapipe); bound 15 %, and the
    cube's mean within 5 % (measured 0.3 %; it was 10 % high)."""
    from benzin.render.environment import EnvironmentMaps
    from benzin.render.environment.readback import read_cube
    from benzin.render.environment.sheen_cube import SIZE as CUBE

    env = EnvironmentMaps(device, sun_environment(), cube_size=128).build()
    try:
        cube = built_sheen_cube(device, env)
        got = read_cube(device, cube.texture, 0)[..., 0].astype(np.float64) / env.radiance_scale
    finally:
        env.destroy()
    n = cube_dirs(CUBE)
    ratio = np.cos(SUN_RADIUS) / np.sqrt(np.maximum(1 - (n @ SUN_DIR) ** 2, 1e-12))
    share = np.arccos(np.minimum(ratio, 1.0)) / np.pi
    want = SKY_L + (SUN_L - SKY_L) * share
    lit = share > 0.02
    rel = np.abs(got[lit] - want[lit]) / ((SUN_L - SKY_L) * share[lit])
    mean_err = abs(got.mean() / want.mean() - 1)
    print(f"\nsun part: median rel error {np.median(rel):.3f} over {lit.sum()} texels; mean {mean_err:.4f}")
    assert lit.sum() > 100 and np.median(rel) < 0.15 and mean_err < 0.05


SIZE = (32, 32)
EYE = (0.0, 0.35, 3.5)
BASE = (0.05, 0.05, 0.08)


def render_sphere(ref, sheen, geometry, lighting="compute", **mat_kw):
    from benzin.scene import uv_sphere
    from benzin.scene.components import Environment
    from benzin.scene.model import Primitive

    r = ref.renderer(SIZE, geometry=geometry, lighting=lighting)
    cam = ref.camera(EYE, (0.0, 0.0, 0.0))
    world = ref.world_of((Primitive(**{**uv_sphere(1.0, 64, 128).__dict__}),
                          ref.material(BASE, 0.0, 0.8, sheen=sheen, **mat_kw)))
    world.create_entity(Environment(environment()))
    try:
        r.render(world, cam, want_hdr=True)
        text = r.describe()
        assert "env.sheen" in r.plan.live_passes
        r.render(world, cam, want_hdr=True)  # the cube is built: the plan only reads it (the image from this frame)
        assert "env.sheen" not in r.plan.live_passes and "SHEEN_ENV=1" in r.describe()
        return text, r.read_hdr()[..., :3].astype(np.float64), cam
    finally:
        r.close()


@pytest.mark.gpu
@pytest.mark.parametrize("geometry", ["raster", "visibility"])
@pytest.mark.parametrize("color,roughness", [((1.0, 0.3, 0.3), 2 / 3), ((0.4, 1.0, 0.6), 1 / 3)])
def test_sheen_sphere_under_the_environment(ref, color, roughness, geometry):
    """A sheen sphere lit only by the quadratic environment against the reference renderer's IBL sheen
    term, sheen cube taken from the closed form and E(N.V) in float64 (brdf_lut.sheen_albedo):
        image = base image x (1 - max(C) E) + S(reflect(-v, n)) C E,
    the base image being the same material with sheen colour 0 (the same permutation and G-buffer).
    Roughness at mips' own values (between mips the cube interpolates, as the reference renderer's does)."""
    from benzin.scene.material_ext import Sheen

    text, got, cam = render_sphere(ref, Sheen(color, roughness=roughness), geometry)
    assert "env.sheen" in text and "SHEEN_ENV=1" in text
    _, base, _ = render_sphere(ref, Sheen((0.0, 0.0, 0.0), roughness=roughness), geometry)
    _, n, v, hit = ref.unit_sphere_hits(cam, SIZE[0], SIZE[1])
    nv = np.clip(np.sum(n * v, -1), 1e-4, 1.0)
    mask = ref.erode(hit & (nv > 0.2), 2)
    nv, n, v, got, base = nv[mask], n[mask], v[mask], got[mask], base[mask]
    refl = 2 * nv[..., None] * n - v
    e = ref_ext._sheen_e(nv, roughness)  # the float64 E per pixel (brdf_lut.sheen_albedo, quad 64)
    c = np.asarray(color)
    want = base * (1 - c.max() * e) + closed_form(refl, roughness) * c * e
    err = np.abs(got - want)
    effect = np.abs(got - base)
    print(f"\nsheen {color} r {roughness:.3f} {geometry}: max error {err.max() * 255:.2f}/255 HDR, "
          f"mean {err.mean() * 255:.2f}/255; the sheen's effect up to {effect.max() * 255:.0f}/255")
    assert err.max() <= 2 / 255, err.max() * 255


@pytest.mark.gpu
def test_fragment_lighting_and_forward_blend_read_the_sheen_cube(ref):
    """The fragment lighting variant and a BLEND material (forward pass) shade the sheen IBL as compute."""
    from benzin.scene.material_ext import Sheen

    sheen = Sheen((1.0, 0.3, 0.3), roughness=2 / 3)
    _, a, _ = render_sphere(ref, sheen, "raster")
    _, b, _ = render_sphere(ref, sheen, "raster", lighting="fragment")
    text, c, _ = render_sphere(ref, sheen, "raster", alpha_mode="BLEND")
    assert "transparent" in text and "SHEEN_ENV=1" in text
    covered = ref.erode(a.max(-1) > 0, 2)
    print(f"\nfragment {np.abs(a - b).max() * 255:.3f}/255, forward {np.abs(a - c)[covered].max() * 255:.3f}/255")
    assert np.abs(a - b).max() <= 1 / 255
    # forward: the unquantised base colour and roughness (no G-buffer), so within the 8-bit steps
    assert np.abs(a - c)[covered].max() <= 3 / 255


@pytest.mark.gpu
def test_only_sheen_under_an_environment_builds_the_sheen_cube(ref):
    from benzin.scene.material_ext import Clearcoat, Sheen

    text, _, _ = render_sphere_plain(ref, dict(clearcoat=Clearcoat(1.0, roughness=0.3)), env=True)
    assert "env.sheen" not in text and "SHEEN_ENV" not in text
    text, _, _ = render_sphere_plain(ref, dict(sheen=Sheen((1.0, 0.3, 0.3), roughness=0.5)), env=False)
    assert "env.sheen" not in text and "SHEEN_ENV" not in text


def render_sphere_plain(ref, mat_kw, env):
    from benzin.render.settings import Sun
    from benzin.scene import uv_sphere
    from benzin.scene.components import Environment
    from benzin.scene.model import Primitive

    r = ref.renderer((16, 16), sun=Sun(direction=(-0.4, -0.6, -0.7), intensity=3.0))
    world = ref.world_of((Primitive(**{**uv_sphere(1.0, 16, 32).__dict__}), ref.material(BASE, 0.0, 0.8, **mat_kw)))
    if env:
        world.create_entity(Environment(environment(16, 32)))
    try:
        r.render(world, ref.camera(EYE, (0.0, 0.0, 0.0)))
        return r.describe(), None, None
    finally:
        r.close()
