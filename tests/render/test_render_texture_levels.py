"""A material image's resized mip chain comes from the disk cache when made before: the same arrays as
a fresh build, and an entry that is not this image's chain is rebuilt (no GPU needed)."""

import numpy as np
import pytest

from benzin.cache import DiskCache
from benzin.gpu.mips import mip_levels
from benzin.render.extraction import texture_levels
from benzin.render.extraction.texture_levels import prepare_image, texture_chain


@pytest.fixture
def cache(tmp_path, monkeypatch):
    monkeypatch.setenv("BENZIN_CACHE", str(tmp_path))
    return DiskCache("texture-levels")


@pytest.mark.parametrize("shape,srgb", [((256, 256, 4), True), ((300, 200, 4), False)])
def test_cached_chain_equals_a_fresh_build(cache, shape, srgb):
    img = np.random.default_rng(1).integers(0, 256, shape, dtype=np.uint8)
    fresh0 = prepare_image(img, 2048, srgb)
    fresh = mip_levels(fresh0, "rgba8unorm-srgb" if srgb else "rgba8unorm")
    first = texture_chain(img, 2048, srgb)
    assert len(list(cache.folder.rglob("*.bzc"))) == 1
    calls = []
    real = texture_levels.mip_levels
    texture_levels.mip_levels = lambda *a: calls.append(1) or real(*a)
    try:
        data, fmt, levels = texture_chain(img, 2048, srgb)
    finally:
        texture_levels.mip_levels = real
    assert calls == [] and fmt == first[1]
    assert np.array_equal(data, fresh0) and len(levels) == len(fresh)
    assert all(np.array_equal(a, b) for a, b in zip(levels, fresh))
    img2 = img.copy()
    img2[0, 0, 0] ^= 1  # another image: another entry
    texture_chain(img2, 2048, srgb)
    assert len(list(cache.folder.rglob("*.bzc"))) == 2


def test_a_wrong_entry_is_rebuilt(cache):
    img = np.random.default_rng(2).integers(0, 256, (256, 256, 4), dtype=np.uint8)
    texture_chain(img, 2048, False)
    (entry,) = cache.folder.rglob("*.bzc")
    key = _key_of(entry)
    levels = {f"l{i}": np.zeros((max(1, 256 >> i),) * 2 + (4,), np.uint8) for i in range(1, 9)}
    levels["l3"] = np.zeros((5, 5, 4), np.uint8)  # one level of the wrong shape
    assert cache.put_arrays(key, levels)
    _, _, got = texture_chain(img, 2048, False)
    assert all(np.array_equal(a, b) for a, b in zip(got, mip_levels(img, "rgba8unorm")))
    assert cache.get_arrays(key)["l3"].shape == (32, 32, 4)  # written again, whole


def _key_of(path):
    import json
    import struct

    raw = path.read_bytes()
    (n,) = struct.unpack("<I", raw[4:8])
    return json.loads(raw[8:8 + n])["key"]
