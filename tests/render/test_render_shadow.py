"""Sun shadows against the analytic umbra of a sphere over a plane (issue #13).

The sphere's shadow on the plane is the set of plane points whose ray towards the sun meets the
sphere (benzin.bench.shadow_scenes.sphere_umbra, float64). The renderer's visibility is its HDR
with shadows over its HDR without (emission and ambient cancelled, shading is linear in the light),
per pixel, on the pixels that see the plane. At 256 x 256:

- every pixel whose shadowing (visibility below 0.5) disagrees with the analytic umbra lies within
  1.5 px of the umbra's edge;
- outside a 2.5 px band around that edge (the PCF kernel and the bias), the plane is fully lit
  where the reference has light (no acne: visibility >= 0.99) and fully dark where it has none;
- every pixel of every image is finite;
- far from the origin (the whole scene, camera included, moved 1e5 and 1e7 m) the same holds, and the
  shadowing matches the origin's render: the shadow pass draws relative to each light view's eye and
  the lighting looks up from camera view space (camera-relative rendering, docs/rendering.md).
"""

from __future__ import annotations

import numpy as np
import pytest

from benzin.bench import shadow_reference as R
from benzin.bench import shadow_scenes as S

pytestmark = pytest.mark.gpu

SIZE = (256, 256)


def analytic_check(case, sun, renderer, scale=1.0, band=2.5):
    ours = R.renderer_visibility(renderer, case.world, case.camera)
    assert ours["finite"], "NaN or Inf in the image"
    ref = R.trace_reference(case.world, case.camera, SIZE, case.light)  # primary hits: the plane's points
    return S.sphere_metrics(ours, ref, sun, scale, band)


# Both lighting paths; the G-buffer written by raster, by the visibility pass and by the compute
# rasterizer (the shadow atlas and its sampling are the same, the receiver's position comes from each).
@pytest.mark.parametrize("mode,geometry", [("compute", "raster"), ("fragment", "raster"),
                                           ("compute", "visibility"), ("compute", "compute")])
def test_sphere_shadow_matches_the_analytic_umbra(ref, mode, geometry):
    sun = (0.3, -1.0, 0.2)
    case = S.sphere_over_plane(sun)
    r = ref.renderer(SIZE, lighting=mode, geometry=geometry)
    m = analytic_check(case, sun, r)
    print(f"\n{mode} {geometry}: {m}")
    assert m["umbra"] > 1000, m  # the shadow is on screen and large
    assert m["max_edge_px"] <= 1.5, m
    assert m["acne"] == 0 and m["leak"] == 0, m


FAR_DIRECTION = np.array([1.0, 0.2, -0.3])  # offsets along every axis


def test_sphere_shadow_far_from_the_origin(ref):
    """The analytic umbra test with the scene 1e5 and 1e7 m out (float32 world positions there are 8 mm
    and 1 m apart): the same bounds as at the origin, and per plane pixel the same shadowing as the
    origin's render but within 1.5 px of the umbra's edge (the cascades' texel grid is snapped to whole
    texels of world space, so it sits differently under the moved scene)."""
    sun = (0.3, -1.0, 0.2)
    r = ref.renderer(SIZE)
    base = S.sphere_over_plane(sun)
    traced = R.trace_reference(base.world, base.camera, SIZE, base.light)  # the moved scene's too, less the offset
    origin = R.renderer_visibility(r, base.world, base.camera)
    results = {}
    for offset in (1e5, 1e7):
        o = FAR_DIRECTION / np.linalg.norm(FAR_DIRECTION) * offset
        case = S.sphere_over_plane(sun, offset=o)
        ours = R.renderer_visibility(r, case.world, case.camera)
        assert ours["finite"], f"NaN or Inf at {offset:g} m"
        ours["position"] = ours["position"] - o
        m = S.sphere_metrics(ours, traced, sun)
        both = np.isfinite(ours["visibility"]) & np.isfinite(origin["visibility"])
        differ = both & ((ours["visibility"] < 0.5) != (origin["visibility"] < 0.5))
        on_plane = traced["hit"] & (np.abs(traced["position"][..., 1]) < 1e-4)
        lit_ref = on_plane & ~S.sphere_umbra(np.nan_to_num(traced["position"]).reshape(-1, 3), sun).reshape(SIZE)
        from benzin.bench.shadow_reference import edge_distance

        far_from_edge = edge_distance(on_plane, lit_ref, np.argwhere(differ & on_plane))
        m["differ_from_origin"] = int(differ.sum())
        m["differ_max_edge_px"] = float(far_from_edge.max()) if len(far_from_edge) else 0.0
        m["mean_abs_diff"] = float(np.abs(ours["visibility"] - origin["visibility"])[both].mean())
        results[offset] = m
    print(f"\nfar from the origin: {results}")
    for offset, m in results.items():
        assert m["umbra"] > 1000, (offset, m)
        assert m["max_edge_px"] <= 1.5 and m["acne"] == 0 and m["leak"] == 0, (offset, m)
        assert m["differ_max_edge_px"] <= 1.5 and m["mean_abs_diff"] < 0.01, (offset, m)


def test_the_plane_alone_is_fully_lit(ref):
    """No caster but the receiver itself: not one pixel shadowed (self-shadowing acne is zero)."""
    from benzin.scene import DirectionalLight, World, quad

    w = World()
    S.add(w, quad(12.0, plane="xz"), S.grey())
    w.create_entity(DirectionalLight(intensity=3.0, direction=(0.6, -0.35, 0.2)))  # 30 degrees above the horizon
    cam = ref.camera((0.0, 2.0, 4.0), (0.0, 0.0, 0.0))
    r = ref.renderer((128, 128))
    ours = R.renderer_visibility(r, w, cam)
    v = ours["visibility"][np.isfinite(ours["visibility"])]
    assert v.size > 5000 and v.min() >= 0.999, (v.size, v.min())


def test_pcss_penumbra_against_an_area_sun(ref):
    """A sun of 3 degrees (the reference: 64 rays a pixel over its disc) seen from near the shadow:
    PCSS's penumbra has less than 0.1 mean visibility error there and less than 0.7 x that of
    fixed-radius PCF."""
    case = S.sphere_over_plane(eye=(1.5, 2.5, 2.5), target=(0.4, 0.0, 0.3))
    case.light.size = np.radians(3.0)
    soft = R.trace_reference(case.world, case.camera, (128, 128), case.light, samples=64)
    errors = {}
    for f in ("pcss", "pcf"):
        r = ref.renderer((128, 128), shadow={"filter": f, "sun_angle": 3.0})
        m = R.compare(R.renderer_visibility(r, case.world, case.camera), soft)
        errors[f] = m
    print("\n", {f: (m["penumbra_pixels"], m["penumbra_mean_abs_error"]) for f, m in errors.items()})
    pcss, pcf = errors["pcss"]["penumbra_mean_abs_error"], errors["pcf"]["penumbra_mean_abs_error"]
    assert errors["pcss"]["penumbra_pixels"] > 100
    assert pcss < 0.1 and pcss < 0.7 * pcf, (pcss, pcf)
