"""Moving lights split on the GPU (extraction/light_split.py): float64 positions uploaded as they are and
split by a compute dispatch into exactly the bits the CPU packs (pack_positions: hi = float32(x),
lo = float32(x - hi), round to nearest even), including ties, carries into the exponent, lights 1e6 m
and 1e30 m from the origin and negative zero; and the records stay right when other fields change next."""

from __future__ import annotations

import numpy as np
import pytest

from benzin.render.extraction import LightBuffer
from benzin.render.extraction import lights as L
from benzin.render.extraction.light_split import PositionSplitter
from benzin.render.gpu_structs import LIGHT
from benzin.gpu.buffer import STORAGE, Buffer
from benzin.scene import PointLightArray, Transform, World
from benzin.scene.transforms import update as update_transforms

pytestmark = pytest.mark.gpu


def stiff_positions(rng, n):
    f32 = rng.uniform(-1, 1, n).astype(np.float32) * np.float32(2.0) ** rng.integers(-60, 100, n).astype(np.float32)
    ulp = np.spacing(np.abs(f32)).astype(np.float64)
    ties = f32.astype(np.float64) + ulp / 2  # exactly half way: to the even neighbour
    below_pow2 = np.nextafter(2.0 ** rng.integers(-50, 60, n).astype(np.float64), 0)  # rounds up across the exponent
    far = 1e6 + rng.uniform(-50, 50, n)  # lights 1e6 m from the origin (the camera-relative case)
    huge = rng.uniform(-1, 1, n) * 1e30
    small = rng.uniform(-1, 1, n) * 1e-15
    special = np.array([0.0, -0.0, 1.0, -1.0, 3.4e38, -3.4e38, 2.0 ** -74, 1.0 + 2.0 ** -30])
    v = np.concatenate([ties, below_pow2, far, huge, small, special, rng.normal(0, 100, n)])
    v = v[:len(v) // 3 * 3]
    return v.reshape(-1, 3)


def gpu_records(buf, n):
    return buf.read(np.uint8, 0, n * LIGHT.size).view(np.uint32).reshape(n, 12)


def test_the_gpu_split_is_bit_for_bit_the_cpu_pack(device):
    pos = stiff_positions(np.random.default_rng(7), 3000)
    n = len(pos)
    cpu = L.empty_records(n)
    L.pack_positions(cpu, pos)
    buf = Buffer(device, (n + 5) * LIGHT.size, STORAGE, "lights")
    buf.write(np.zeros((n + 5) * 12, np.uint32))
    s = PositionSplitter(device)
    assert s.split(buf, 5, pos) == pos.nbytes + 16
    got = gpu_records(buf, n + 5)
    assert not got[:5].any()  # records before ``first`` untouched
    cols = [0, 1, 2, 4, 5, 6]
    want = cpu.view(np.uint32)[:, cols]
    bad = np.nonzero(np.any(got[5:, cols] != want, axis=1))[0]
    assert len(bad) == 0, (pos[bad[:4]], got[5 + bad[:4]][:, cols], want[bad[:4]])
    assert not got[5:, [3, 7, 8, 9, 10, 11]].any()  # only the position words are written
    s.release()
    buf.destroy()


def test_light_buffer_moves_big_arrays_on_the_gpu(device, monkeypatch):
    monkeypatch.setattr(L, "GPU_SPLIT_ROWS", 64)
    rng = np.random.default_rng(3)
    n = 1000
    w = World()
    arr = PointLightArray(rng.uniform(-5, 5, (n, 3)) + 1e6, rng.uniform(0, 1, (n, 3)), 2.0, rng.uniform(0.5, 1, n))
    e = w.create_entity(Transform(translation=np.array([0.0, 10.0, 0.0])), arr)
    ts = update_transforms(w)
    lb = LightBuffer(device)
    lb.update(w, ts, 0.0)
    assert lb.last_upload["gpu_split"] == 0  # a new segment: packed on the CPU, all fields
    arr.positions = arr.positions + rng.normal(0, 1e-3, (n, 3))
    lb.update(w, ts, 0.0)
    assert lb.last_upload["gpu_split"] == 1 and lb.last_upload["bytes"] == n * 24 + 16  # half the records' bytes

    def fresh():
        ref = L.ArraySegment(arr)
        ref.refresh(ts.world_matrix(e))
        return ref.records.view(np.uint32)

    assert np.array_equal(gpu_records(lb.buffer, n), fresh())
    _, pos, _ = lb.shadow_candidates()  # the CPU records catch up when something reads them
    np.testing.assert_array_equal(pos, (arr.positions + (0, 10, 0)).astype(np.float32).astype(np.float64)
                                  + (arr.positions + (0, 10, 0) - (arr.positions + (0, 10, 0)).astype(np.float32)
                                     ).astype(np.float32))
    arr.positions = arr.positions + 0.5
    lb.update(w, ts, 0.0)
    arr.intensities = arr.intensities * 2  # next frame another field: the CPU repacks, positions included
    lb.update(w, ts, 0.0)
    assert lb.last_upload["gpu_split"] == 0 and lb.last_upload["bytes"] == n * LIGHT.size
    assert np.array_equal(gpu_records(lb.buffer, n), fresh())
    lo, hi = lb.bounds
    world = arr.positions + (0, 10, 0)
    r = arr.ranges.max() - 1e-6  # the largest range (ranges 0.5 ... 1)
    assert np.all(lo <= world.min(0) - r) and np.all(hi >= world.max(0) + r)
    lb.release()
