"""The CPU half of camera-relative rendering and pre-exposure (no GPU): hi/lo splits, the packed View,
the draw and light records, the exposure range."""

import numpy as np
import pytest

from benzin.errors import ConfigError
from benzin.render.api.tonemap_cpu import tonemap
from benzin.render.camera_relative import eye_position, rebase, relative_view, split_hi_lo
from benzin.render.extraction.lights import ArraySegment, pack_entity_lights, spot_cone
from benzin.render.gpu_structs import LIGHT, NO_SHADOW, NO_SPOT
from benzin.render.settings import RenderSettings
from benzin.render.uniforms import camera_view, pack_frame, view_eye
from benzin.scene import OrthographicCamera, PerspectiveCamera
from benzin.scene.components import PointLightArray
from benzin.scene.lights import LightView

RNG = np.random.default_rng(7)


def test_hi_lo_carries_float64():
    """hi + lo equals the float64 value to 2^-47 relative from 1e-20 to 1e30 (lo stays a normal float32);
    beyond float32's range it saturates instead of becoming Inf."""
    x = RNG.uniform(-1, 1, (1000, 3)) * 10.0 ** RNG.uniform(-20, 30, (1000, 1))
    hi, lo = split_hi_lo(x)
    assert hi.dtype == lo.dtype == np.float32
    rel = np.abs(hi.astype(np.float64) + lo.astype(np.float64) - x) / np.abs(x)
    assert rel.max() < 2.0 ** -47
    hi, lo = split_hi_lo([1e40, -1e40])
    assert np.all(np.isfinite(hi)) and np.all(np.isfinite(lo))


def test_view_is_camera_relative():
    """clip_from_rel @ (p - eye) equals the float64 clip_from_world @ p to float32 precision 1e7 m out,
    the eye comes back from hi + lo exactly, and no View matrix carries the eye's translation."""
    for cam in (PerspectiveCamera(yfov=0.7, aspect=1.5, znear=0.01), OrthographicCamera(3.0, 2.0, 0.1, 50.0)):
        eye = np.array([1e7, -2.5e6, 3.3e5]) + 0.123456789
        cam.look_at(eye, eye + np.array([0.3, -0.2, -1.0]))
        v = camera_view(cam, (96, 64), aspect=1.5)
        assert np.abs(view_eye(v) - eye_position(cam.view_from_world)).max() < 1e-8
        assert np.abs(view_eye(v) - eye).max() < 1e-8
        p = eye + RNG.uniform(-5, 5, (50, 3))
        want = np.c_[p, np.ones(50)] @ (cam.projection(1.5) @ cam.view_from_world).T
        got = np.c_[p - view_eye(v), np.ones(50)] @ np.asarray(v["clip_from_rel"], np.float64)
        assert np.abs(got - want).max() <= 1e-6 * np.abs(want).max()
        for name in ("clip_from_rel", "view_from_rel", "rel_from_view"):
            m = np.asarray(v[name], np.float64).T
            assert np.abs(m[:3, 3]).max() < 1e-30 or name == "clip_from_rel", name
        assert int(v["perspective"]) == (0 if isinstance(cam, OrthographicCamera) else 1)


def test_relative_view_and_rebase():
    cam = PerspectiveCamera(yfov=0.9, aspect=1.0, znear=0.1)
    cam.look_at((4e6, 2.0, -7e5), (4e6 + 1.0, 1.0, -7e5 + 2.0))
    eye, p = eye_position(cam.view_from_world), np.array([4e6 + 3.0, 0.5, -7e5 + 1.0, 1.0])
    rot = relative_view(cam.view_from_world)
    np.testing.assert_allclose(rot @ np.r_[p[:3] - eye, 1.0], cam.view_from_world @ p, rtol=0, atol=1e-9)
    other = eye + np.array([10.0, -3.0, 2.0])  # e.g. a shadow view's eye; positions relative to `other`
    np.testing.assert_allclose(rebase(rot, eye, other) @ np.r_[p[:3] - other, 1.0], cam.view_from_world @ p,
                               rtol=0, atol=1e-9)


def test_draw_and_light_records_are_camera_independent():
    """Lights: position hi/lo, no spot for a point light, the spot's cone exact in u = 1 - cos; a
    PointLightArray's records carry the same hi/lo split (through the light buffer's row packing)."""
    pos = np.array([[1e7 + 0.25, -3.0, 5e6 + 0.125], [0.0, 1.0, 0.0]])
    views = [LightView(0, "point", (1, 1, 1), 3.0, pos[0], np.zeros(3)),
             LightView(1, "spot", (1, 1, 1), 4.0, pos[1], np.array([0.0, -1.0, 0.0]), 5.0, 0.0, 1e-4)]
    rec, spots = pack_entity_lights(views)
    rec = rec.view(LIGHT.dtype).reshape(-1)
    back = rec["position_hi"].astype(np.float64) + rec["position_lo"].astype(np.float64)
    assert np.array_equal(back, pos)
    assert rec["spot"][0] == NO_SPOT and rec["spot"][1] == 0 and np.all(rec["shadow"] == NO_SHADOW)
    assert spots["scale"][0] == np.float32(spot_cone(0.0, 1e-4)[0])
    seg = ArraySegment(PointLightArray(positions=pos, intensities=[3.0, 4.0]))
    seg.refresh(np.eye(4))
    arr = seg.records.view(LIGHT.dtype).reshape(-1)
    assert np.array_equal(arr["position_hi"].astype(np.float64) + arr["position_lo"], pos)
    scale, offset = spot_cone(np.array([0.0, 0.3]), np.array([1e-4, 0.5]))
    for a, inner, outer, s, o in ((5e-5, 0.0, 1e-4, scale[0], offset[0]), (0.4, 0.3, 0.5, scale[1], offset[1])):
        t = np.clip(o - (1 - np.cos(a)) * s, 0, 1)
        khr = np.clip((np.cos(a) - np.cos(outer)) / (np.cos(inner) - np.cos(outer)), 0, 1)
        assert abs(t - khr) < 1e-6  # the float64 cosines of the KHR form carry ~1e-7 here


def test_exposure_range():
    """2^EV must be a normal float32: |EV| <= 126, anything else one ConfigError naming the setting;
    pre-exposed Frame terms never overflow to Inf; the float64 tonemap survives any EV."""
    with pytest.raises(ConfigError, match="exposure"):
        RenderSettings(exposure=2000.0).validated()
    with pytest.raises(ConfigError, match="exposure"):
        RenderSettings(exposure=-127.0).validated()
    s = RenderSettings(exposure=126.0, ambient=1e5).validated()
    f = pack_frame(s, (8, 8), 0, env_intensity=1e10)
    assert np.isfinite(f["ambient"]) and np.isfinite(f["env_intensity"]) and f["exposure"] == 2.0 ** 126
    for op in ("none", "reinhard", "aces", "neutral"):
        out = tonemap(np.full((2, 3), 1e30), 2000.0, op)
        assert np.all(np.isfinite(out)) and out.min() >= 0.99, op
