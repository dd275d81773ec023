"""The light buffer: 48-byte records packed from the World, repacked and uploaded only where something moved,
and lights moved from numpy every frame render what a fresh renderer renders."""

from __future__ import annotations

import numpy as np
import pytest

from benzin.errors import ConfigError
from benzin.render.extraction import LightBuffer
from benzin.render.gpu_structs import LIGHT, NO_SHADOW, NO_SPOT, SPOT
from benzin.scene import PointLight, PointLightArray, SpotLight, Transform, World
from benzin.scene.transforms import update as update_transforms


def test_point_light_array_versions_each_field():
    a = PointLightArray(np.zeros((4, 3)), None, 2.0, 1.0)
    v = {k: a.field_version(k) for k in ("positions", "colors", "intensities", "ranges")}
    a.positions = np.ones((4, 3))
    assert a.field_version("positions") == v["positions"] + 1 and a.field_version("colors") == v["colors"]
    assert a.colors.shape == (4, 3) and a.intensities.shape == (4,)
    a.touch("ranges")
    assert a.field_version("ranges") == v["ranges"] + 1 and a.field_version("intensities") == v["intensities"]
    a.touch()
    assert all(a.field_version(k) > v[k] for k in v)
    with pytest.raises(ConfigError, match="4 values for 6 lights"):
        a.positions = np.zeros((6, 3))  # a new length needs every array again: refused, nothing changed
    assert len(a) == 4 and a.colors.shape == (4, 3)
    with pytest.raises(ConfigError, match="NaN, Inf or values beyond float32"):
        a.positions = np.full((4, 3), np.nan)
    with pytest.raises(ConfigError, match="colors must be in"):  # main's value checks hold per field too
        a.colors = np.full((4, 3), 2.0)
    assert a.colors.max() <= 1.0


@pytest.mark.gpu
def test_records_are_packed_and_only_what_moved_is_uploaded(device):
    w = World()
    w.create_entity(Transform(translation=np.array([1.0, 2.0, 3.0])), PointLight(color=(1, 0.5, 0.25), intensity=4.0,
                                                                                  range=2.0))
    w.create_entity(Transform(), SpotLight(intensity=8.0, range=5.0, inner_cone_angle=0.1, outer_cone_angle=0.4))
    rng = np.random.default_rng(0)
    n = 1000
    arr = PointLightArray(rng.uniform(-1, 1, (n, 3)), rng.uniform(0, 1, (n, 3)), rng.uniform(0, 2, n),
                          rng.uniform(-1, 3, n))
    e = w.create_entity(Transform(translation=np.array([0.0, 10.0, 0.0])), arr)
    ts = update_transforms(w)
    lb = LightBuffer(device)
    assert lb.update(w, ts, 0.0) == n + 2 and lb.last_upload["bytes"] == (n + 2) * LIGHT.size

    def gpu_records():
        return lb.buffer.read(np.uint8, 0, (n + 2) * LIGHT.size).view(LIGHT.dtype)

    def positions(r):  # the hi/lo pair back in float64 (camera_relative.py)
        return r["position_hi"].astype(np.float64) + r["position_lo"]

    rec = gpu_records()
    np.testing.assert_allclose(positions(rec[0]), (1, 2, 3))
    np.testing.assert_allclose(rec["color"][0], (4.0, 2.0, 1.0))
    assert rec["range"][0] == 2.0 and rec["spot"][0] == NO_SPOT and rec["spot"][1] == 0  # the cone is spots[0]
    assert np.all(rec["shadow"] == NO_SHADOW)
    cone = lb.spots.read(np.uint8, 0, SPOT.size).view(SPOT.dtype)[0]
    np.testing.assert_allclose(cone["direction"], (0, 0, -1), atol=1e-6)
    np.testing.assert_allclose(positions(rec[2:]), arr.positions + (0, 10, 0), rtol=1e-12)  # the entity's transform
    np.testing.assert_allclose(rec["range"][2:], np.maximum(arr.ranges, 0), rtol=1e-6)  # range <= 0: infinite
    np.testing.assert_allclose(rec["color"][2:], arr.colors * arr.intensities[:, None], rtol=1e-6)
    assert np.all(rec["spot"][2:] == NO_SPOT)
    lo, hi = lb.bounds
    assert np.all(lo <= positions(rec[2:]).min(0) - 2.99) and np.all(hi >= positions(rec[2:]).max(0) + 2.99)

    assert lb.update(w, ts, 0.0) == n + 2 and lb.last_upload["bytes"] == 0  # nothing changed: nothing sent
    arr.positions = arr.positions * 0.5
    lb.update(w, ts, 0.0)
    assert lb.last_upload["bytes"] == n * LIGHT.size  # only the array's segment
    np.testing.assert_allclose(positions(gpu_records()[2:]), arr.positions + (0, 10, 0), rtol=1e-12)
    w.component_for_entity(e, Transform).translation = np.array([0.0, -1.0, 0.0])
    ts = update_transforms(w)
    lb.update(w, ts, 0.0)
    np.testing.assert_allclose(positions(gpu_records()[2:]), arr.positions + (0, -1, 0), rtol=1e-12)
    lb.release()


@pytest.mark.gpu
@pytest.mark.parametrize("gpu_split", [False, True])
def test_lights_moved_every_frame_render_like_a_fresh_renderer(ref, monkeypatch, gpu_split):
    """(gpu_split: the moved positions are split on the GPU, light_split.py, as for big arrays.)"""
    from benzin.render.extraction import lights as light_buffer
    from benzin.scene.primitives import quad

    if gpu_split:
        monkeypatch.setattr(light_buffer, "GPU_SPLIT_ROWS", 64)

    rng = np.random.default_rng(4)
    n = 500
    w = ref.world_of((quad(6.0, plane="xz"), ref.material()))
    arr = PointLightArray(np.column_stack([rng.uniform(-2, 2, n), np.full(n, 0.2), rng.uniform(-2, 2, n)]),
                          rng.uniform(0.2, 1, (n, 3)), 0.2, rng.uniform(0.3, 1.0, n))
    w.create_entity(Transform(), arr)
    cam = ref.camera((0.0, 4.0, 3.0), (0.0, 0.0, 0.0), aspect=32 / 24)
    moving = ref.renderer((32, 24), lighting="compute")
    for frame in range(3):
        arr.positions = arr.positions + rng.normal(0, 0.3, (n, 3)) * (1, 0, 1)
        moving.render(w, cam, want_hdr=True)
        assert moving.lights.last_upload["gpu_split"] == (gpu_split and frame > 0)  # frame 0: a new segment
        got = moving.read_hdr()[..., :3].astype(np.float64)
        fresh = ref.renderer((32, 24), lighting="compute")
        fresh.render(w, cam, want_hdr=True)
        want = fresh.read_hdr()[..., :3].astype(np.float64)
        fresh.close()
        assert want.max() > 0.05
        assert np.max(np.abs(got - want) / np.maximum(want, 1e-3)) < 2e-3, frame  # float16 rounding, sum order
    moving.close()
