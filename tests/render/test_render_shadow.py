"""Sun shadows against the analytic umbra of a sphere over a plane (issue #13).

The sphere's shadow on the plane is the set of plane points whose ray towards the sun meets the
sphere (benzin.bench.shadow_scenes.sphere_umbra, float64). The renderer's visibility is its HDR
with shadows over its HDR without (emission and ambient cancelled, shading is linear in the light),
per pixel, on the pixels that see the plane. At 256 x 256:

- every pixel whose shadowing (visibility below 0.5) disagrees with the analytic umbra lies within
  1.5 px of the umbra's edge;
- outside a 2.5 px band around that edge (the PCF kernel and the bias), the plane is fully lit
  where the reference has light (no acne: visibility >= 0.99) and fully dark where it has none;
- every pixel of every image is finite.
"""

from __future__ import annotations

import numpy as np
import pytest

from benzin.bench import shadow_reference as R
from benzin.bench import shadow_scenes as S

pytestmark = pytest.mark.gpu

SIZE = (256, 256)


def plane_pixels(ours, ref):
    """Pixels that see the plane (y = 0) in both the renderer and the reference."""
    p = ref["position"]
    return ref["hit"] & (np.abs(p[..., 1]) < 1e-4) & np.isfinite(ours["visibility"]) & np.isfinite(
        ours["position"][..., 1]) & (np.abs(np.nan_to_num(ours["position"][..., 1], nan=1.0)) < 1e-3)


def analytic_check(ref_mod, case, sun, renderer, scale=1.0, band=2.5):
    ours = R.renderer_visibility(renderer, case.world, case.camera)
    assert ours["finite"], "NaN or Inf in the image"
    ref = R.trace_reference(case.world, case.camera, SIZE, case.light)  # primary hits: the plane's points
    on_plane = plane_pixels(ours, ref)
    umbra = np.zeros(on_plane.shape, bool)
    umbra[on_plane] = S.sphere_umbra(ref["position"][on_plane], sun, scale)
    lit_ref = on_plane & ~umbra
    shadowed = ours["visibility"] < 0.5
    wrong = on_plane & (shadowed != umbra)
    dist = R.edge_distance(on_plane, lit_ref, np.argwhere(wrong))
    all_dist = R.edge_distance(on_plane, lit_ref, np.argwhere(on_plane))
    far = np.zeros(on_plane.shape, bool)
    far[on_plane] = all_dist > band
    acne = far & lit_ref & (ours["visibility"] < 0.99)
    leak = far & umbra & (ours["visibility"] > 0.01)
    return {"plane": int(on_plane.sum()), "umbra": int(umbra.sum()), "wrong": int(wrong.sum()),
            "max_edge_px": float(dist.max()) if len(dist) else 0.0, "acne": int(acne.sum()), "leak": int(leak.sum())}


@pytest.mark.parametrize("mode", ["compute", "fragment"])
def test_sphere_shadow_matches_the_analytic_umbra(ref, mode):
    sun = (0.3, -1.0, 0.2)
    case = S.sphere_over_plane(sun)
    r = ref.renderer(SIZE, lighting=mode)
    m = analytic_check(ref, case, sun, r)
    print(f"\n{mode}: {m}")
    assert m["umbra"] > 1000, m  # the shadow is on screen and large
    assert m["max_edge_px"] <= 1.5, m
    assert m["acne"] == 0 and m["leak"] == 0, m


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
