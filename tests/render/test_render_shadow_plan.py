"""What casts, and what the frame then holds: leave-out, the light records' shadow field, the N most
important lights, caster culling per view, the cascades' fit to a small scene."""

from __future__ import annotations

import numpy as np
import pytest

from benzin.bench import shadow_scenes as S
from benzin.render.gpu_structs import LIGHT, NO_SHADOW
from benzin.render.shadows.views import CUBE, ORTHO, PERSPECTIVE
from benzin.scene import PointLight, PointLightArray, Transform, World, cube, quad, uv_sphere

pytestmark = pytest.mark.gpu


def scene(light=None):
    w = World()
    S.add(w, quad(8.0, plane="xz"), S.grey())
    S.add(w, uv_sphere(0.4, 16, 32), S.grey(), (0.0, 0.8, 0.0))
    if light is not None:
        w.create_entity(Transform(translation=np.array([0.5, 2.0, 0.3])), light)
    return w


def shadow_fields(r):
    rec = r.lights.buffer.read(np.uint8, 0, r.lights.count * LIGHT.size).view(LIGHT.dtype)
    return rec["shadow"].tolist()


def test_nothing_casts_nothing_is_planned(ref):
    r = ref.renderer((48, 48))
    cam = ref.camera((0, 3, 4), (0, 0, 0))
    r.render(scene(PointLight(intensity=5.0)), cam)
    text = r.plan.describe()
    assert r.features.shadows is None and "shadow" not in text and "SHADOWS" not in text
    assert "shadows: none" in r.describe()
    r.settings.sun.intensity = 2.0
    r.settings.shadows = "none"
    r.render(scene(PointLight(intensity=5.0)), cam)
    assert r.features.shadows is None and "shadow" not in r.plan.describe()


def test_a_light_that_asks_casts_and_its_record_says_where(ref):
    r = ref.renderer((48, 48))
    cam = ref.camera((0, 3, 4), (0, 0, 0))
    w = scene(PointLight(intensity=5.0, shadow=True))
    r.render(w, cam)
    assert r.features.shadows is not None and "shadow.atlas" in r.describe()
    assert "sun 0 cascade(s), 1 local light(s), 6 tiles" in r.describe()
    kinds = [v.kind for v in r.shadows.shadow_views]
    assert kinds == [CUBE] + [PERSPECTIVE] * 6  # a header and six faces
    assert shadow_fields(r) == [0]  # the index of its first view
    r.settings.sun.intensity = 2.0
    r.render(w, cam)
    kinds = [v.kind for v in r.shadows.shadow_views]
    assert kinds[0] == ORTHO and kinds.count(CUBE) == 1
    assert shadow_fields(r) == [kinds.index(CUBE)]
    r.settings.shadows = "sun"  # the sun only: the point light's record is patched back to NO_SHADOW
    r.render(w, cam)
    assert shadow_fields(r) == [NO_SHADOW] and CUBE not in [v.kind for v in r.shadows.shadow_views]
    r.settings.shadows = "none"
    r.render(w, cam)
    assert r.features.shadows is None and shadow_fields(r) == [NO_SHADOW]


def test_the_most_important_lights_get_shadows(ref):
    """``important_lights = 2`` of a light array: the two that cover most of the view (the nearest),
    none of the lights outside the frustum."""
    w = scene()
    pos = np.array([[0.0, 0.5, 0.5], [0.8, 0.5, -0.5], [-0.8, 0.6, -1.5], [40.0, 0.5, 0.0], [0.0, 0.5, 60.0]])
    w.create_entity(Transform(), PointLightArray(pos, intensities=2.0, ranges=1.5))
    r = ref.renderer((64, 64), shadow={"important_lights": 2})
    cam = ref.camera((0, 1.5, 3.0), (0, 0.3, 0))
    r.render(w, cam)
    assert sorted(r.shadows.local_lights) == [0, 1]
    assert [f != NO_SHADOW for f in shadow_fields(r)] == [True, True, False, False, False]


def test_casters_are_culled_per_view(ref):
    """Cubes spread wide; a spot light looking at one end: its tile draws only the cubes in its cone."""
    from benzin.render.api.setup_file import rotation_towards
    from benzin.scene import SpotLight

    w = World()
    S.add(w, quad(60.0, plane="xz"), S.grey())
    model = S.model_from_primitives([cube(0.2)], [S.grey()])
    for x in range(-20, 21, 2):
        w.create_entity(Transform(translation=np.array([float(x), 0.3, 0.0])), S.ModelInstance(model))
    w.create_entity(Transform(translation=np.array([-20.0, 3.0, 0.0]), rotation=rotation_towards((0, -1, 0))),
                    SpotLight(intensity=50.0, range=6.0, outer_cone_angle=0.5, shadow=True))
    r = ref.renderer((64, 64))
    r.render(w, ref.camera((-20.0, 4.0, 6.0), (-20.0, 0.0, 0.0)))
    (spot,) = r.shadows.render_views
    drawn = sum(n for _, _, n in spot.ranges)
    assert 1 <= drawn <= 4  # the floor and the cubes under the cone, of 22 draws


def test_a_small_scene_uses_one_cascade(ref):
    """The whole scene inside the first slice's sphere: one tile fitted to the scene, not four."""
    w = World()
    S.add(w, uv_sphere(0.02, 8, 16), S.grey(), (0.0, 0.05, 0.0))
    S.add(w, quad(0.2, plane="xz"), S.grey())
    r = ref.renderer((48, 48), sun=type(ref.renderer((8, 8)).settings.sun)(intensity=2.0))
    r.render(w, ref.camera((0.0, 5.0, 8.0), (0.0, 0.0, 0.0)))
    assert r.shadows.cascades == 1


@pytest.mark.parametrize("view", ["cascades", "shadow_atlas"])
def test_debug_views(ref, view):
    """The cascade view tints the plane by cascade (all four seen from this camera), the atlas view
    shows four tiles' depths; both without the lighting pass."""
    case = S.sphere_over_plane()
    r = ref.renderer((96, 96), view=view, shadow={"resolution": 256})
    img = r.render(case.world, case.camera).read()[..., :3].astype(int)
    assert r.plan.live_passes == ["gbuffer", "shadow", "shadow_debug"]
    colours = {tuple(c) for c in (img[::4, ::4].reshape(-1, 3) // 32)}
    assert len(colours) >= 4, colours
    if view == "cascades":
        splits = [v.split for v in r.shadows.shadow_views]
        assert len(splits) == 4 and splits == sorted(splits)
