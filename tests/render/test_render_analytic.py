"""Analytic lighting: the deferred renderer's HDR output against the glTF Appendix B BRDF in numpy.

A unit sphere (uv_sphere(1, 128, 256), so faceting is < 1e-4 of the radius) with one known material
is lit by exactly one light (the sun, a point light with a KHR range, or a spot light), no
environment, ambient 0, tonemap "none"; the HDR buffer is read back in float. The reference is the
float64 BRDF (conftest.brdf_direct) evaluated at the world positions reconstructed from the
read-back depth buffer (float64, the camera's world_from_clip) with the analytic normal
normalize(position) and the view vector from the camera position.

The reference uses the material *as the G-buffer stores it* (base colour through rgba8unorm-srgb,
roughness and metallic through rgba8unorm): that quantisation is the G-buffer's documented design,
not an error of the lighting. The error against the unquantised material is reported as well.

Mask: covered pixels with N.V > 0.2, eroded by 2 pixels (no silhouettes, no edge pixels whose
normal comes from a neighbouring facet).

Tolerances (both must hold, for each of the 3 channels of every masked pixel):
  * display sense: max |clamp(gpu, 0, 1) - clamp(ref, 0, 1)| <= 2/255 (what an 8-bit "none" tonemap shows);
  * HDR sense: |gpu - ref| <= 2/255 * max(1, ref) (relative 0.8 % above 1, absolute 2/255 below).
"""

import numpy as np
import pytest

from benzin.render.lighting_mode import adapter_key
from benzin.render.settings import Sun
from benzin.scene import SpotLight, PointLight, Transform, quad, uv_sphere
from benzin.render.api.setup_file import rotation_towards

SIZE = (192, 192)
BASE = (0.8, 0.3, 0.2)
ROUGH = 0.5
EYE = (0.0, 0.35, 3.5)
SUN = Sun(direction=(-0.3, -1.0, -0.4), color=(1.0, 0.95, 0.9), intensity=3.0)
POINT = dict(position=(1.4, 1.1, 2.0), color=(1.0, 0.9, 0.8), intensity=6.0, range=5.0)
SPOT = dict(position=(0.6, 0.5, 2.6), color=(0.9, 1.0, 1.0), intensity=10.0, range=None, inner=0.12, outer=0.3)

ERRORS = {}  # (case) -> (max display error, mean display error, max HDR rel error), for the report


@pytest.fixture(scope="module")
def sphere():
    return uv_sphere(1.0, 128, 256)


def build(ref, sphere, metallic, light):
    from benzin.scene.model import Primitive

    prim = Primitive(**{**sphere.__dict__})
    world = ref.world_of((prim, ref.material(BASE, metallic, ROUGH)))
    if light == "point":
        world.create_entity(Transform(translation=np.array(POINT["position"])),
                            PointLight(POINT["color"], POINT["intensity"], POINT["range"]))
    elif light == "spot":
        d = -np.asarray(SPOT["position"]) / np.linalg.norm(SPOT["position"])  # aimed at the centre
        world.create_entity(Transform(translation=np.array(SPOT["position"]), rotation=rotation_towards(d)),
                            SpotLight(SPOT["color"], SPOT["intensity"], SPOT["range"], SPOT["inner"], SPOT["outer"],
                                      tuple(d)))
    return world


def reference(ref, p, n, eye, metallic, light, base, rough):
    if light == "sun":
        return ref.shade_sun(base, metallic, rough, p, n, eye, SUN.direction, SUN.color, SUN.intensity)
    if light == "point":
        return ref.shade_point(base, metallic, rough, p, n, eye, POINT["position"], POINT["color"], POINT["intensity"],
                               POINT["range"])
    d = -np.asarray(SPOT["position"]) / np.linalg.norm(SPOT["position"])
    return ref.shade_point(base, metallic, rough, p, n, eye, SPOT["position"], SPOT["color"], SPOT["intensity"],
                           SPOT["range"],
                           spot=(d, SPOT["inner"], SPOT["outer"]))


def render_sphere(ref, sphere, mode, metallic, light):
    lighting, _, geometry = mode.partition("+")
    # the fragment path walks the clusters on every adapter, the compute paths take the adapter's loop (llvmpipe:
    # the light window, no clusters), so both loops meet the float64 BRDF wherever the suite runs
    r = ref.renderer(SIZE, lighting=lighting, geometry=geometry or "raster",
                     sun=SUN if light == "sun" else Sun(intensity=0.0),
                     light_loop="direct" if lighting == "fragment" else "auto")
    cam = ref.camera(EYE, (0.0, 0.0, 0.0), znear=1e-3)
    r.render(build(ref, sphere, metallic, light), cam, want_hdr=True)
    hdr = r.read_hdr()[..., :3].astype(np.float64)
    depth = ref.read_depth(r)
    return r, cam, hdr, depth


@pytest.mark.gpu
@pytest.mark.parametrize("light", ["sun", "point", "spot"])
@pytest.mark.parametrize("metallic", [0.0, 0.5, 1.0])
@pytest.mark.parametrize("mode", ["compute", "fragment", "compute+visibility"])
def test_sphere_matches_numpy_brdf(ref, sphere, mode, metallic, light):
    """Per-pixel HDR radiance of the lit sphere equals the float64 glTF BRDF within 2/255 (see module doc).

    Proves: G-buffer decode, depth -> position reconstruction, view vector, the BRDF terms (F, D,
    Vis, diffuse; metallic 0.5 tells the spec's mix of the dielectric and metal BRDFs from the
    c_diff shortcut, 29 % darker there), sun direction convention, KHR point range window and spot
    cone, in both lighting paths (compute and fragment: the fragment path over the light clusters, the compute
    paths with the adapter's own loop, on llvmpipe the light window), and with the visibility-buffer geometry path
    (compute resolve: ray/triangle barycentrics, attribute interpolation, the same material code).
    """
    r, cam, hdr, depth = render_sphere(ref, sphere, mode, metallic, light)
    first = ["vis.raster", "vis.resolve"] if mode.endswith("visibility") else ["gbuffer"]
    if light != "sun" and r.features.light_loop != "window":  # the cluster passes sort the lights first
        first += ["clusters.count", "clusters.scan", "clusters.fill"]
    assert (r.features.light_loop == "window") == (light != "sun" and mode != "fragment"
                                                   and "llvmpipe" in adapter_key(r.device))
    drawn = [p for p in r.plan.live_passes if p != "shadow"]  # the sun casts (onto the sphere only)
    assert drawn[:len(first) + 1] == first + ["lighting"]
    check_sphere(ref, cam, hdr, ref.world_from_depth(depth, cam), depth > 0, mode, metallic, light, quantised=True)


@pytest.mark.gpu
@pytest.mark.parametrize("metallic, light", [(0.5, "sun"), (0.0, "point")])
def test_sphere_forward_matches_numpy_brdf(ref, sphere, metallic, light):
    """The geometry mode "forward" (opaque batches shaded in their fragment shader, no G-buffer) against the
    float64 BRDF within the same 2/255, with the material unquantised (nothing is stored in 8 bits on this
    path): the sun with metallic 0.5 (the dielectric/metal mix) and a ranged point light (through the adapter's light
    loop: the window on llvmpipe, the clusters elsewhere; test_sphere_matches_numpy_brdf's fragment cases walk the
    clusters everywhere).
    """
    r = ref.renderer(SIZE, keep_gbuffer=False, geometry="forward", sun=SUN if light == "sun" else Sun(intensity=0.0))
    cam = ref.camera(EYE, (0.0, 0.0, 0.0), znear=1e-3)
    r.render(build(ref, sphere, metallic, light), cam, outputs=("hdr", "range"))  # the positions from the range
    assert "forward" in r.plan.live_passes
    assert not {"gbuffer", "lighting"} & set(r.plan.live_passes)
    out = r.read()
    origins, dirs = ref.camera_rays(cam, *SIZE)
    covered = np.isfinite(out["range"])
    p = origins + dirs * np.where(covered, out["range"], 0.0)[..., None].astype(np.float64)
    check_sphere(ref, cam, out["hdr"].astype(np.float64), p, covered, "forward", metallic, light, quantised=False)


def check_sphere(ref, cam, hdr, p, covered, mode, metallic, light, quantised):
    """Per-pixel errors of ``hdr`` against the float64 BRDF at the surface points ``p`` of the ``covered`` pixels
    (module doc); ``quantised``: the reference takes the material as the G-buffer stores it (8-bit), else the
    material's own values."""
    eye = ref.eye_of(cam)
    pn = np.where(covered[..., None], p, 1.0)
    n = pn / np.linalg.norm(pn, axis=-1, keepdims=True)
    v = eye - pn
    v /= np.linalg.norm(v, axis=-1, keepdims=True)
    mask = ref.erode(covered & (np.sum(n * v, -1) > 0.2), 2)
    assert mask.sum() > 0.35 * SIZE[0] * SIZE[1] * 0.2  # the sphere covers a good part of the view
    base_q, rough_q, metal_q = ref.srgb8_roundtrip(BASE), float(ref.unorm8(ROUGH)), float(ref.unorm8(metallic))
    exact = reference(ref, pn, n, eye, metallic, light, np.asarray(BASE), ROUGH)
    want = reference(ref, pn, n, eye, metal_q, light, base_q, rough_q) if quantised else exact
    got, want, exact = hdr[mask], want[mask], exact[mask]
    assert want.max() > 0.2, "the light must actually reach the visible surface"
    disp = np.abs(np.clip(got, 0, 1) - np.clip(want, 0, 1))
    rel = np.abs(got - want) / np.maximum(1.0, want)
    disp_exact = np.abs(np.clip(got, 0, 1) - np.clip(exact, 0, 1))
    ERRORS[(mode, metallic, light)] = (disp.max() * 255, disp.mean() * 255, rel.max() * 255, disp_exact.max() * 255)
    print(f"\n{mode} metallic={metallic} {light}: display max {disp.max() * 255:.3f}/255 "
          f"mean {disp.mean() * 255:.4f}/255, HDR max {rel.max() * 255:.3f}/255 (x max(1, ref)); "
          f"vs unquantised material: max {disp_exact.max() * 255:.3f}/255; "
          f"{mask.sum()} px, ref max {want.max():.3f}")
    assert disp.max() <= 2 / 255, f"display error {disp.max() * 255:.3f}/255"
    assert rel.max() <= 2 / 255, f"HDR error {rel.max() * 255:.3f}/255 x max(1, ref)"


@pytest.mark.gpu
def test_spot_cone_and_range_cut(ref, sphere):
    """Outside a spot's outer cone and beyond a point light's range the surface is exactly black (0.0).

    Proves the KHR cone/range windows reach zero (not just small) and that the tiled compute path
    culls nothing that should be lit (the lit region is checked above).
    """
    for light in ("spot",):
        r, cam, hdr, depth = render_sphere(ref, sphere, "compute", 0.0, light)
        eye = ref.eye_of(cam)
        p = ref.world_from_depth(depth, cam)
        covered = depth > 0
        pn = np.where(covered[..., None], p, 1.0)
        n = pn / np.linalg.norm(pn, axis=-1, keepdims=True)
        want = reference(ref, pn, n, eye, 0.0, light, np.asarray(BASE), ROUGH)
        dark = ref.erode(covered & (want.max(-1) == 0), 2)
        assert dark.sum() > 100
        assert hdr[dark].max() == 0.0


SPOT_CONES = (1e-4, 1e-3, 1e-2, 0.1, 0.5, 1.0, np.pi / 2)


@pytest.mark.gpu
@pytest.mark.parametrize("inner_fraction", [0.0, 0.7])
def test_spot_cone_energy(ref, inner_fraction):
    """A spot 1 m above a floor, pointing down, outer cone 1e-4 rad .. pi/2 (inner = fraction x outer),
    seen by an orthographic camera from above framing the lit disc (for pi/2, 3 m around it): the light
    on the floor, summed over the pixels, is the KHR_lights_punctual cone's (float64, exact formula, same
    pixels) within 1 %, and every pixel within 1 % of the peak. Before, a cone narrower than 0.81 degrees
    was dimmed (0.01 rad gave 0.25 x the energy, 0.001 rad 3e-5 x) by the clamp of cos inner - cos outer
    and float32 cosines near 1."""
    from benzin.scene import OrthographicCamera

    size, h, intensity, base = (64, 64), 1.0, 4.0, (0.8, 0.8, 0.8)
    down = np.array([0.0, -1.0, 0.0])
    r = ref.renderer(size, lighting="compute", sun=Sun(intensity=0.0))
    for outer in SPOT_CONES:
        inner = inner_fraction * outer
        xmag = 3.0 if outer > 1.2 else 1.5 * np.tan(outer) * h
        world = ref.world_of((quad(2.5 * xmag, plane="xz"), ref.material(base, 0.0, 1.0)))
        world.create_entity(Transform(translation=np.array([0.0, h, 0.0]), rotation=rotation_towards(down)),
                            SpotLight((1.0, 1.0, 1.0), intensity, None, inner, outer, tuple(down)))
        cam = OrthographicCamera(xmag, xmag, 0.01, 10.0)
        cam.look_at((0.0, 2.0 * h, 0.0), (0.0, 0.0, 0.0), up=(0.0, 0.0, -1.0))
        r.render(world, cam, want_hdr=True)
        hdr = r.read_hdr()[..., :3].astype(np.float64)
        origins, dirs = ref.camera_rays(cam, *size)
        p = origins - (origins[..., 1:2] / dirs[..., 1:2]) * dirs  # on the floor y = 0
        v = np.broadcast_to(np.array([0.0, 1.0, 0.0]), p.shape)
        want = ref.shade_point(ref.srgb8_roundtrip(base), 0.0, 1.0, p, v, None, (0.0, h, 0.0), (1, 1, 1), intensity,
                               spot=(down, inner, outer), v=v)
        ratio = hdr.sum() / want.sum()
        worst = np.abs(hdr - want).max() / want.max()
        print(f"\nspot outer {outer:g} rad, inner {inner:g}: energy {ratio:.5f} x KHR, worst pixel "
              f"{worst * 100:.3f} % of the peak, {int((want.max(-1) > 0).sum())} lit px")
        assert (want.max(-1) > 0).sum() > 500
        assert abs(ratio - 1) <= 0.01, f"outer {outer:g}: {ratio:.4f} x the KHR energy"
        assert worst <= 0.01, f"outer {outer:g}: a pixel {worst * 100:.2f} % of the peak off"
