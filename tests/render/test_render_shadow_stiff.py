"""Shadows in stiff cases (issue #13), each measured, every pixel finite: a grazing sun, 1 cm and 10 km
scenes, the camera beyond the sun's near plane and at a spot light, lights touching surfaces,
10,000 casters."""

from __future__ import annotations

import numpy as np
import pytest

from benzin.bench import shadow_reference as R
from benzin.bench import shadow_scenes as S
from benzin.render.api.setup_file import rotation_towards
from benzin.scene import PointLight, SpotLight, Transform

SIZE = (256, 256)


def analytic_check(ref, case, sun, renderer, scale=1.0, band=2.5):
    ours = R.renderer_visibility(renderer, case.world, case.camera)
    assert ours["finite"], "NaN or Inf in the image"
    return S.sphere_metrics(ours, R.trace_reference(case.world, case.camera, SIZE, case.light), sun, scale, band)

pytestmark = pytest.mark.gpu


@pytest.mark.parametrize("scale", [0.01, 1e4])
def test_tiny_and_huge_scenes(ref, scale):
    """The sphere over the plane at 1 cm and at 10 km: the same analytic edge and no acne or leaks."""
    sun = (0.3, -1.0, 0.2)
    case = S.sphere_over_plane(sun, scale=scale)
    m = analytic_check(ref, case, sun, ref.renderer(SIZE), scale=scale)
    print(f"\nscale {scale}: {m}")
    assert m["umbra"] > 1000 and m["max_edge_px"] <= 1.5 and m["acne"] == 0 and m["leak"] == 0, m


def test_grazing_sun(ref):
    """The sun 6 degrees above the horizon: a shadow 10 m long; acne and peter-panning measured and bounded
    (outside the edge band: fully lit where the reference is lit, fully dark where it is not)."""
    el = np.radians(6.0)
    sun = (np.cos(el), -np.sin(el), 0.0)
    case = S.sphere_over_plane(sun, eye=(0.0, 4.0, 6.0), plane=40.0, target=(8.0, 0.0, 0.0))
    m = analytic_check(ref, case, sun, ref.renderer(SIZE), band=3.5)
    print(f"\ngrazing: {m}")
    lit_pixels = m["plane"] - m["umbra"]
    assert m["umbra"] > 1000, m
    assert m["acne"] <= 0.001 * lit_pixels and m["leak"] <= 0.001 * m["umbra"], m


def _gl(ref) -> bool:
    from benzin.gpu.device import default_device

    return "gl" in str(default_device().backend).lower()


def _against_reference(ref, case, size=(96, 96)):
    r = ref.renderer(size)
    ours = R.renderer_visibility(r, case.world, case.camera)
    m = R.compare(ours, R.trace_reference(case.world, case.camera, size, case.light))
    print(f"\n{case.name}: {m}")
    assert m["finite"], m
    return m


def test_camera_above_the_suns_near_plane(ref):
    """The camera high above every caster (outside the light's depth range towards the sun)."""
    case = S.sphere_over_plane((0.3, -1.0, 0.2), eye=(-0.6, 30.0, 2.0))
    m = _against_reference(ref, case)
    assert m["pixels"] > 2000 and m["disagree_share"] <= 0.01 and m["max_edge_distance_px"] <= 1.5, m


def test_camera_at_a_spot_light(ref):
    """The camera where the spot light is, looking along it (inside the light's near plane)."""
    case = S.spot_box_hole()
    light = next(c for _, c in case.world.get_component(SpotLight))
    (e, t), = [(e, t) for e, t in case.world.get_component(Transform) if case.world.try_component(e, SpotLight)]
    case.camera.look_at(t.translation, np.zeros(3))
    assert light.shadow
    m = _against_reference(ref, case)
    assert m["pixels"] > 2000 and m["disagree_share"] <= 0.01, m  # a few corner pixels (PCF at creases)


@pytest.mark.parametrize("gap", [1e-4, 0.0])
def test_lights_touching_surfaces(ref, gap):
    """A point light 0.1 mm above (or on) the floor beside a box, a spot light on a wall of the room."""
    case = S.point_room(light=(0.3, gap, -0.2))
    m = _against_reference(ref, case)
    # wgpu's GL backend writes clip z as 2z - w, so reversed-Z depth rounds absolutely there (a few
    # 2^-24, measured 5e-8 against Vulkan): with the light's near plane at 0.1 mm the cube faces' depth
    # loses about a centimetre at 2 m, more than the bias; measured 6.3 % on GL llvmpipe, 0.2 % on Vulkan.
    assert m["disagree_share"] <= (0.07 if _gl(ref) else 0.02), m
    room = S.point_room()
    for e, _ in list(room.world.get_component(PointLight)):
        room.world.delete_entity(e)
    pos = np.array([0.0, 1.5, -2.0 + 1e-4])  # on the back wall (z = -2), shining into the room
    room.world.create_entity(Transform(translation=pos, rotation=rotation_towards((0.0, -0.3, 1.0))),
                             SpotLight(intensity=20.0, outer_cone_angle=0.9, shadow=True))
    room.light = R.Light("spot", (0.0, -0.3, 1.0), tuple(pos), 0.9)
    m = _against_reference(ref, room)
    assert m["pixels"] > 1000 and m["disagree_share"] <= 0.02, m


def test_ten_thousand_casters(ref):
    """10,000 cubes in one instanced batch: culled one by one per cascade, shadows right."""
    case = S.casters_grid(10_000)
    r = ref.renderer((128, 128))
    r.render(case.world, case.camera)
    drawn = [sum(n for _, _, n in v.ranges) for v in r.shadows.render_views]
    ours = R.renderer_visibility(r, case.world, case.camera)
    m = R.compare(ours, R.trace_reference(case.world, case.camera, (128, 128), case.light))
    print(f"\n10k casters: {m}")
    print("instances drawn per cascade:", drawn)
    assert m["finite"] and m["disagree_share"] <= 0.02, m
    assert min(drawn) < 10_001 * 0.8  # the near cascades draw a fraction of the casters
